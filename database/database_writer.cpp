// Database: storing RVEs and jobs. Every done job of a store_jobs batch goes into one shard,
// durable (fsync'ed, renamed) before the one catalog transaction that names it commits.
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>

#include "core/hdf5_file.hpp"
#include "core/log.hpp"
#include "core/run_record.hpp"
#include "core/rve_boundary.hpp"
#include "database/database_impl.hpp"
#include "database/job_shard.hpp"
#include "rve_generator/rve_file.hpp"

namespace polargrain::database {
namespace fs = std::filesystem;
using namespace detail;

void Database::store_rve(const rve_generator::Rve& rve) {
  Impl& d = *impl_;
  d.require_writer("store_rve");
  if (!valid_name(rve.key)) d.fail("RVE key \"" + rve.key + "\" must be 1-200 characters of [0-9A-Za-z_.-]");
  // A stored RVE whose shard is missing, truncated or altered is written again: the campaign
  // that names it has its data, and nothing else can restore it.
  const bool stored = d.has_rve(rve.key);
  if (stored && d.rve_shard_intact(rve.key)) return;
  const fs::path folder = d.directory / "shards" / "rves";
  TemporaryFile temporary_file(d.temporary_path(folder, rve.key));
  const auto& temporary = temporary_file.path();
  {
    Hdf5File file(temporary, Hdf5File::Mode::create_truncate);
    file.write_attribute("/", "format", std::string(rve_generator::rve_file_format));
    file.create_group("/rves");
    rve_generator::write_rve(file, rve);
    file.close();
  }
  fsync_path(temporary);
  const auto sha = file_sha256(temporary);
  const auto relative = fs::path("shards") / "rves" / (rve.key + ".h5");
  durable_rename(temporary, d.directory / relative);
  temporary_file.release();

  SqliteTransaction transaction(*d.catalog);
  if (stored) {
    auto update = d.catalog->prepare("UPDATE rves SET shard = ?2, shard_sha256 = ?3, stored = ?4 WHERE key = ?1");
    update.bind(1, rve.key).bind(2, relative.string()).bind(3, sha).bind(4, utc_now());
    update.run();
    d.bump_generation();
    transaction.commit();
    log::info("{}: RVE {}: shard was lost; stored again", d.context, short_key(rve.key));
    d.index_dirty = true;
    d.maybe_write_index();
    return;
  }
  auto insert = d.catalog->prepare("INSERT INTO rves VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)");
  const auto& s = rve.statistics;
  insert.bind(1, rve.key)
      .bind(2, rve.packing_type)
      .bind(3, static_cast<std::int64_t>(rve.size()))
      .bind(4, s.n_boundary)
      .bind(5, s.n_pairs)
      .bind(6, s.mean_radius)
      .bind(7, rve.volume)
      .bind(8, s.porosity)
      .bind(9, s.coordination_number)
      .bind(10, rve.material.dump())
      .bind(11, relative.string())
      .bind(12, sha)
      .bind(13, utc_now());
  insert.run();
  d.bump_generation();
  transaction.commit();
  d.index_dirty = true;
  d.maybe_write_index();
}

bool Database::Impl::rve_shard_intact(const std::string& key) {
  auto q = catalog->prepare("SELECT shard, shard_sha256 FROM rves WHERE key = ?1");
  q.bind(1, key);
  if (!q.step()) return false;
  std::map<std::string, std::string> hashes;
  return shard_intact(q.text(0), q.text(1), hashes);
}

void Database::store_job(const JobRecord& job) { store_jobs(std::span<const JobRecord>(&job, 1)); }

void Database::store_jobs(std::span<const JobRecord> jobs) {
  Impl& d = *impl_;
  d.require_writer("store_job");
  d.validate_batch(jobs);
  std::vector<const JobRecord*> done;
  const auto plan = d.plan_batch(jobs, done);
  const Impl::BatchShard shard = d.write_batch_shard(done);
  try {
    d.commit_batch(jobs, plan, shard);
  } catch (...) {
    // Not committed (e.g. a full disk): no catalog row names the new shard, so it goes now
    // rather than at the next writer's open.
    std::error_code ignored;
    if (!shard.shard.empty()) fs::remove(d.directory / shard.shard, ignored);
    throw;
  }
  d.remove_replaced_shards(plan, shard.shard);
  d.index_dirty = true;
  d.maybe_write_index();
}

void Database::Impl::validate(const JobRecord& job) {
  const auto where = "job " + (job.key.empty() ? std::string("(empty key)") : job.key);
  if (!valid_name(job.key)) fail(where + ": key must be 1-200 characters of [0-9A-Za-z_.-], not starting with '.'");
  if (job.kind != job_kind_perturbation && job.kind != job_kind_paths)
    fail(where + ": kind must be \"perturbation\" or \"paths\" (got \"" + job.kind + "\")");
  if (!has_rve(job.rve_key)) fail(where + ": no RVE " + job.rve_key + " (store_rve first)");
  if (job.key_version < 0 || job.key_version > job_key_version)
    fail(fmt::format("{}: key version {} is not one this build knows (0 to {})", where, job.key_version,
                     job_key_version));
  if (job.status == job_status_failed) {
    if (job.failure_reason.empty()) fail(where + ": a failed job needs a failure_reason");
    return;
  }
  if (job.status != job_status_done)
    fail(where + ": status must be \"done\" or \"failed\" (got \"" + job.status + "\")");
  if (!job.failure_reason.empty()) fail(where + ": a done job has no failure_reason");
  if (job.kind == job_kind_perturbation) {
    if (!job.moduli) fail(where + ": a done perturbation job needs moduli");
    if (std::ranges::find(rve_boundary_names, job.moduli->boundary) == rve_boundary_names.end())
      fail(where + ": moduli.boundary must be \"relaxed\", \"affine\" or \"periodic\" (got \"" + job.moduli->boundary +
           "\")");
    if (job.path) fail(where + ": a perturbation job has no path data");
  } else {
    if (!job.path) fail(where + ": a done paths job needs path data");
    if (job.moduli) fail(where + ": a paths job has no moduli");
    const auto n = job.path->size();
    if (static_cast<std::size_t>(job.path->S.rows()) != n) fail(where + ": E and S differ in rows");
    if (!job.path->tangent.empty() && job.path->tangent.size() != n)
      fail(where + ": tangent must be empty or one per row");
    for (const auto& [name, values] : job.path->micro_state) {
      if (!valid_name(name)) fail(where + ": micro_state column name \"" + name + "\" is not a valid name");
      if (values.size() != n) fail(where + ": micro_state." + name + " must have one value per row");
    }
  }
}

void Database::Impl::validate_batch(std::span<const JobRecord> jobs) {
  for (const auto& job : jobs) validate(job);
  std::set<std::string> keys;
  for (const auto& job : jobs)
    if (!keys.insert(job.key).second) fail("job " + job.key + ": appears twice in one store_jobs batch");
}

std::vector<Database::Impl::BatchEntry> Database::Impl::plan_batch(std::span<const JobRecord> jobs,
                                                                   std::vector<const JobRecord*>& done) {
  std::vector<BatchEntry> plan(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const JobRecord& job = jobs[i];
    const auto earlier = job_shard(job.key);
    plan[i].earlier_row = earlier.has_value() || job_status(job.key).has_value();
    if (job.status == job_status_failed) {
      // A failure never replaces a stored result (e.g. two campaigns racing for one job).
      if (earlier) {
        log::warn("{}: job {} failed but is already done; the stored result is kept", context, job.key);
        plan[i].skip = true;
      }
      continue;
    }
    if (earlier) plan[i].replaced = *earlier;
    done.push_back(&job);
  }
  return plan;
}

/// One file create, fsync and rename for the whole batch (what makes batching fast); a
/// failed job has no shard.
Database::Impl::BatchShard Database::Impl::write_batch_shard(const std::vector<const JobRecord*>& done) {
  BatchShard out;
  if (done.empty()) return out;
  const fs::path folder = directory / "shards" / "jobs";
  // A name no file has, so a committed shard (or a leftover) is never overwritten.
  const std::string stem = done.size() == 1 ? done[0]->key : fmt::format("{}.batch{}", done[0]->key, done.size());
  std::string name = stem + ".h5";
  for (int generation = 1; fs::exists(folder / name); ++generation) name = fmt::format("{}.{}.h5", stem, generation);
  TemporaryFile temporary_file(temporary_path(folder, done[0]->key));
  const auto& temporary = temporary_file.path();
  out.rows = write_job_shard(temporary, done);
  fsync_path(temporary);
  out.sha = file_sha256(temporary);
  out.shard = (fs::path("shards") / "jobs" / name).string();
  durable_rename(temporary, directory / out.shard);  // durable before the commit
  temporary_file.release();
  return out;
}

void Database::Impl::commit_batch(std::span<const JobRecord> jobs, const std::vector<BatchEntry>& plan,
                                  const BatchShard& shard) {
  SqliteTransaction transaction(*catalog);
  auto insert_job = catalog->prepare(
      "INSERT OR REPLACE INTO jobs VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)");
  auto delete_moduli = catalog->prepare("DELETE FROM moduli WHERE job_key = ?1");
  auto insert_moduli = catalog->prepare(
      fmt::format("INSERT INTO moduli (job_key, rve_key, boundary, lambda, mu, kappa, gamma, E, nu, G, N, l, l_over_R, "
                  "fit_residual, D, condensed_tangent, cubic, {}) VALUES ({})",
                  moduli_d_column_list(), parameter_list(17 + 36)));
  const auto now = utc_now();
  std::size_t done_index = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (plan[i].skip) continue;
    const JobRecord& job = jobs[i];
    if (plan[i].earlier_row) {  // a replaced job may leave a moduli row behind
      delete_moduli.bind(1, job.key);
      delete_moduli.run();
    }
    insert_job.bind(1, job.key)
        .bind(2, job.rve_key)
        .bind(3, job.kind)
        .bind(4, job.status)
        .bind(5, job.failure_reason)
        .bind(6, job.definition.dump())
        .bind(7, job.timings.started)
        .bind(8, job.timings.finished)
        .bind(9, job.timings.wall_seconds)
        .bind(10, static_cast<std::int64_t>(job.path ? job.path->size() : 0))
        .bind(13, now);
    if (job.key_version > 0) insert_job.bind(15, static_cast<std::int64_t>(job.key_version));
    else insert_job.bind_null(15);  // not recorded (a job copied from a catalog older than schema 5)
    if (job.status == job_status_failed) {
      insert_job.bind_null(11).bind_null(12).bind_null(14);
    } else {
      insert_job.bind(11, shard.shard).bind(12, shard.sha).bind(14, shard.rows[done_index++]);
    }
    insert_job.run();
    if (!job.moduli || job.status != job_status_done) continue;
    const ModuliRecord& m = *job.moduli;
    insert_moduli.bind(1, job.key)
        .bind(2, job.rve_key)
        .bind(3, m.boundary)
        .bind(4, m.isotropic.lambda)
        .bind(5, m.isotropic.mu)
        .bind(6, m.isotropic.kappa)
        .bind(7, m.isotropic.gamma)  // NaN (unset) is stored as NULL
        .bind(8, m.engineering.E)
        .bind(9, m.engineering.nu)
        .bind(10, m.G)
        .bind(11, m.engineering.N)
        .bind(12, m.engineering.l)
        .bind(13, m.l_over_R)
        .bind(14, m.fit_residual)
        .bind(15, matrix6_text(m.D))
        .bind(17, m.cubic.dump());
    for (int k = 0; k < 36; ++k) insert_moduli.bind(18 + k, m.D(k / 6, k % 6));  // D11 ... D66
    if (m.condensed_tangent) insert_moduli.bind(16, matrix6_text(*m.condensed_tangent));
    else insert_moduli.bind_null(16);
    insert_moduli.run();
  }
  bump_generation();
  transaction.commit();
}

/// After the commit: an earlier shard of a replaced job goes once no catalog row names it (a
/// batch's file stays while any of its other jobs is current).
void Database::Impl::remove_replaced_shards(const std::vector<BatchEntry>& plan, const std::string& shard) {
  auto still_used = catalog->prepare("SELECT 1 FROM jobs WHERE shard = ?1");
  for (const auto& entry : plan) {
    if (entry.replaced.empty() || entry.replaced == shard) continue;
    still_used.bind(1, entry.replaced);
    const bool used = still_used.step();
    still_used.reset();
    if (!used) fs::remove(directory / entry.replaced);
  }
}

}  // namespace polargrain::database
