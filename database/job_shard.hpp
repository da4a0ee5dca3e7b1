#pragma once
// A job shard: the file shards/jobs/<name>.h5 holding /jobs/<key>/ for one job, or for every
// done job of one store_jobs batch (layout in docs/database.md §3). Shards are written whole under a temporary name and never modified
// after the rename, so every shard under a final name is complete. Internal to database/.
#include <filesystem>
#include <span>

#include "database/records.hpp"

namespace polargrain::database {

inline constexpr const char* job_shard_format = "polargrain.job/1";

/// Writes the done jobs' data and attributes into a new file at `path` (truncating).
void write_job_shard(const std::filesystem::path& path, std::span<const JobRecord* const> jobs);
/// Reads the data of job `key` from its shard into `job` (moduli or path, by job.kind);
/// checks the stored key, kind and format.
void read_job_shard(const std::filesystem::path& path, JobRecord& job);

}  // namespace polargrain::database
