#pragma once
// An RVE response database: a directory with
//   catalog.sqlite       the catalog (RVEs, jobs, moduli, campaigns, schema version; WAL)
//   shards/rves/K.h5     one HDF5 file per RVE  (/rves/K/, rve_generator/rve_file.hpp layout)
//   shards/jobs/K.h5     one HDF5 file per store_jobs batch: tables /perturbation and /paths
//                        with one row per done job (D, moduli; E, S, D, micro_state, ...)
//   responses.h5         an index: external links /rves/K and /shards/jobs/F, and the table
//                        /jobs (key, kind, shard, row) of every done job
//   .lock                flock'ed by the one writer
// Every shard is written under a temporary name, fsync'ed and renamed into place before the
// catalog transaction that names it commits, so a kill -9 loses at most the jobs not yet
// stored and never leaves a half-written HDF5 file under a final name. Schema:
// docs/database.md. A catalog of another schema version is refused with one line naming it.
//
// Errors throw polargrain::Error with one line naming the directory, e.g.
//   "database DIR: no RVE KEY", "database DIR: no relaxed moduli for RVE KEY".
//
// Keys given by a user may be abbreviated git-style: resolve_rve_key / resolve_job_key /
// resolve_key take a key or a unique prefix of at least min_key_prefix_length characters
// (the logs print 12). The other functions take whole keys.
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "database/catalog_table.hpp"
#include "database/identification_definition.hpp"
#include "database/job_key.hpp"
#include "database/records.hpp"
#include "rve_generator/rve.hpp"

namespace polargrain::database {

/// Version of the catalog and shard schema this code reads and writes; a catalog with a
/// newer version is refused.
inline constexpr int schema_version = 5;
/// Sign and ordering conventions of the stored data (docs/conventions.md), an attribute of
/// every shard and of responses.h5.
inline constexpr const char* conventions_version = "polargrain.conventions/1";

/// The shortest key prefix the resolve_* functions accept (a whole key may be shorter).
inline constexpr std::size_t min_key_prefix_length = 6;

/// What resolve_key found: an RVE or a job, by its whole key.
struct ResolvedKey {
  enum class Kind { rve, job };
  Kind kind = Kind::rve;
  std::string key;
};

struct OpenOptions {
  /// Writers only: wait for another writer's lock instead of failing at once.
  bool wait_for_lock = false;
};

/// Result of verify(): ok() when catalog and HDF5 agree.
struct VerifyReport {
  std::vector<std::string> problems;  ///< one line each; empty = consistent
  std::vector<std::string> notes;     ///< e.g. leftover temporary shards (gc removes them)
  std::int64_t rves_checked = 0;
  std::int64_t jobs_checked = 0;
  bool ok() const { return problems.empty(); }
};

struct GcReport {
  std::vector<std::string> removed;  ///< paths relative to the database directory
  bool index_rebuilt = false;
};

class Database {
 public:
  enum class Mode {
    read_only,  ///< the directory must be a database; never blocks or is blocked by a writer
    write,      ///< creates the directory when absent; takes <dir>/.lock (one writer)
  };

  Database(const std::filesystem::path& directory, Mode mode, OpenOptions options = {});
  ~Database();  ///< a writer rewrites responses.h5 when it has stored anything since
  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// True when `directory` holds a catalog.sqlite (no other check).
  static bool exists(const std::filesystem::path& directory);

  const std::filesystem::path& directory() const;
  bool writable() const;

  // ---- writing (Mode::write) -------------------------------------------------------------
  /// Stores the RVE (shard + catalog row) under rve.key (non-empty; the caller's key, not
  /// recomputed here); a no-op when that key is already stored.
  void store_rve(const rve_generator::Rve& rve);
  /// Stores one finished job durably: its shard (done jobs) is renamed into place and
  /// fsync'ed, then one catalog transaction commits the job row (and its moduli row).
  /// Storing a key again replaces the earlier record (no duplicates). The job's RVE must be
  /// stored. Throws on an invalid record (names the key and the field).
  void store_job(const JobRecord& job);
  /// Same for several jobs: every shard is durable before one transaction commits all rows.
  void store_jobs(std::span<const JobRecord> jobs);
  /// Starts a campaign row (started = now); returns its id.
  std::int64_t begin_campaign(const std::string& name, const nlohmann::json& config);
  /// Records that campaign `id` used job `job_key` (run now, or reused from the catalog).
  void add_campaign_job(std::int64_t id, const std::string& job_key, bool reused);
  /// The same for several jobs in one transaction (a campaign of many small jobs).
  void add_campaign_jobs(std::int64_t id, std::span<const std::string> job_keys, bool reused);
  /// Sets finished = now and the campaign's summary JSON.
  void finish_campaign(std::int64_t id, const nlohmann::json& summary);
  /// Rewrites responses.h5 from the catalog now (the destructor does it too; after a kill,
  /// the next writer's open or gc does it).
  void write_index();

  // ---- reading -----------------------------------------------------------------------------
  bool has_rve(const std::string& rve_key) const;
  /// True when the job is stored with status "done" (a failed job is not "had": rerun it).
  bool has_job(const std::string& job_key) const;
  /// The stored status ("done" | "failed") of each key, or nullopt when it is not stored:
  /// one prepared statement for all (a campaign's reuse check of many jobs).
  std::vector<std::optional<std::string>> job_statuses(std::span<const std::string> job_keys) const;

  /// The stored RVE key that is `key_or_prefix`, or that starts with it (a prefix of at least
  /// min_key_prefix_length characters matching one key). One-line errors: "no RVE P (a key
  /// prefix needs at least 6 characters)", "no RVE P", "RVE key prefix P is ambiguous: K1, K2"
  /// (the candidates' first 12 characters).
  std::string resolve_rve_key(std::string_view key_or_prefix) const;
  /// The same among the job keys (done or failed).
  std::string resolve_job_key(std::string_view key_or_prefix) const;
  /// The same among RVEs and jobs together (an RVE's whole key first): `rvedb show`.
  ResolvedKey resolve_key(std::string_view key_or_prefix) const;

  std::vector<RveSummary> list_rves() const;  ///< sorted by key
  RveSummary rve_summary(const std::string& rve_key) const;
  rve_generator::Rve read_rve(const std::string& rve_key) const;

  /// Catalog rows (no data) of every job, or of one RVE's jobs; sorted by key.
  std::vector<JobSummary> list_jobs(const std::optional<std::string>& rve_key = std::nullopt) const;
  std::optional<JobSummary> find_job(const std::string& job_key) const;
  /// The whole record with its data read back from the shard.
  JobRecord read_job(const std::string& job_key) const;

  /// Every identification (done perturbation job with its moduli) of the RVE, by job key.
  std::vector<IdentifiedModuli> identifications(const std::string& rve_key) const;
  /// The one identification of the RVE that `query` matches, with its job key. Several
  /// matches: an error in one line listing them ("RVE K: 2 identifications match relaxed: job
  /// 1234567890ab (relaxed, delta 1e-06, second_order, consistent), job ..."); none: "no
  /// relaxed moduli with delta 2e-06 for RVE K; its identifications: job ... (...)".
  IdentifiedModuli identification(const std::string& rve_key, const IdentificationQuery& query) const;
  /// identification(rve_key, {.boundary = boundary}).moduli: the RVE's one identification
  /// with this boundary mode, whatever its delta, curvature map, couple-stress form and
  /// prestrain -- an error when there are several (name the one with identification()).
  ModuliRecord moduli(const std::string& rve_key, const std::string& boundary = "relaxed") const;
  /// True when the RVE is stored and has at least one identification with this boundary
  /// ("relaxed" | "affine"); moduli() may still refuse to choose between several.
  bool has_moduli(const std::string& rve_key, const std::string& boundary) const;
  /// The done path jobs of the RVE with their data, sorted by key; with `boundary`, only
  /// those whose definition's "boundary" is it. Each shard is read once.
  std::vector<PathJobData> path_jobs(const std::string& rve_key,
                                     const std::optional<std::string>& boundary = std::nullopt) const;
  /// path_jobs(rve_key, boundary) concatenated in job-key order.
  PathSamples path_samples(const std::string& rve_key, const std::optional<std::string>& boundary = std::nullopt) const;

  std::vector<CampaignRecord> list_campaigns() const;
  /// The jobs campaign `id` ran or reused, by job key.
  std::vector<CampaignJob> campaign_jobs(std::int64_t id) const;
  /// Writers: a campaign of another database (merge_database) with its times, summary and
  /// jobs, under a new id; a no-op returning false when a campaign of the same name, config
  /// and start time is stored (a merge run twice adds it once).
  bool import_campaign(const CampaignRecord& campaign, std::span<const CampaignJob> jobs);

  /// The catalog as one table (catalog_table.hpp): one row per job that `filter` keeps,
  /// sorted by job key, with its RVE's mean radius, its campaign and, for a done
  /// perturbation job, its identification and moduli. One query; no shard is read.
  std::vector<CatalogRow> catalog_rows(const CatalogFilter& filter = {}) const;

  // ---- maintenance ----------------------------------------------------------------------
  /// Checks that catalog and HDF5 agree: every done job and RVE has its shard with the
  /// catalog's key and SHA-256, no shard without a catalog row, responses.h5 links exactly
  /// the catalog. Temporary files are notes, not problems.
  VerifyReport verify() const;
  /// Writers only: removes temporary shards and shards without a catalog row (what a kill
  /// between rename and commit leaves), then rebuilds responses.h5. Opening a writer does
  /// the same first.
  GcReport gc();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace polargrain::database
