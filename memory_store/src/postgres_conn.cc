#include "postgres_conn.h"

#include <arpa/inet.h>
#include <poll.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "locomem/memory/postgres_records.h"

namespace locomem::memory::pg {
namespace {

// PostgreSQL type OIDs of the columns the store reads (pg_type.h).
constexpr Oid kInt2 = 21;
constexpr Oid kInt4 = 23;
constexpr Oid kInt8 = 20;

std::uint64_t Be64(const char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

std::string Trimmed(const char* message) {
  std::string s = message != nullptr ? message : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The Status kind of a SQLSTATE (PostgreSQL appendix A).
StatusCode CodeOf(const std::string& sqlstate) {
  if (sqlstate == "23505") return StatusCode::kAlreadyExists;         // unique_violation
  if (sqlstate.rfind("08", 0) == 0) return StatusCode::kUnavailable;  // connection exception
  if (sqlstate == "57P01" || sqlstate == "57P02" || sqlstate == "57P03") return StatusCode::kUnavailable;
  if (sqlstate == "40001" || sqlstate == "40P01") return StatusCode::kAborted;  // serialization, deadlock
  if (sqlstate.rfind("53", 0) == 0) return StatusCode::kResourceExhausted;      // insufficient resources
  if (sqlstate.rfind("28", 0) == 0) return StatusCode::kUnauthenticated;        // invalid authorization
  if (sqlstate.rfind("22", 0) == 0) return StatusCode::kInvalidArgument;        // data exception
  if (sqlstate == "42501") return StatusCode::kPermissionDenied;
  return StatusCode::kInternal;
}

}  // namespace

Param Param::Double(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return {std::string(buf), false};
}

Param Param::Floats(std::span<const float> v) {
  return {std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)), true};
}

Param Param::Ints(std::span<const std::int64_t> v) {
  std::string s = "{";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) s += ',';
    s += std::to_string(v[i]);
  }
  s += '}';
  return {std::move(s), false};
}

std::int64_t Rows::Int(int row, int col) const {
  const char* p = PQgetvalue(res_.get(), row, col);
  switch (PQftype(res_.get(), col)) {
    case kInt2:
      return static_cast<std::int16_t>((static_cast<unsigned char>(p[0]) << 8) |
                                       static_cast<unsigned char>(p[1]));
    case kInt4: {
      std::uint32_t v = 0;
      std::memcpy(&v, p, 4);
      return static_cast<std::int32_t>(ntohl(v));
    }
    case kInt8:
      return static_cast<std::int64_t>(Be64(p));
    default:
      return 0;
  }
}

double Rows::Double(int row, int col) const {
  const std::uint64_t bits = Be64(PQgetvalue(res_.get(), row, col));
  double d = 0.0;
  std::memcpy(&d, &bits, sizeof(d));
  return d;
}

std::string Rows::Bytes(int row, int col) const {
  return std::string(PQgetvalue(res_.get(), row, col),
                     static_cast<std::size_t>(PQgetlength(res_.get(), row, col)));
}

Result<std::vector<float>> Rows::Floats(int row, int col) const {
  if (IsNull(row, col)) return std::vector<float>{};
  const auto length = static_cast<std::size_t>(PQgetlength(res_.get(), row, col));
  if (length % sizeof(float) != 0) {
    return DataLoss("stored vector of " + std::to_string(length) + " bytes is not float32 values");
  }
  std::vector<float> out(length / sizeof(float));
  std::memcpy(out.data(), PQgetvalue(res_.get(), row, col), length);
  return out;
}

std::int64_t Rows::affected() const {
  const char* n = PQcmdTuples(res_.get());
  return n != nullptr && *n != '\0' ? std::atoll(n) : 0;
}

Result<std::unique_ptr<Connection>> Connection::Open(const std::string& dsn, int connect_timeout_seconds) {
  std::vector<const char*> keys{"dbname", "fallback_application_name"};
  std::vector<const char*> values{dsn.c_str(), "locomem"};
  const std::string timeout = std::to_string(connect_timeout_seconds);
  if (dsn.find("connect_timeout") == std::string::npos) {
    keys.push_back("connect_timeout");
    values.push_back(timeout.c_str());
  }
  keys.push_back(nullptr);
  values.push_back(nullptr);
  PGconn* conn = PQconnectdbParams(keys.data(), values.data(), /*expand_dbname=*/1);
  if (conn == nullptr) return ResourceExhausted("libpq could not allocate a connection");
  if (PQstatus(conn) != CONNECTION_OK) {
    const std::string message = Trimmed(PQerrorMessage(conn));
    PQfinish(conn);
    return Unavailable("cannot connect to PostgreSQL: " + message);
  }
  // Server notices ("relation ... already exists, skipping") are not errors
  // and must not reach stderr.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  return std::unique_ptr<Connection>(new Connection(conn));
}

Connection::~Connection() {
  Close();
}

void Connection::Close() {
  if (conn_ != nullptr) PQfinish(conn_);
  conn_ = nullptr;
  prepared_.clear();
  in_transaction_ = false;
}

Status Connection::EnsureConnected() {
  if (conn_ == nullptr) return Unavailable("the PostgreSQL connection is closed");
  if (PQstatus(conn_) == CONNECTION_OK) return Status::Ok();
  if (in_transaction_) return Unavailable("the PostgreSQL connection was lost inside a transaction");
  PQreset(conn_);
  prepared_.clear();
  if (PQstatus(conn_) != CONNECTION_OK) {
    return Unavailable("PostgreSQL connection lost and not re-established: " +
                       Trimmed(PQerrorMessage(conn_)));
  }
  return Status::Ok();
}

Result<Rows> Connection::Check(PGresult* res, std::string_view what) {
  const ExecStatusType st = res != nullptr ? PQresultStatus(res) : PGRES_FATAL_ERROR;
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) return Rows(res);
  const char* state = res != nullptr ? PQresultErrorField(res, PG_DIAG_SQLSTATE) : nullptr;
  std::string sqlstate = state != nullptr ? state : "";
  std::string message = Trimmed(res != nullptr ? PQresultErrorMessage(res) : PQerrorMessage(conn_));
  if (message.empty()) message = Trimmed(PQerrorMessage(conn_));
  if (res != nullptr) PQclear(res);
  StatusCode code = CodeOf(sqlstate);
  if (PQstatus(conn_) != CONNECTION_OK) code = StatusCode::kUnavailable;
  return Status(code, "PostgreSQL " + std::string(what) + ": " + message);
}

namespace {

struct Marshalled {
  std::vector<const char*> values;
  std::vector<int> lengths;
  std::vector<int> formats;
};

Marshalled Marshal(const std::vector<Param>& params) {
  Marshalled m;
  for (const Param& p : params) {
    m.values.push_back(p.value ? p.value->data() : nullptr);
    m.lengths.push_back(p.value ? static_cast<int>(p.value->size()) : 0);
    m.formats.push_back(p.binary ? 1 : 0);
  }
  return m;
}

}  // namespace

Result<Rows> Connection::Exec(std::string_view sql, const std::vector<Param>& params) {
  LOCOMEM_RETURN_IF_ERROR(EnsureConnected());
  const Marshalled m = Marshal(params);
  const std::string text(sql);
  PGresult* res = PQexecParams(conn_, text.c_str(), static_cast<int>(params.size()), nullptr, m.values.data(),
                               m.lengths.data(), m.formats.data(), /*resultFormat=*/1);
  return Check(res, "statement");
}

Result<Rows> Connection::ExecPrepared(const std::string& name, std::string_view sql,
                                      const std::vector<Param>& params) {
  LOCOMEM_RETURN_IF_ERROR(EnsureConnected());
  if (prepared_.count(name) == 0) {
    const std::string text(sql);
    PGresult* res = PQprepare(conn_, name.c_str(), text.c_str(), static_cast<int>(params.size()), nullptr);
    LOCOMEM_RETURN_IF_ERROR(Check(res, "prepare").status());
    prepared_[name] = true;
  }
  const Marshalled m = Marshal(params);
  PGresult* res = PQexecPrepared(conn_, name.c_str(), static_cast<int>(params.size()), m.values.data(),
                                 m.lengths.data(), m.formats.data(), /*resultFormat=*/1);
  return Check(res, "statement");
}

Status Connection::Begin() {
  LOCOMEM_RETURN_IF_ERROR(Exec("BEGIN").status());
  in_transaction_ = true;
  return Status::Ok();
}

Status Connection::Commit() {
  in_transaction_ = false;
  // Never through EnsureConnected: a COMMIT on a re-established connection
  // would "succeed" with no transaction behind it.
  if (conn_ == nullptr || PQstatus(conn_) != CONNECTION_OK) {
    return Unavailable("the PostgreSQL connection was lost before the commit: nothing was committed");
  }
  PGresult* res = PQexecParams(conn_, "COMMIT", 0, nullptr, nullptr, nullptr, nullptr, 1);
  const bool committed = res != nullptr && PQresultStatus(res) == PGRES_COMMAND_OK &&
                         std::strcmp(PQcmdStatus(res), "COMMIT") == 0;
  if (committed) {
    PQclear(res);
    return Status::Ok();
  }
  if (res != nullptr && PQresultStatus(res) == PGRES_COMMAND_OK) {
    // An aborted transaction answers COMMIT with ROLLBACK.
    PQclear(res);
    return Aborted("PostgreSQL rolled the transaction back at commit");
  }
  auto r = Check(res, "commit");
  if (PQstatus(conn_) != CONNECTION_OK) {
    return Unavailable(
        "the PostgreSQL connection was lost during the commit (it may or may not have "
        "committed): " +
        r.status().message());
  }
  return r.status();
}

Result<bool> Connection::WaitForNotification(std::chrono::milliseconds timeout) {
  if (conn_ == nullptr || PQstatus(conn_) != CONNECTION_OK)
    return Unavailable("the PostgreSQL connection is lost");
  auto drain = [&] {
    bool any = false;
    while (PGnotify* n = PQnotifies(conn_)) {
      any = true;
      PQfreemem(n);
    }
    return any;
  };
  if (PQconsumeInput(conn_) == 0)
    return Unavailable("PostgreSQL connection lost: " + Trimmed(PQerrorMessage(conn_)));
  if (drain()) return true;
  pollfd fd{PQsocket(conn_), POLLIN, 0};
  if (fd.fd < 0) return Unavailable("the PostgreSQL connection has no socket");
  const int ready = ::poll(&fd, 1, static_cast<int>(timeout.count()));
  if (ready <= 0) return false;  // timeout (or EINTR: the caller waits again)
  if (PQconsumeInput(conn_) == 0 || PQstatus(conn_) != CONNECTION_OK) {
    return Unavailable("PostgreSQL connection lost: " + Trimmed(PQerrorMessage(conn_)));
  }
  return drain();
}

void Connection::Rollback() {
  if (!in_transaction_) return;
  in_transaction_ = false;
  if (conn_ != nullptr && PQstatus(conn_) == CONNECTION_OK) (void)Exec("ROLLBACK");
}

}  // namespace locomem::memory::pg

namespace locomem::memory {

// Declared in postgres_records.h (the public face of the PostgreSQL store).
std::string RedactDsn(const std::string& dsn) {
  std::string out = dsn;
  // URI form: scheme://user:password@host...
  if (const auto scheme = out.find("://"); scheme != std::string::npos) {
    const auto at = out.find('@', scheme + 3);
    const auto colon = out.find(':', scheme + 3);
    if (at != std::string::npos && colon != std::string::npos && colon < at) {
      out.replace(colon + 1, at - colon - 1, "***");
    }
  }
  // key=value form and URI query parameters: password=...
  for (std::size_t pos = out.find("password"); pos != std::string::npos;
       pos = out.find("password", pos + 1)) {
    std::size_t eq = pos + 8;
    while (eq < out.size() && out[eq] == ' ') ++eq;
    if (eq >= out.size() || out[eq] != '=') continue;
    std::size_t start = eq + 1;
    while (start < out.size() && out[start] == ' ') ++start;
    std::size_t end = start;
    if (end < out.size() && out[end] == '\'') {
      ++end;
      while (end < out.size() && out[end] != '\'') end += out[end] == '\\' ? 2 : 1;
      end = std::min(end + 1, out.size());
    } else {
      while (end < out.size() && out[end] != ' ' && out[end] != '&') ++end;
    }
    out.replace(start, end - start, "***");
  }
  return out;
}

}  // namespace locomem::memory
