#pragma once
// Private to database/: the state behind Database and the helpers its files share.
//   database.cpp              opening (the lock, the schema, a new catalog), the index
//   database_writer.cpp       storing RVEs and jobs (one shard per batch, one transaction)
//   database_campaigns.cpp    campaign bookkeeping
//   database_queries.cpp      reading: RVEs, jobs, path data, key prefixes
//   database_identification.cpp  the moduli of an RVE by identification definition
//   database_maintenance.cpp  verify, gc and a writer's recovery
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "database/database.hpp"
#include "database/durable_file.hpp"
#include "database/response_index.hpp"
#include "database/sqlite_connection.hpp"

namespace polargrain::database {

namespace detail {

inline constexpr const char* catalog_name = "catalog.sqlite";
inline constexpr const char* temporary_prefix = ".tmp-";
// While a writer runs, responses.h5 is rebuilt at most this often (rebuilding is linear in
// the number of jobs); it is exact after the writer closes.
inline constexpr auto index_interval = std::chrono::seconds(2);

/// Keys become file and HDF5 names: 1-200 characters of [0-9A-Za-z_.-], not starting with '.'.
bool valid_name(const std::string& key);
/// JSON rows of a 6 x 6 matrix (shortest round-trip doubles, non-finite as null).
std::string matrix6_text(const Matrix6& m);
Matrix6 matrix6_from_json(const nlohmann::json& rows);
/// The entries of `directory`, sorted (none when it is not a directory).
std::vector<std::filesystem::path> directory_files(const std::filesystem::path& directory);
bool is_temporary(const std::filesystem::path& file);
/// The moduli columns lambda, mu, kappa, gamma, E, nu, G, N, l, l_over_R, fit_residual, D,
/// condensed_tangent, cubic of a catalog row, from column `c` on (database_identification.cpp).
ModuliRecord moduli_from_row(const SqliteStatement& q, int c, const std::string& boundary);
/// "D11, D12, ..., D66": the version 4 moduli columns of D's entries (catalog_schema.hpp).
inline std::string moduli_d_column_list() {
  std::string columns;
  for (int k = 0; k < 36; ++k) columns += (k ? ", D" : "D") + std::to_string(k / 6 + 1) + std::to_string(k % 6 + 1);
  return columns;
}
/// "?1, ?2, ..., ?n".
inline std::string parameter_list(int n) {
  std::string list;
  for (int k = 1; k <= n; ++k) list += (k > 1 ? ", ?" : "?") + std::to_string(k);
  return list;
}
/// The first 12 characters of a key, as the logs print it.
inline std::string short_key(std::string_view key) { return std::string(key.substr(0, 12)); }

}  // namespace detail

struct Database::Impl {
  std::filesystem::path directory;
  Mode mode = Mode::read_only;
  std::string context;  // "database DIR"
  std::optional<WriterLock> lock;
  std::optional<SqliteConnection> catalog;
  bool index_dirty = false;
  std::chrono::steady_clock::time_point last_index{};
  std::uint64_t temporary_counter = 0;
  GcReport recovery;  // what the writer's open removed; reported by the first gc()
  // Statements run per stored job, prepared once (prepare() costs more than the insert).
  std::optional<SqliteStatement> select_rve, select_done_shard, select_status;

  SqliteStatement& cached(std::optional<SqliteStatement>& statement, const char* sql) {
    if (!statement) statement.emplace(catalog->prepare(sql));
    statement->reset();
    return *statement;
  }

  [[noreturn]] void fail(const std::string& what) const { throw Error(context + ": " + what); }

  void require_writer(const char* operation) const {
    if (mode != Mode::write) fail(std::string(operation) + " needs the database opened for writing");
  }

  std::filesystem::path temporary_path(const std::filesystem::path& folder, const std::string& key);

  // ---- database.cpp: opening, the catalog's small lookups, the index ----------------------
  void require_writable_directory();
  void open_catalog();
  void check_schema();
  /// A writer's upgrade of a version 2 or 3 catalog to schema_version, in one transaction.
  void upgrade_catalog(std::int64_t found);
  /// D11 ... D66 of every moduli row from its D (the version 4 upgrade).
  void fill_moduli_d_columns();
  void create_catalog();
  std::optional<std::string> job_shard(const std::string& key);  ///< of a done job
  std::optional<std::string> job_status(const std::string& key);
  bool has_rve(const std::string& key);
  IndexLinks catalog_links();
  std::int64_t generation();
  /// Inside every transaction that changes what responses.h5 links.
  void bump_generation();
  void write_index();
  void maybe_write_index();
  /// True when responses.h5 was built at the catalog's current generation.
  bool index_current();

  // ---- database_writer.cpp ----------------------------------------------------------------
  /// What store_jobs does with each job of a batch.
  struct BatchEntry {
    std::string replaced;      // earlier shard of the same key, removed after the commit if unused
    bool skip = false;         // a failure that would replace a done job
    bool earlier_row = false;  // the key has a catalog row already (done or failed)
  };
  /// The batch's one shard (empty when it has no done job) and each done job's row in it.
  struct BatchShard {
    std::string shard, sha;
    std::vector<std::int64_t> rows;
  };
  bool rve_shard_intact(const std::string& key);
  void validate(const JobRecord& job);
  void validate_batch(std::span<const JobRecord> jobs);
  std::vector<BatchEntry> plan_batch(std::span<const JobRecord> jobs, std::vector<const JobRecord*>& done);
  BatchShard write_batch_shard(const std::vector<const JobRecord*>& done);
  void commit_batch(std::span<const JobRecord> jobs, const std::vector<BatchEntry>& plan, const BatchShard& shard);
  void remove_replaced_shards(const std::vector<BatchEntry>& plan, const std::string& shard);

  // ---- database_queries.cpp ---------------------------------------------------------------
  /// "SELECT j.key, ..., j.shard, j.shard_row, <key version> FROM jobs j LEFT JOIN moduli m ... ".
  std::string job_columns() const;
  /// "j.key_version", or "NULL" in a catalog older than schema 5 read as it is.
  std::string key_version_column() const;
  /// The schema version of the open catalog (schema_version once a writer upgraded it).
  std::int64_t found_version = schema_version;
  JobSummary job_summary_row(SqliteStatement& q);
  /// The catalog's schema version (schema_version, or the older one a reader reads as is).
  std::int64_t catalog_version();
  /// Keys of `table` ("rves" | "jobs") that start with `prefix`, sorted, at most `limit`.
  std::vector<std::string> keys_with_prefix(const char* table, std::string_view prefix, int limit);
  bool has_key(const char* table, std::string_view key);
  /// The key `text` is, or the one key it is a prefix of (>= min_key_prefix_length characters),
  /// among the RVEs and/or the jobs; one-line errors otherwise (Database::resolve_key).
  ResolvedKey resolve(std::string_view text, bool rves, bool jobs);

  // ---- database_maintenance.cpp -----------------------------------------------------------
  std::set<std::string> referenced_shards();
  /// Drops the rows of lost job shards (and, with repair_rves, of lost RVE shards), removes
  /// temporary and unreferenced shards, and rebuilds responses.h5 when asked or when stale.
  GcReport collect(bool repair_rves, bool rebuild_index);
  /// The shard exists and has the recorded SHA-256 (`hashes` caches a shard's hash).
  bool shard_intact(const std::string& shard, const std::string& sha256, std::map<std::string, std::string>& hashes);
  void drop_lost_rows(GcReport& report, bool rves);
  void verify_catalog(VerifyReport& report);
  void verify_rves(VerifyReport& report, std::set<std::string>& referenced);
  void verify_jobs(VerifyReport& report, std::set<std::string>& referenced);
  void verify_moduli_rows(VerifyReport& report);
  void verify_files(VerifyReport& report, const std::set<std::string>& referenced);
  void verify_index(VerifyReport& report);
};

}  // namespace polargrain::database
