// Database: opening (the writer lock, the schema check, a new catalog), the catalog's small
// lookups and responses.h5. Storing, queries and maintenance are in database_*.cpp
// (database_impl.hpp lists them).
#include "database/database.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <iterator>

#include "core/log.hpp"
#include "core/run_record.hpp"
#include "database/catalog_schema.hpp"
#include "database/database_impl.hpp"

namespace polargrain::database {
namespace fs = std::filesystem;
using namespace detail;

bool detail::valid_name(const std::string& key) {
  if (key.empty() || key.size() > 200 || key.front() == '.') return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == '-' ||
           c == '.';
  });
}

/// Written directly (not through nlohmann::json): the catalog's D columns, built per stored job.
std::string detail::matrix6_text(const Matrix6& m) {
  fmt::memory_buffer out;
  out.push_back('[');
  for (int i = 0; i < 6; ++i) {
    if (i > 0) out.push_back(',');
    out.push_back('[');
    for (int j = 0; j < 6; ++j) {
      if (j > 0) out.push_back(',');
      if (std::isfinite(m(i, j))) fmt::format_to(std::back_inserter(out), "{}", m(i, j));
      else fmt::format_to(std::back_inserter(out), "null");
    }
    out.push_back(']');
  }
  out.push_back(']');
  return fmt::to_string(out);
}

Matrix6 detail::matrix6_from_json(const nlohmann::json& rows) {
  Matrix6 m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      m(i, j) = rows.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(j)).get<double>();
  return m;
}

std::vector<fs::path> detail::directory_files(const fs::path& directory) {
  std::vector<fs::path> files;
  if (!fs::is_directory(directory)) return files;
  for (const auto& entry : fs::directory_iterator(directory)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

bool detail::is_temporary(const fs::path& file) { return file.filename().string().rfind(temporary_prefix, 0) == 0; }

fs::path Database::Impl::temporary_path(const fs::path& folder, const std::string& key) {
  return folder / fmt::format("{}{}-{}-{}.h5", temporary_prefix, ::getpid(), ++temporary_counter, key);
}

void Database::Impl::open_catalog() {
  const auto path = directory / catalog_name;
  const bool read_only = mode == Mode::read_only;
  catalog.emplace(path, read_only, context + ": " + catalog_name);
  check_schema();
  if (!read_only) {
    catalog->execute("PRAGMA journal_mode = WAL; PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON;");
    catalog->execute("PRAGMA journal_size_limit = 67108864;");
  }
}

void Database::Impl::check_schema() {
  // Read before any write: a foreign or newer catalog is refused untouched.
  bool has_tables = false;
  {
    auto any = catalog->prepare("SELECT count(*) FROM sqlite_master");
    any.step();
    has_tables = any.integer(0) > 0;
  }
  if (!catalog->table_exists("schema_version"))
    fail(std::string(catalog_name) + " is not a polargrain catalog (" +
         (has_tables ? "no schema_version table" : "empty") + ")");
  std::int64_t found = 0;
  {  // finalized before an upgrade alters the tables
    auto version = catalog->prepare("SELECT max(version) FROM schema_version");
    if (!version.step() || version.is_null(0)) fail(std::string(catalog_name) + ": empty schema_version table");
    found = version.integer(0);
  }
  if (found > schema_version)
    fail(fmt::format("{} has schema version {}, newer than this build's {}; use a newer polargrain", catalog_name,
                     found, schema_version));
  found_version = found;
  if (found >= 2 && found < schema_version) {
    if (mode == Mode::read_only) return;  // read as it is: the columns the readers use are there
    upgrade_catalog(found);
    found_version = schema_version;
    return;
  }
  if (found < schema_version)
    fail(fmt::format("{} has schema version {} (one HDF5 group per job), which this build (version {}: one "
                     "table row per job) does not read; rerun its campaigns into a new database",
                     catalog_name, found, schema_version));
}

/// Version 2 holds relaxed and affine identifications only; version 3 takes periodic ones;
/// version 4 adds D's entries as columns; version 5 the jobs' key version (catalog_schema.hpp).
/// One transaction: the catalog is either the old version or version 5.
void Database::Impl::upgrade_catalog(std::int64_t found) {
  SqliteTransaction transaction(*catalog);
  if (found == 2) {
    catalog->execute(catalog_upgrade_v2_to_v3);
    catalog->execute(catalog_moduli_table);  // version 4's, with the D columns
    catalog->execute(catalog_upgrade_v2_to_v3_copy);
  } else if (found == 3) {
    catalog->execute(catalog_upgrade_v3_to_v4);
  }
  if (found < 4) fill_moduli_d_columns();
  catalog->execute(catalog_upgrade_v4_to_v5);  // the old jobs' key versions: NULL, not recorded
  auto insert = catalog->prepare("INSERT INTO schema_version VALUES (?1, ?2, ?3)");
  insert.bind(1, static_cast<std::int64_t>(schema_version))
      .bind(2, std::string(conventions_version))
      .bind(3, utc_now());
  insert.run();
  transaction.commit();
  log::info("{}: catalog upgraded from schema version {} to {}", catalog_name, found, schema_version);
}

void Database::Impl::fill_moduli_d_columns() {
  std::string assignments;
  for (int i = 0; i < 36; ++i) assignments += fmt::format("{}D{}{} = ?{}", i ? ", " : "", i / 6 + 1, i % 6 + 1, i + 2);
  auto update = catalog->prepare("UPDATE moduli SET " + assignments + " WHERE job_key = ?1");
  auto rows = catalog->prepare("SELECT job_key, D FROM moduli");
  while (rows.step()) {
    const Matrix6 D = matrix6_from_json(nlohmann::json::parse(rows.text(1)));
    update.bind(1, rows.text(0));
    for (int i = 0; i < 36; ++i) update.bind(i + 2, D(i / 6, i % 6));
    update.run();
  }
}

std::int64_t Database::Impl::catalog_version() {
  auto version = catalog->prepare("SELECT max(version) FROM schema_version");
  version.step();
  return version.integer(0);
}

/// A new catalog appears whole: made under a temporary name, then renamed into place, so
/// a writer killed while creating leaves no half-made catalog.sqlite.
void Database::Impl::create_catalog() {
  const auto temporary = directory / fmt::format("{}{}-{}", temporary_prefix, ::getpid(), catalog_name);
  for (const char* suffix : {"", "-journal", "-wal", "-shm"}) fs::remove(temporary.string() + suffix);
  TemporaryFile temporary_file(temporary);
  {
    SqliteConnection connection(temporary, false, context + ": " + catalog_name);
    connection.execute("PRAGMA journal_mode = WAL;");
    SqliteTransaction transaction(connection);
    connection.execute(catalog_tables_but_moduli);
    connection.execute(catalog_moduli_table);
    auto insert = connection.prepare("INSERT INTO schema_version VALUES (?1, ?2, ?3)");
    insert.bind(1, static_cast<std::int64_t>(schema_version))
        .bind(2, std::string(conventions_version))
        .bind(3, utc_now());
    insert.run();
    connection.execute("INSERT INTO generation VALUES (0)");
    transaction.commit();
  }
  fsync_path(temporary);
  durable_rename(temporary, directory / catalog_name);
  temporary_file.release();
}

std::optional<std::string> Database::Impl::job_shard(const std::string& key) {
  auto& q = cached(select_done_shard, "SELECT shard FROM jobs WHERE key = ?1 AND status = 'done'");
  q.bind(1, key);
  std::optional<std::string> shard;
  if (q.step()) shard = q.text(0);
  q.reset();
  return shard;
}

std::optional<std::string> Database::Impl::job_status(const std::string& key) {
  auto& q = cached(select_status, "SELECT status FROM jobs WHERE key = ?1");
  q.bind(1, key);
  std::optional<std::string> status;
  if (q.step()) status = q.text(0);
  q.reset();
  return status;
}

bool Database::Impl::has_rve(const std::string& key) {
  auto& q = cached(select_rve, "SELECT 1 FROM rves WHERE key = ?1");
  q.bind(1, key);
  const bool found = q.step();
  q.reset();
  return found;
}

IndexLinks Database::Impl::catalog_links() {
  IndexLinks links;
  auto rves = catalog->prepare("SELECT key, shard FROM rves");
  while (rves.step()) links.rves.emplace(rves.text(0), rves.text(1));
  auto jobs = catalog->prepare("SELECT key, shard, kind, shard_row FROM jobs WHERE status = 'done'");
  while (jobs.step()) links.jobs.emplace(jobs.text(0), JobLink{jobs.text(1), jobs.text(2), jobs.integer(3)});
  return links;
}

std::int64_t Database::Impl::generation() {
  auto q = catalog->prepare("SELECT value FROM generation");
  return q.step() ? q.integer(0) : -1;
}

void Database::Impl::bump_generation() { catalog->execute("UPDATE generation SET value = value + 1"); }

void Database::Impl::write_index() {
  write_response_index(directory, catalog_links(), generation());
  index_dirty = false;
  last_index = std::chrono::steady_clock::now();
}

void Database::Impl::maybe_write_index() {
  if (index_dirty && std::chrono::steady_clock::now() - last_index >= index_interval) write_index();
}

/// Then it links exactly what the catalog holds (a writer's open need not rebuild it: a rerun
/// that reuses every job writes no HDF5). One attribute read; verify() compares in full.
bool Database::Impl::index_current() {
  const auto built = response_index_generation(directory / "responses.h5");
  return built >= 0 && built == generation();
}

/// A writer is refused in one line, before it touches anything, where it could not store:
/// another user's database, a read-only mount (readers still open it read-only).
void Database::Impl::require_writable_directory() {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) fail("cannot create the directory: " + error.message());
  for (const fs::path& path : {directory, directory / catalog_name}) {
    if (path != directory && !fs::exists(path)) continue;
    if (::access(path.c_str(), W_OK) != 0)
      fail(fmt::format("{} is not writable ({}): a writer (a campaign, gc, verify --repair) cannot store into it; "
                       "reading works (rvedb list, show, verify, moduli, export, the FEM's lookups)",
                       path == directory ? std::string("the directory") : std::string(catalog_name),
                       std::strerror(errno)));
  }
}

Database::Database(const fs::path& directory, Mode mode, OpenOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.directory = directory;
  d.mode = mode;
  d.context = "database " + directory.string();
  const bool has_catalog = fs::exists(directory / catalog_name);
  if (mode == Mode::read_only) {
    if (!fs::is_directory(directory)) d.fail("not a database (no such directory)");
    if (!has_catalog) d.fail(std::string("not a database (no ") + catalog_name + ")");
  } else {
    if (fs::exists(directory) && !fs::is_directory(directory)) d.fail("exists and is not a directory");
    if (!has_catalog && fs::is_directory(directory)) {
      // Empty, or holding only what a writer killed while creating leaves (.lock, .tmp-*).
      for (const auto& entry : fs::directory_iterator(directory)) {
        const auto name = entry.path().filename().string();
        if (name != ".lock" && name.rfind(temporary_prefix, 0) != 0)
          d.fail(std::string("not a database (no ") + catalog_name + ") and not empty: refusing to create one there");
      }
    }
    d.require_writable_directory();
    d.lock.emplace(directory / ".lock", options.wait_for_lock, d.context);
    if (!Database::exists(directory)) d.create_catalog();
  }
  d.open_catalog();
  if (mode == Mode::write) {
    fs::create_directories(directory / "shards" / "jobs");
    fs::create_directories(directory / "shards" / "rves");
    // Recovery after a kill: temporary and uncommitted shards go, the index is rebuilt. Rows
    // of done jobs whose shard is missing or altered go too, so that this writer's campaign
    // computes them again instead of reusing what is lost.
    d.recovery = d.collect(false, false);
    if (!d.recovery.removed.empty())
      log::info("{}: removed {} leftover file(s) of an interrupted writer", d.context, d.recovery.removed.size());
  }
}

Database::~Database() {
  if (impl_ && impl_->mode == Mode::write && impl_->index_dirty) {
    try {
      impl_->write_index();
    } catch (const std::exception& e) {
      // While an error unwinds (a full disk) the user sees that error's one line; this is a
      // consequence, and verify reads a stale index as a note.
      if (std::uncaught_exceptions() > 0)
        log::info("{}: responses.h5 not rebuilt ({}); the next writer or gc rebuilds it", impl_->context, e.what());
      else log::warn("{}: responses.h5 not rebuilt ({}); the next writer or gc rebuilds it", impl_->context, e.what());
    }
  }
}

Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;

bool Database::exists(const fs::path& directory) { return fs::exists(directory / catalog_name); }

const fs::path& Database::directory() const { return impl_->directory; }
bool Database::writable() const { return impl_->mode == Mode::write; }

void Database::write_index() {
  impl_->require_writer("write_index");
  impl_->write_index();
}

}  // namespace polargrain::database
