#include "rve_sampler/campaign_runner.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress_reporter.hpp"
#include "database/database.hpp"
#include "rve_sampler/job_record_json.hpp"
#include "rve_sampler/job_runner.hpp"
#include "rve_sampler/mpi_queue.hpp"

namespace polargrain::sampler {
namespace {

nlohmann::json counts_json(const KindCounts& k) {
  return {{"total", k.total}, {"run", k.run}, {"reused", k.reused}, {"failed", k.failed}};
}

void write_summary_file(const std::filesystem::path& directory, const nlohmann::json& summary) {
  const auto path = directory / "summary.json";
  auto temporary = path;
  temporary += ".tmp";
  {
    std::ofstream out(temporary);
    out << summary.dump(2) << "\n";
    if (!out.flush()) throw Error(temporary.string() + ": cannot write");
  }
  std::filesystem::rename(temporary, path);
}

// What rank 0 does with finished records: a queue filled by any thread and drained by one
// thread at a time into the database (store_jobs: one transaction per batch).
class Writer {
 public:
  Writer(database::Database& db, std::int64_t campaign, const Campaign& c, CampaignSummary& summary,
         ProgressReporter* progress)
      : db_(db), campaign_(campaign), campaign_def_(c), summary_(summary), progress_(progress) {}

  void push(database::JobRecord record) {
    std::lock_guard lock(queue_mutex_);
    queue_.push_back(std::move(record));
  }

  /// Writes what is queued when a batch is due (enough records, or old enough), unless
  /// another thread is writing (then it will). Batches amortize the commit (one catalog
  /// transaction and one directory fsync per batch); a batch is due every quarter second,
  /// which bounds what a kill -9 can lose to the jobs finished since.
  void drain_if_due() {
    {
      std::lock_guard lock(queue_mutex_);
      if (queue_.empty()) return;
      if (queue_.size() < batch_records && std::chrono::steady_clock::now() - last_write_ < batch_age) return;
    }
    std::unique_lock writing(write_mutex_, std::try_to_lock);
    if (writing.owns_lock()) drain_locked();
  }
  /// Writes what is queued, waiting for the writer section.
  void drain() {
    std::lock_guard writing(write_mutex_);
    drain_locked();
  }

 private:
  void drain_locked() {
    while (true) {
      std::vector<database::JobRecord> batch;
      {
        std::lock_guard lock(queue_mutex_);
        while (!queue_.empty()) {
          batch.push_back(std::move(queue_.front()));
          queue_.pop_front();
        }
      }
      if (batch.empty()) return;
      db_.store_jobs(batch);
      {
        std::lock_guard lock(queue_mutex_);
        last_write_ = std::chrono::steady_clock::now();
      }
      std::vector<std::string> keys;
      for (const auto& r : batch) keys.push_back(r.key);
      db_.add_campaign_jobs(campaign_, keys, false);
      for (const auto& r : batch) {
        KindCounts& k = r.kind == database::job_kind_perturbation ? summary_.perturbation : summary_.paths;
        ++k.run;
        ++summary_.jobs_run;
        if (r.status == database::job_status_failed) {
          ++k.failed;
          ++summary_.jobs_failed;
          log::warn("job {} failed: {}", r.key.substr(0, 12), r.failure_reason);
        }
      }
      if (progress_) {
        progress_->set_detail(fmt::format("{} reused, {} failed", summary_.jobs_reused, summary_.jobs_failed));
        progress_->update(summary_.jobs_reused + summary_.jobs_run);
      }
    }
  }

  database::Database& db_;
  std::int64_t campaign_;
  const Campaign& campaign_def_;
  CampaignSummary& summary_;
  ProgressReporter* progress_;
  std::mutex queue_mutex_, write_mutex_;
  std::deque<database::JobRecord> queue_;
  /// Guarded by queue_mutex_. Slow jobs (longer than batch_age) are written as each finishes.
  std::chrono::steady_clock::time_point last_write_ = std::chrono::steady_clock::now();
  static constexpr std::size_t batch_records = 256;
  static constexpr std::chrono::milliseconds batch_age{250};
};

database::JobRecord run_one(const Campaign& c, std::size_t index) {
  const CampaignJob& job = c.jobs[index];
  return run_job(c.rves[job.rve], job.definition, job.key, job.solver);
}

}  // namespace

nlohmann::json CampaignSummary::to_json() const {
  return {{"jobs_total", jobs_total},   {"jobs_run", jobs_run},
          {"jobs_reused", jobs_reused}, {"jobs_failed", jobs_failed},
          {"wall_seconds", wall_seconds},
          {"kinds", {{"perturbation", counts_json(perturbation)}, {"paths", counts_json(paths)}}},
          {"threads", threads},         {"ranks", ranks},
          {"rves", rves},               {"jobs_by_rank", jobs_by_rank}};
}

CampaignSummary run_campaign(const Campaign& c, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const MpiContext mpi = mpi_context();
  const int threads = std::max(1, options.threads);
  CampaignSummary summary;
  summary.threads = threads;
  summary.ranks = mpi.size;
  summary.rves = static_cast<long long>(c.rves.size());
  summary.jobs_total = static_cast<long long>(c.jobs.size());
  summary.jobs_by_rank.assign(static_cast<std::size_t>(mpi.size), 0);

#ifdef POLARGRAIN_HAVE_MPI
  if (mpi.rank != 0) {
    // A worker rank: jobs from rank 0's queue, results back to it; no database access.
    std::atomic<long long> ran{0};
    std::mutex mpi_mutex;
#pragma omp parallel num_threads(threads)
    {
      MpiWorkerChannel channel(mpi_mutex);
      std::optional<database::JobRecord> last;
      while (true) {
        const long long index = channel.exchange(last ? encode_record(*last) : std::vector<std::uint8_t>{});
        if (index < 0) break;
        last = run_one(c, static_cast<std::size_t>(index));
        ++ran;
      }
    }
    MpiWorkerChannel(mpi_mutex).done();
    summary.jobs_run = ran;
    return summary;
  }
#endif

  database::Database db(c.database, database::Database::Mode::write);
  for (const rve::Rve& r : c.rves) db.store_rve(r);
  const std::int64_t campaign_id = db.begin_campaign(c.name, c.config);
  std::vector<std::size_t> pending;
  std::vector<std::string> reused;
  for (std::size_t i = 0; i < c.jobs.size(); ++i) {
    KindCounts& k = std::holds_alternative<PerturbationJob>(c.jobs[i].definition) ? summary.perturbation : summary.paths;
    ++k.total;
    // A stored failure is reused too: the key covers every input, so a rerun would fail the
    // same way; --retry-failed runs failed jobs again.
    const auto stored = db.find_job(c.jobs[i].key);
    if (stored && (stored->status == database::job_status_done || !options.retry_failed)) {
      ++k.reused;
      ++summary.jobs_reused;
      reused.push_back(c.jobs[i].key);
    } else {
      pending.push_back(i);
    }
  }
  db.add_campaign_jobs(campaign_id, reused, true);
  log::info("campaign {}: {} RVE(s), {} job(s): {} to run, {} reused; {} thread(s) x {} rank(s)", c.name,
            c.rves.size(), c.jobs.size(), pending.size(), summary.jobs_reused, threads, mpi.size);

  std::optional<ProgressReporter> progress;
  if (options.progress) progress.emplace(c.name, summary.jobs_total, "jobs");
  Writer writer(db, campaign_id, c, summary, progress ? &*progress : nullptr);
  if (progress) {
    progress->set_detail(fmt::format("{} reused, 0 failed", summary.jobs_reused));
    progress->update(summary.jobs_reused);
  }

  std::atomic<std::size_t> next{0};
  auto take = [&]() -> long long {
    const std::size_t i = next.fetch_add(1);
    return i < pending.size() ? static_cast<long long>(pending[i]) : -1;
  };

  if (mpi.size == 1) {
#pragma omp parallel num_threads(threads)
    {
      for (long long index = take(); index >= 0; index = take()) {
        writer.push(run_one(c, static_cast<std::size_t>(index)));
        writer.drain_if_due();
      }
    }
  }
#ifdef POLARGRAIN_HAVE_MPI
  else {
    // Rank 0: thread 0 serves the other ranks and writes; threads 1.. run jobs. With a
    // team of one thread the server runs jobs itself between requests.
    MpiServer server(mpi.size);
#pragma omp parallel num_threads(threads + 1)
    {
      if (omp_get_thread_num() == 0) {
        const bool alone = omp_get_num_threads() == 1;
        while (!server.finished()) {
          const bool served = server.poll(take, [&](int rank, const std::vector<std::uint8_t>& bytes) {
            ++summary.jobs_by_rank[static_cast<std::size_t>(rank)];
            writer.push(decode_record(bytes));
          });
          writer.drain_if_due();
          long long index = -1;
          if (alone && (index = take()) >= 0)
            writer.push(run_one(c, static_cast<std::size_t>(index)));
          else if (!served)
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
      } else {
        for (long long index = take(); index >= 0; index = take())
          writer.push(run_one(c, static_cast<std::size_t>(index)));
      }
    }
  }
#endif
  writer.drain();
  long long remote = 0;
  for (std::size_t r = 1; r < summary.jobs_by_rank.size(); ++r) remote += summary.jobs_by_rank[r];
  summary.jobs_by_rank[0] = summary.jobs_run - remote;

  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (progress) progress->finish();
  const nlohmann::json json = summary.to_json();
  db.finish_campaign(campaign_id, json);
  write_summary_file(c.database, json);
  return summary;
}

}  // namespace polargrain::sampler
