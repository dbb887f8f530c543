#include "sqlite_db.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include <cstring>
#include <optional>
#include <string>
#include <utility>

namespace locomem::memory::sqlite {
namespace {

/// Why a failed write is a lack of space, if it is one. SQLite maps ENOSPC to
/// SQLITE_FULL only for some writes and EFBIG (a file-size limit) never; the
/// rest come as SQLITE_IOERR_WRITE without a reliable errno
/// (sqlite3_system_errno reads errno after it was overwritten), so the
/// file system and the process limit are checked directly.
std::optional<std::string> NoSpaceReason(sqlite3* db) {
  const int ext = sqlite3_extended_errcode(db);
  if (ext != SQLITE_IOERR_WRITE && ext != SQLITE_IOERR_TRUNCATE && ext != SQLITE_IOERR_FSYNC &&
      ext != SQLITE_IOERR_SHMSIZE && ext != SQLITE_IOERR)
    return std::nullopt;
  const char* file = sqlite3_db_filename(db, "main");
  if (file == nullptr || *file == '\0') return std::nullopt;
  const std::string path(file);
  const std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/') + 1);
  struct statvfs fs {};
  if (::statvfs(dir.c_str(), &fs) == 0 &&
      static_cast<unsigned long long>(fs.f_bavail) * fs.f_frsize < (1ull << 20)) {
    return std::string("the file system is full");
  }
  rlimit lim{};
  if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    for (const std::string& f : {path, path + "-wal", path + "-journal"}) {
      struct stat st {};
      // A write past the limit stops at it: the file ends within a page or so of it.
      if (::stat(f.c_str(), &st) == 0 && static_cast<rlim_t>(st.st_size) + (256u << 10) >= lim.rlim_cur) {
        return "the process file size limit (RLIMIT_FSIZE, " + std::to_string(lim.rlim_cur) +
               " bytes) is reached";
      }
    }
  }
  return std::nullopt;
}

Status FromCode(sqlite3* db, int rc, std::string_view what) {
  const char* msg = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  std::string text = std::string(what) + ": " + (msg != nullptr ? msg : "unknown SQLite error");
  const char* file = db != nullptr ? sqlite3_db_filename(db, "main") : nullptr;
  const std::string where = file != nullptr && *file ? std::string(" '") + file + "'" : std::string();
  if ((rc & 0xff) == SQLITE_IOERR && db != nullptr) {
    if (auto why = NoSpaceReason(db)) {
      return ResourceExhausted(text + ": no space left for the LTM database" + where + " (" + *why +
                               "); the write was not stored");
    }
    text += " (SQLite extended code " + std::to_string(sqlite3_extended_errcode(db)) + ")";
  }
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Unavailable(std::move(text));
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return DataLoss(std::move(text));
    case SQLITE_FULL:
      return ResourceExhausted(text + ": no space left for the LTM database" + where +
                               "; the write was not stored");
    case SQLITE_CONSTRAINT:
      return {StatusCode::kAlreadyExists, std::move(text)};
    case SQLITE_READONLY:
      return FailedPrecondition(
          text + ": the LTM database" + where +
          " is read-only (check the permissions of the file and its directory, and the mount)");
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
      return FailedPrecondition(std::move(text));
    default:
      return Internal(std::move(text));
  }
}

}  // namespace

Statement::Statement(Statement&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), stmt_(std::exchange(other.stmt_, nullptr)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    if (stmt_ != nullptr) sqlite3_finalize(stmt_);
    db_ = std::exchange(other.db_, nullptr);
    stmt_ = std::exchange(other.stmt_, nullptr);
  }
  return *this;
}

Statement::~Statement() {
  if (stmt_ != nullptr) sqlite3_finalize(stmt_);
}

Status Statement::Bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  return rc == SQLITE_OK ? Status::Ok() : FromCode(db_, rc, "bind");
}

Status Statement::Bind(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  return rc == SQLITE_OK ? Status::Ok() : FromCode(db_, rc, "bind");
}

Status Statement::Bind(int index, std::string_view text) {
  const int rc =
      sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  return rc == SQLITE_OK ? Status::Ok() : FromCode(db_, rc, "bind");
}

Status Statement::BindNull(int index) {
  const int rc = sqlite3_bind_null(stmt_, index);
  return rc == SQLITE_OK ? Status::Ok() : FromCode(db_, rc, "bind");
}

Status Statement::BindBlob(int index, std::span<const float> floats) {
  // Stored as the host's float32 layout; every supported target is little-endian.
  const int rc =
      sqlite3_bind_blob(stmt_, index, floats.data(), static_cast<int>(floats.size_bytes()), SQLITE_TRANSIENT);
  return rc == SQLITE_OK ? Status::Ok() : FromCode(db_, rc, "bind");
}

Status Statement::BindBytes(int index, std::string_view bytes) {
  const int rc =
      sqlite3_bind_blob(stmt_, index, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
  return rc == SQLITE_OK ? Status::Ok() : FromCode(db_, rc, "bind");
}

Result<bool> Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return FromCode(db_, rc, "step");
}

Status Statement::Run() {
  auto r = Step();
  Reset();
  if (!r.ok()) return r.status();
  return Status::Ok();
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::ColumnInt(int col) const {
  return sqlite3_column_int64(stmt_, col);
}
double Statement::ColumnDouble(int col) const {
  return sqlite3_column_double(stmt_, col);
}

std::string Statement::ColumnText(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p != nullptr ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n))
                      : std::string();
}

std::string Statement::ColumnBytes(int col) const {
  const void* p = sqlite3_column_blob(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p != nullptr ? std::string(static_cast<const char*>(p), static_cast<std::size_t>(n)) : std::string();
}

bool Statement::ColumnIsNull(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}

Result<std::vector<float>> Statement::ColumnFloats(int col) const {
  const void* p = sqlite3_column_blob(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  if (n % static_cast<int>(sizeof(float)) != 0) {
    return DataLoss("embedding BLOB of " + std::to_string(n) +
                    " bytes is not a whole number of float32 values");
  }
  std::vector<float> out(static_cast<std::size_t>(n) / sizeof(float));
  if (n > 0) std::memcpy(out.data(), p, static_cast<std::size_t>(n));
  return out;
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), cached_(std::move(other.cached_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    (void)Close();
    db_ = std::exchange(other.db_, nullptr);
    cached_ = std::move(other.cached_);
  }
  return *this;
}

Database::~Database() {
  (void)Close();
}

Result<Database> Database::Open(const std::string& path) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db,
                                 SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status s = FromCode(db, rc, "cannot open SQLite database '" + path + "'");
    sqlite3_close(db);
    return s;
  }
  sqlite3_extended_result_codes(db, 1);
  return Database(db);
}

Status Database::Exec(const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  if (rc == SQLITE_OK) return Status::Ok();
  Status s = FromCode(db_, rc, "SQL '" + sql.substr(0, 60) + "'");
  sqlite3_free(err);
  return s;
}

Result<Statement> Database::Prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) return FromCode(db_, rc, "prepare '" + std::string(sql.substr(0, 60)) + "'");
  return Statement(db_, stmt);
}

Result<Statement*> Database::Cached(std::string_view sql) {
  auto it = cached_.find(sql);
  if (it == cached_.end()) {
    LOCOMEM_ASSIGN_OR_RETURN(Statement stmt, Prepare(sql));
    it = cached_.emplace(std::string(sql), std::move(stmt)).first;
  }
  return &it->second;
}

Status Database::ExecCached(std::string_view sql) {
  LOCOMEM_ASSIGN_OR_RETURN(Statement * stmt, Cached(sql));
  return stmt->Run();
}

std::int64_t Database::LastInsertRowId() const {
  return sqlite3_last_insert_rowid(db_);
}

Status Database::Close() {
  if (db_ == nullptr) return Status::Ok();
  cached_.clear();  // sqlite3_close refuses a connection with live statements
  const int rc = sqlite3_close(db_);
  if (rc != SQLITE_OK) return FromCode(db_, rc, "close");
  db_ = nullptr;
  return Status::Ok();
}

Transaction::~Transaction() {
  if (open_) (void)db_.Exec("ROLLBACK");
}

Status Transaction::Begin() {
  LOCOMEM_RETURN_IF_ERROR(db_.ExecCached("BEGIN IMMEDIATE"));
  open_ = true;
  return Status::Ok();
}

Status Transaction::Commit() {
  LOCOMEM_RETURN_IF_ERROR(db_.ExecCached("COMMIT"));
  open_ = false;
  return Status::Ok();
}

}  // namespace locomem::memory::sqlite
