#pragma once
// A minimal RAII layer over SQLite's C API for the catalog: a connection, prepared
// statements with typed binds and columns, and a transaction guard. Failures throw
// polargrain::Error("<context>: <sqlite message>"). Internal to database/.
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace polargrain::database {

class SqliteStatement;

class SqliteConnection {
 public:
  /// `context` prefixes every error (e.g. "database DIR: catalog.sqlite").
  SqliteConnection(const std::filesystem::path& path, bool read_only, std::string context);
  ~SqliteConnection();
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;

  /// Runs one or more statements without results.
  void execute(const std::string& sql);
  SqliteStatement prepare(const std::string& sql);
  bool table_exists(const std::string& name);
  [[noreturn]] void fail(const std::string& what) const;
  sqlite3* handle() const { return db_; }
  const std::string& context() const { return context_; }

 private:
  sqlite3* db_ = nullptr;  // owned; closed by the destructor
  std::string context_;
};

class SqliteStatement {
 public:
  SqliteStatement(const SqliteConnection& connection, sqlite3_stmt* statement);
  ~SqliteStatement();
  SqliteStatement(SqliteStatement&& other) noexcept;
  SqliteStatement& operator=(SqliteStatement&&) = delete;
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  /// Binds are 1-based like SQLite's.
  SqliteStatement& bind(int index, const std::string& value);
  SqliteStatement& bind(int index, double value);
  SqliteStatement& bind(int index, std::int64_t value);
  SqliteStatement& bind_null(int index);
  /// Steps once: true when a row is available.
  bool step();
  /// Steps to completion (for statements without rows) and resets.
  void run();
  void reset();

  std::string text(int column) const;
  double real(int column) const;
  std::int64_t integer(int column) const;
  bool is_null(int column) const;

 private:
  const SqliteConnection* connection_;
  sqlite3_stmt* statement_;  // owned; finalized by the destructor
};

/// BEGIN IMMEDIATE ... COMMIT, rolled back when destroyed uncommitted.
class SqliteTransaction {
 public:
  explicit SqliteTransaction(SqliteConnection& connection);
  ~SqliteTransaction();
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  void commit();

 private:
  SqliteConnection& connection_;
  bool open_ = true;
};

}  // namespace polargrain::database
