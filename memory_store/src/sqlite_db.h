// Minimal RAII wrapper over the SQLite C API: a connection and prepared
// statements whose failures come back as Status values (never exceptions).
// Not thread-safe: the owner (LtmStore) serialises access to one connection.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/status.h"

namespace locomem::memory::sqlite {

class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Binders use 1-based parameter indexes, as SQLite does.
  Status Bind(int index, std::int64_t value);
  Status Bind(int index, double value);
  Status Bind(int index, std::string_view text);
  Status BindNull(int index);
  Status BindBlob(int index, std::span<const float> floats);
  /// Binds `bytes` as a BLOB, byte for byte.
  Status BindBytes(int index, std::string_view bytes);

  /// Advances; returns true while a row is available, false when done.
  Result<bool> Step();
  /// Step() expecting completion (no rows), then Reset().
  Status Run();
  void Reset();

  std::int64_t ColumnInt(int col) const;
  double ColumnDouble(int col) const;
  std::string ColumnText(int col) const;
  /// A BLOB (or TEXT) column's bytes as they are stored.
  std::string ColumnBytes(int col) const;
  bool ColumnIsNull(int col) const;
  /// Reads a BLOB of little-endian float32 values. DATA_LOSS if its size is not a multiple of 4.
  Result<std::vector<float>> ColumnFloats(int col) const;

 private:
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

class Database {
 public:
  Database() = default;
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  /// Opens (creating when missing) the file at `path`; ":memory:" works too.
  static Result<Database> Open(const std::string& path);

  Status Exec(const std::string& sql);
  Result<Statement> Prepare(std::string_view sql);
  /// The connection's prepared statement for `sql`, prepared on first use and
  /// kept until Close(): for the SQL a hot path repeats (every group commit
  /// runs the same inserts, savepoints and COMMIT), which is then parsed once
  /// per connection instead of once per call. The caller leaves it reset
  /// (Statement::Run does); the pointer stays valid until Close().
  Result<Statement*> Cached(std::string_view sql);
  /// Exec of one statement that returns no rows, through Cached().
  Status ExecCached(std::string_view sql);
  std::int64_t LastInsertRowId() const;
  sqlite3* handle() const { return db_; }
  /// Closes; returns the close error, if any. Idempotent.
  Status Close();

 private:
  explicit Database(sqlite3* db) : db_(db) {}
  sqlite3* db_ = nullptr;
  std::map<std::string, Statement, std::less<>> cached_;  // finalised before the connection closes
};

/// RAII transaction: BEGIN IMMEDIATE on Begin(), ROLLBACK on destruction unless committed.
class Transaction {
 public:
  explicit Transaction(Database& db) : db_(db) {}
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  Status Begin();
  Status Commit();

 private:
  Database& db_;
  bool open_ = false;
};

}  // namespace locomem::memory::sqlite
