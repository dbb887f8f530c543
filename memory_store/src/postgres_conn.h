// A thin libpq wrapper for the PostgreSQL system of record
// (postgres_records.cc): one connection, parameterised statements only,
// results in binary format, errors as Status with a kind derived from the
// SQLSTATE.
#pragma once

#include <libpq-fe.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/status.h"

namespace locomem::memory::pg {

/// One statement parameter: NULL, a text value, or binary bytes (bytea).
struct Param {
  std::optional<std::string> value;
  bool binary = false;

  static Param Null() { return {}; }
  static Param Text(std::string_view v) { return {std::string(v), false}; }
  static Param Int(std::int64_t v) { return {std::to_string(v), false}; }
  /// Round-trips exactly (17 significant digits).
  static Param Double(double v);
  static Param Bytes(std::string_view v) { return {std::string(v), true}; }
  /// float32 values in machine byte order (the SQLite store's BLOB layout).
  static Param Floats(std::span<const float> v);
  /// A bigint[] literal ("{1,2,3}") for `= ANY($n::bigint[])`.
  static Param Ints(std::span<const std::int64_t> v);
};

/// A query result (binary format); rows x columns.
class Rows {
 public:
  Rows() = default;
  explicit Rows(PGresult* res) : res_(res, &PQclear) {}
  int size() const { return res_ ? PQntuples(res_.get()) : 0; }
  bool IsNull(int row, int col) const { return PQgetisnull(res_.get(), row, col) != 0; }
  /// int2 / int4 / int8 columns.
  std::int64_t Int(int row, int col) const;
  /// float8 columns.
  double Double(int row, int col) const;
  /// text and bytea columns, raw bytes.
  std::string Bytes(int row, int col) const;
  /// A bytea column of float32 values; DATA_LOSS when its length is not a multiple of 4.
  Result<std::vector<float>> Floats(int row, int col) const;
  /// Rows affected by an INSERT / UPDATE / DELETE.
  std::int64_t affected() const;

 private:
  std::shared_ptr<PGresult> res_;
};

class Connection {
 public:
  /// Connects with `dsn` (a libpq connection string or URI); adds
  /// connect_timeout when the DSN names none.
  static Result<std::unique_ptr<Connection>> Open(const std::string& dsn, int connect_timeout_seconds);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// One statement with parameters $1..$n. A lost connection is
  /// re-established first when no transaction is open.
  Result<Rows> Exec(std::string_view sql, const std::vector<Param>& params = {});
  /// The same, through a statement prepared once per connection under `name`.
  Result<Rows> ExecPrepared(const std::string& name, std::string_view sql, const std::vector<Param>& params);

  Status Begin();
  Status Commit();
  /// Best effort (the transaction is gone either way once the connection is).
  void Rollback();
  /// Waits up to `timeout` for a NOTIFY on a channel this connection LISTENs
  /// to (all pending ones are consumed): true when one arrived.
  /// UNAVAILABLE when the connection is lost.
  Result<bool> WaitForNotification(std::chrono::milliseconds timeout);
  bool in_transaction() const { return in_transaction_; }
  bool is_open() const { return conn_ != nullptr; }
  void Close();

 private:
  explicit Connection(PGconn* conn) : conn_(conn) {}
  Status EnsureConnected();
  Result<Rows> Check(PGresult* res, std::string_view what);

  PGconn* conn_ = nullptr;
  std::map<std::string, bool> prepared_;
  bool in_transaction_ = false;
};

}  // namespace locomem::memory::pg
