#include "rve_sampler/campaign_runner.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <fstream>
#include <iterator>
#include <mutex>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress_reporter.hpp"
#include "database/database.hpp"
#include "rve_sampler/job_record_json.hpp"
#include "rve_sampler/job_runner.hpp"
#include "rve_sampler/mpi_queue.hpp"

namespace polargrain::rve_sampler {
namespace {

nlohmann::json counts_json(const KindCounts& k) {
  return {{"total", k.total}, {"run", k.run}, {"reused", k.reused}, {"failed", k.failed}};
}

void write_summary_file(const std::filesystem::path& directory, const nlohmann::json& summary) {
  write_file_atomically(directory / "summary.json", summary.dump(2) + "\n");
}

// What rank 0 does with finished records: compute threads (and the MPI server) push them
// into a queue; one writer thread of its own stores them in batches (store_jobs: one shard
// file and one catalog transaction per batch) while the compute threads go on. A batch is
// written when `batch_records` are queued or `batch_age` after the last write: what a kill -9
// can lose is the jobs queued since (at most ~0.25 s of work) plus those in flight, and a
// rerun recomputes them (their keys are not in the catalog).
class Writer {
 public:
  Writer(database::Database& db, std::int64_t campaign, CampaignSummary& summary, ProgressReporter* progress)
      : db_(db), campaign_(campaign), summary_(summary), progress_(progress), thread_([this] { loop(); }) {}
  ~Writer() {
    if (thread_.joinable()) {
      {
        std::lock_guard lock(mutex_);
        stop_ = true;
      }
      wake_.notify_one();
      thread_.join();
    }
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void push(database::JobRecord record) {
    bool full = false;
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(record));
      full = queue_.size() >= batch_records;
    }
    if (full) wake_.notify_one();
  }
  /// True once storing failed: compute threads stop taking jobs (finish() rethrows).
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  /// Stores everything queued, stops the thread and rethrows its error, if any.
  void finish() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void loop() {
    std::unique_lock lock(mutex_);
    while (true) {
      wake_.wait_for(lock, batch_age, [&] { return stop_ || queue_.size() >= batch_records; });
      if (queue_.empty()) {
        if (stop_) return;
        continue;
      }
      std::vector<database::JobRecord> batch(std::make_move_iterator(queue_.begin()),
                                             std::make_move_iterator(queue_.end()));
      queue_.clear();
      lock.unlock();
      if (!error_) {
        try {
          store(batch);
        } catch (...) {
          error_ = std::current_exception();
          failed_ = true;
        }
      }
      lock.lock();
    }
  }

  void store(const std::vector<database::JobRecord>& batch) {
    db_.store_jobs(batch);
    std::vector<std::string> keys;
    keys.reserve(batch.size());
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

  database::Database& db_;
  std::int64_t campaign_;
  CampaignSummary& summary_;  // written by the writer thread only until finish()
  ProgressReporter* progress_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<database::JobRecord> queue_;  // guarded by mutex_
  bool stop_ = false;                      // guarded by mutex_
  std::exception_ptr error_;               // the writer thread's until finish()
  std::atomic<bool> failed_{false};
  static constexpr std::size_t batch_records = 256;
  static constexpr std::chrono::milliseconds batch_age{250};
  std::thread thread_;  // last: starts after every other member is constructed
};

database::JobRecord run_one(const Campaign& c, std::size_t index) {
  const CampaignJob& job = c.jobs[index];
  return run_job(c.rves[job.rve], job.definition, job.key, job.solver, c.vtk_dir);
}

#ifdef POLARGRAIN_HAVE_MPI
/// A worker rank: jobs from rank 0's queue, results back to it; no database access.
/// Counts the jobs it ran into summary.jobs_run.
void run_worker_rank(const Campaign& c, int threads, CampaignSummary& summary) {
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
}
#endif

/// The indices of the jobs to run: those without a stored record and, with retry_failed,
/// those stored as failed. The others are counted as reused and joined to the campaign.
std::vector<std::size_t> jobs_to_run(const Campaign& c, const RunOptions& options, database::Database& db,
                                     std::int64_t campaign_id, CampaignSummary& summary) {
  std::vector<std::size_t> pending;
  std::vector<std::string> reused;
  std::vector<std::string> keys;
  keys.reserve(c.jobs.size());
  for (const CampaignJob& job : c.jobs) keys.push_back(job.key);
  const auto statuses = db.job_statuses(keys);
  for (std::size_t i = 0; i < c.jobs.size(); ++i) {
    KindCounts& k = std::holds_alternative<PerturbationJob>(c.jobs[i].definition) ? summary.perturbation
                                                                                  : summary.paths;
    ++k.total;
    // A stored failure is reused too: the key covers every input, so a rerun would fail the
    // same way; --retry-failed runs failed jobs again.
    const auto& stored = statuses[i];
    if (stored && (*stored == database::job_status_done || !options.retry_failed)) {
      ++k.reused;
      ++summary.jobs_reused;
      reused.push_back(c.jobs[i].key);
    } else {
      pending.push_back(i);
    }
  }
  db.add_campaign_jobs(campaign_id, reused, true);
  return pending;
}

/// Rank 0 runs the pending jobs on `threads` threads (and, under MPI, serves them to the
/// other ranks); every record goes to the writer.
void run_pending_jobs(const Campaign& c, const std::vector<std::size_t>& pending, int threads, const MpiContext& mpi,
                      Writer& writer, CampaignSummary& summary) {
  std::atomic<std::size_t> next{0};
  auto take = [&]() -> long long {
    if (writer.failed()) return -1;  // storing failed: stop, finish() reports why
    const std::size_t i = next.fetch_add(1);
    return i < pending.size() ? static_cast<long long>(pending[i]) : -1;
  };

  if (mpi.size == 1) {
#pragma omp parallel num_threads(threads)
    {
      for (long long index = take(); index >= 0; index = take())
        writer.push(run_one(c, static_cast<std::size_t>(index)));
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
          long long index = -1;
          if (alone && (index = take()) >= 0) writer.push(run_one(c, static_cast<std::size_t>(index)));
          else if (!served) std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
      } else {
        for (long long index = take(); index >= 0; index = take())
          writer.push(run_one(c, static_cast<std::size_t>(index)));
      }
    }
  }
#else
  (void)summary;
#endif
}

}  // namespace

nlohmann::json CampaignSummary::to_json() const {
  return {{"jobs_total", jobs_total},
          {"jobs_run", jobs_run},
          {"jobs_reused", jobs_reused},
          {"jobs_failed", jobs_failed},
          {"wall_seconds", wall_seconds},
          {"kinds", {{"perturbation", counts_json(perturbation)}, {"paths", counts_json(paths)}}},
          {"threads", threads},
          {"ranks", ranks},
          {"rves", rves},
          {"jobs_by_rank", jobs_by_rank}};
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
    run_worker_rank(c, threads, summary);
    return summary;
  }
#endif

  database::Database db(c.database, database::Database::Mode::write);
  for (const rve_generator::Rve& r : c.rves) db.store_rve(r);
  const std::int64_t campaign_id = db.begin_campaign(c.name, c.config);
  const std::vector<std::size_t> pending = jobs_to_run(c, options, db, campaign_id, summary);
  log::info("campaign {}: {} RVE(s), {} job(s): {} to run, {} reused; {} thread(s) x {} rank(s)", c.name, c.rves.size(),
            c.jobs.size(), pending.size(), summary.jobs_reused, threads, mpi.size);

  std::optional<ProgressReporter> progress;
  if (options.progress) progress.emplace(c.name, summary.jobs_total, "jobs");
  Writer writer(db, campaign_id, summary, progress ? &*progress : nullptr);
  if (progress) {
    progress->set_detail(fmt::format("{} reused, 0 failed", summary.jobs_reused));
    progress->update(summary.jobs_reused);
  }
  run_pending_jobs(c, pending, threads, mpi, writer, summary);
  writer.finish();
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

}  // namespace polargrain::rve_sampler
