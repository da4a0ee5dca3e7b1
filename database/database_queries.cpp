// Database: reading RVEs, jobs and path data back, and git-style key prefixes.
#include <fmt/format.h>

#include <algorithm>

#include "database/database_impl.hpp"
#include "database/job_shard.hpp"
#include "rve_generator/rve_file.hpp"

namespace polargrain::database {
using namespace detail;

std::string Database::Impl::key_version_column() const { return found_version >= 5 ? "j.key_version" : "NULL"; }

std::string Database::Impl::job_columns() const {
  return "SELECT j.key, j.rve_key, j.kind, j.status, j.failure_reason, j.definition, j.started, "
         "j.finished, j.wall_seconds, j.n_rows, j.shard_sha256, m.boundary, j.shard, j.shard_row, " +
         key_version_column() + " FROM jobs j LEFT JOIN moduli m ON m.job_key = j.key ";
}

JobSummary Database::Impl::job_summary_row(SqliteStatement& q) {
  JobSummary s;
  s.key = q.text(0);
  s.rve_key = q.text(1);
  s.kind = q.text(2);
  s.status = q.text(3);
  s.failure_reason = q.text(4);
  s.definition = nlohmann::json::parse(q.text(5));
  s.timings = {q.text(6), q.text(7), q.real(8)};
  s.n_rows = q.integer(9);
  s.shard_sha256 = q.text(10);
  s.boundary = q.text(11);
  s.key_version = q.is_null(14) ? 0 : static_cast<int>(q.integer(14));
  return s;
}

bool Database::has_rve(const std::string& rve_key) const { return impl_->has_rve(rve_key); }

bool Database::has_job(const std::string& job_key) const { return impl_->job_shard(job_key).has_value(); }

std::vector<std::optional<std::string>> Database::job_statuses(std::span<const std::string> job_keys) const {
  std::vector<std::optional<std::string>> statuses;
  statuses.reserve(job_keys.size());
  // One read transaction for all: one snapshot and one WAL read lock instead of one each.
  impl_->catalog->execute("BEGIN");
  try {
    for (const std::string& key : job_keys) statuses.push_back(impl_->job_status(key));
  } catch (...) {
    impl_->catalog->execute("ROLLBACK");
    throw;
  }
  impl_->catalog->execute("COMMIT");
  return statuses;
}

std::vector<RveSummary> Database::list_rves() const {
  std::vector<RveSummary> rves;
  auto q = impl_->catalog->prepare("SELECT r.key, r.packing_type, r.n_particles, r.mean_radius, r.volume, r.porosity, "
                                   "(SELECT count(*) FROM jobs j WHERE j.rve_key = r.key) FROM rves r ORDER BY r.key");
  while (q.step()) rves.push_back({q.text(0), q.text(1), q.integer(2), q.real(3), q.real(4), q.real(5), q.integer(6)});
  return rves;
}

RveSummary Database::rve_summary(const std::string& rve_key) const {
  for (auto& r : list_rves())
    if (r.key == rve_key) return r;
  impl_->fail("no RVE " + rve_key);
}

rve_generator::Rve Database::read_rve(const std::string& rve_key) const {
  auto q = impl_->catalog->prepare("SELECT shard FROM rves WHERE key = ?1");
  q.bind(1, rve_key);
  if (!q.step()) impl_->fail("no RVE " + rve_key);
  const auto shard = impl_->directory / q.text(0);
  try {
    return rve_generator::read_rve(shard, rve_key);
  } catch (const Error& e) {
    impl_->fail(e.what());
  }
}

std::vector<JobSummary> Database::list_jobs(const std::optional<std::string>& rve_key) const {
  std::vector<JobSummary> jobs;
  auto q = impl_->catalog->prepare(impl_->job_columns() + (rve_key ? "WHERE j.rve_key = ?1 " : "") +
                                   "ORDER BY j.key");
  if (rve_key) q.bind(1, *rve_key);
  while (q.step()) jobs.push_back(impl_->job_summary_row(q));
  return jobs;
}

std::optional<JobSummary> Database::find_job(const std::string& job_key) const {
  auto q = impl_->catalog->prepare(impl_->job_columns() + "WHERE j.key = ?1");
  q.bind(1, job_key);
  if (!q.step()) return std::nullopt;
  return impl_->job_summary_row(q);
}

JobRecord Database::read_job(const std::string& job_key) const {
  auto q = impl_->catalog->prepare(impl_->job_columns() + "WHERE j.key = ?1");
  q.bind(1, job_key);
  if (!q.step()) impl_->fail("no job " + job_key);
  const JobSummary s = impl_->job_summary_row(q);
  JobRecord job;
  job.key = s.key;
  job.rve_key = s.rve_key;
  job.kind = s.kind;
  job.definition = s.definition;
  job.status = s.status;
  job.failure_reason = s.failure_reason;
  job.timings = s.timings;
  job.key_version = s.key_version;
  if (job.status == job_status_done) {
    try {
      JobShardReader(impl_->directory / q.text(12)).read(job, q.integer(13));
    } catch (const std::exception& e) {
      impl_->fail(std::string("job ") + job_key + ": " + e.what());
    }
  }
  return job;
}

std::vector<PathJobData> Database::path_jobs(const std::string& rve_key,
                                             const std::optional<std::string>& boundary) const {
  Impl& d = *impl_;
  if (!d.has_rve(rve_key)) d.fail("no RVE " + rve_key);
  // By shard, so that each shard is opened and read once; returned in key order.
  auto q = d.catalog->prepare(impl_->job_columns() +
                              "WHERE j.rve_key = ?1 AND j.kind = 'paths' AND j.status = 'done' "
                              "ORDER BY j.shard, j.shard_row, j.key");
  q.bind(1, rve_key);
  std::vector<PathJobData> jobs;
  std::string reader_shard;
  std::optional<JobShardReader> reader;
  while (q.step()) {
    JobSummary s = d.job_summary_row(q);
    if (boundary && (!s.definition.is_object() || s.definition.value("boundary", std::string()) != *boundary)) continue;
    JobRecord job;
    job.key = s.key;
    job.rve_key = s.rve_key;
    job.kind = s.kind;
    try {
      if (!reader || q.text(12) != reader_shard) {
        reader_shard = q.text(12);
        reader.reset();
        reader.emplace(d.directory / reader_shard);
      }
      reader->read(job, q.integer(13));
    } catch (const std::exception& e) {
      d.fail("job " + s.key + ": " + e.what());
    }
    if (!job.path) continue;
    jobs.push_back({s.key, std::move(s.definition), std::move(*job.path)});
  }
  std::sort(jobs.begin(), jobs.end(), [](const PathJobData& a, const PathJobData& b) { return a.key < b.key; });
  return jobs;
}

PathSamples Database::path_samples(const std::string& rve_key, const std::optional<std::string>& boundary) const {
  std::vector<PathJobData> parts = path_jobs(rve_key, boundary);
  PathSamples samples;
  bool all_tangents = true;
  std::size_t total = 0;
  for (const PathJobData& part : parts) {
    samples.job_keys.push_back(part.key);
    all_tangents = all_tangents && (part.path.tangent.size() == part.path.size());
    total += part.path.size();
  }
  samples.E.resize(static_cast<Eigen::Index>(total), 7);
  samples.S.resize(static_cast<Eigen::Index>(total), 7);
  Eigen::Index row = 0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const PathData& p = parts[k].path;
    const auto n = static_cast<Eigen::Index>(p.size());
    samples.E.middleRows(row, n) = p.E;
    samples.S.middleRows(row, n) = p.S;
    samples.job.insert(samples.job.end(), p.size(), k);
    if (all_tangents) samples.tangent.insert(samples.tangent.end(), p.tangent.begin(), p.tangent.end());
    row += n;
  }
  return samples;
}

// ---- key prefixes --------------------------------------------------------------------------

bool Database::Impl::has_key(const char* table, std::string_view key) {
  auto q = catalog->prepare(fmt::format("SELECT 1 FROM {} WHERE key = ?1", table));
  q.bind(1, std::string(key));
  return q.step();
}

std::vector<std::string> Database::Impl::keys_with_prefix(const char* table, std::string_view prefix, int limit) {
  // A range on the primary key: every key is made of characters below '\x7f'.
  auto q = catalog->prepare(
      fmt::format("SELECT key FROM {} WHERE key >= ?1 AND key < ?2 ORDER BY key LIMIT ?3", table));
  q.bind(1, std::string(prefix)).bind(2, std::string(prefix) + '\x7f').bind(3, static_cast<std::int64_t>(limit));
  std::vector<std::string> keys;
  while (q.step()) keys.push_back(q.text(0));
  return keys;
}

ResolvedKey Database::Impl::resolve(std::string_view text, bool rves, bool jobs) {
  const std::string what = rves && jobs ? "RVE or job" : rves ? "RVE" : "job";
  if (rves && has_key("rves", text)) return {ResolvedKey::Kind::rve, std::string(text)};
  if (jobs && has_key("jobs", text)) return {ResolvedKey::Kind::job, std::string(text)};
  if (text.size() < min_key_prefix_length)
    fail(fmt::format("no {} {} (a key prefix needs at least {} characters)", what, text, min_key_prefix_length));
  constexpr int shown = 10;
  std::vector<ResolvedKey> found;
  if (rves)
    for (auto& key : keys_with_prefix("rves", text, shown + 1))
      found.push_back({ResolvedKey::Kind::rve, std::move(key)});
  if (jobs)
    for (auto& key : keys_with_prefix("jobs", text, shown + 1))
      found.push_back({ResolvedKey::Kind::job, std::move(key)});
  if (found.empty()) fail(fmt::format("no {} {}", what, text));
  if (found.size() == 1) return found.front();
  std::vector<std::string> candidates;
  for (std::size_t i = 0; i < found.size() && i < shown; ++i)
    candidates.push_back((rves && jobs ? (found[i].kind == ResolvedKey::Kind::rve ? "RVE " : "job ") : "") +
                         short_key(found[i].key));
  if (found.size() > shown) candidates.emplace_back("...");
  fail(fmt::format("{} key prefix {} is ambiguous: {}", what, text, fmt::join(candidates, ", ")));
}

std::string Database::resolve_rve_key(std::string_view key_or_prefix) const {
  return impl_->resolve(key_or_prefix, true, false).key;
}

std::string Database::resolve_job_key(std::string_view key_or_prefix) const {
  return impl_->resolve(key_or_prefix, false, true).key;
}

ResolvedKey Database::resolve_key(std::string_view key_or_prefix) const {
  return impl_->resolve(key_or_prefix, true, true);
}

}  // namespace polargrain::database
