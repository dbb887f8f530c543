#include "locomem/memory/postgres_stm.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <vector>

#include "locomem/memory/postgres_records.h"
#include "locomem/memory/stm_store.h"
#include "postgres_conn.h"
#include "postgres_schema.h"

namespace locomem::memory {
namespace {

using pg::Param;

// One statement: the session row moves forward only when the entry is not
// older than its newest (the row lock serialises replicas), the entry takes
// the new sequence number, and what left the window or the cap is deleted.
// Every CTE reads the statement's snapshot, so the count of entries left is
// the old count + 1 - the deleted ones.
constexpr const char* kAppendSql = R"sql(
WITH s AS (
  INSERT INTO stm_sessions AS t (session_id, appended, newest_timestamp, last_touched)
  VALUES ($1, 1, $2::float8, now())
  ON CONFLICT (session_id) DO UPDATE
    SET appended = t.appended + 1, newest_timestamp = EXCLUDED.newest_timestamp, last_touched = now()
    WHERE t.newest_timestamp <= EXCLUDED.newest_timestamp
  RETURNING appended),
e AS (
  INSERT INTO stm_entries (session_id, seq, captured_at, event_id, mode, command, environment, primary_object,
                           short_summary, confidence, vagueness, discrepancy, importance_score)
  SELECT $1, s.appended, $2::float8, $3, $4::integer, $5, $6, $7, $8, $9::float8, $10::float8, $11::float8,
         $12::float8
  FROM s RETURNING seq),
d AS (
  DELETE FROM stm_entries x USING s
  WHERE x.session_id = $1 AND (x.captured_at < $2::float8 - $13::float8 OR x.seq <= s.appended - $14::bigint)
  RETURNING 1)
SELECT (SELECT count(*) FROM stm_entries WHERE session_id = $1) + 1 - (SELECT count(*) FROM d)
FROM s, e)sql";

// Touches the session and reads its entries inside [at - retention, at],
// newest first (equal capture times: the later append first, as in process).
constexpr const char* kContextSql = R"sql(
WITH u AS (
  UPDATE stm_sessions SET last_touched = now() WHERE session_id = $1
  RETURNING newest_timestamp, appended),
w AS (SELECT newest_timestamp, appended, COALESCE($2::float8, newest_timestamp) AS at FROM u)
SELECT w.newest_timestamp, w.appended, e.captured_at, e.event_id, e.mode, e.command, e.environment,
       e.primary_object, e.short_summary, e.confidence, e.vagueness, e.discrepancy, e.importance_score
FROM w LEFT JOIN stm_entries e
  ON e.session_id = $1 AND e.captured_at <= w.at AND e.captured_at >= w.at - $3::float8
ORDER BY e.seq DESC)sql";

constexpr const char* kEvictSessionSql =
    "DELETE FROM stm_sessions WHERE session_id = $1 AND last_touched < now() - make_interval(secs => "
    "$2::float8)";
constexpr const char* kEvictAllSql =
    "DELETE FROM stm_sessions WHERE last_touched < now() - make_interval(secs => $1::float8)";

/// A fixed set of connections; Lease hands one out and takes it back.
class ConnectionPool {
 public:
  class Lease {
   public:
    Lease(ConnectionPool& pool, std::unique_ptr<pg::Connection> conn) : pool_(pool), conn_(std::move(conn)) {}
    ~Lease() { pool_.Return(std::move(conn_)); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    pg::Connection* operator->() { return conn_.get(); }

   private:
    ConnectionPool& pool_;
    std::unique_ptr<pg::Connection> conn_;
  };

  void Add(std::unique_ptr<pg::Connection> conn) { idle_.push_back(std::move(conn)); }
  Lease Acquire() {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return !idle_.empty(); });
    auto conn = std::move(idle_.back());
    idle_.pop_back();
    return Lease(*this, std::move(conn));
  }

 private:
  void Return(std::unique_ptr<pg::Connection> conn) {
    {
      std::lock_guard lock(mu_);
      idle_.push_back(std::move(conn));
    }
    cv_.notify_one();
  }

  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<pg::Connection>> idle_;
};

double IdleSeconds(const StmConfig& config) {
  return std::chrono::duration<double>(config.idle_eviction).count();
}

/// The database's error (its kind from the SQLSTATE) with the store named.
Status InDatabase(const Status& s, const std::string& name) {
  return s.WithContext("STM database '" + name + "'");
}

class PostgresStm final : public StmStore {
 public:
  PostgresStm(StmConfig config, std::string name) : config_(std::move(config)), name_(std::move(name)) {}
  ConnectionPool& pool() { return pool_; }

  Result<int> Append(const std::string& session_id, const StmEntry& entry) override {
    if (session_id.empty()) return InvalidArgument("session_id is empty");
    if (!std::isfinite(entry.timestamp)) return InvalidArgument("STM entry timestamp is not a finite number");
    auto conn = pool_.Acquire();
    LOCOMEM_RETURN_IF_ERROR(EvictIfIdle(conn, session_id));
    auto r = conn->ExecPrepared(
        "stm_append", kAppendSql,
        {Param::Text(session_id), Param::Double(entry.timestamp), Param::Text(entry.event_id),
         Param::Int(static_cast<std::int64_t>(entry.mode)), Param::Text(entry.command),
         Param::Text(entry.environment), Param::Text(entry.primary_object), Param::Text(entry.short_summary),
         Param::Double(entry.scores.confidence), Param::Double(entry.scores.vagueness),
         Param::Double(entry.scores.discrepancy), Param::Double(entry.scores.importance),
         Param::Double(config_.retention_seconds),
         Param::Int(static_cast<std::int64_t>(config_.max_entries_per_session))});
    if (!r.ok()) return InDatabase(r.status(), name_);
    if (r->size() == 0) {
      auto newest = conn->Exec("SELECT newest_timestamp FROM stm_sessions WHERE session_id = $1",
                               {Param::Text(session_id)});
      const double at = newest.ok() && newest->size() > 0 ? newest->Double(0, 0) : entry.timestamp;
      return FailedPrecondition("STM timestamp goes backwards in session '" + session_id +
                                "': " + FormatStmTimestamp(entry.timestamp) +
                                " is older than the newest entry at " + FormatStmTimestamp(at));
    }
    return static_cast<int>(r->Int(0, 0));
  }

  Result<StmContext> Context(const std::string& session_id, std::optional<double> as_of) override {
    auto conn = pool_.Acquire();
    LOCOMEM_RETURN_IF_ERROR(EvictIfIdle(conn, session_id));
    auto r = conn->ExecPrepared("stm_context", kContextSql,
                                {Param::Text(session_id), as_of ? Param::Double(*as_of) : Param::Null(),
                                 Param::Double(config_.retention_seconds)});
    if (!r.ok()) return InDatabase(r.status(), name_);
    StmContext context;
    if (r->size() == 0) return context;
    context.newest_timestamp = r->Double(0, 0);
    context.session_events = r->Int(0, 1);
    for (int i = 0; i < r->size(); ++i) {
      if (r->IsNull(i, 2)) continue;  // the session has no entry in the window
      StmEntry e;
      e.timestamp = r->Double(i, 2);
      e.event_id = r->Bytes(i, 3);
      e.mode = static_cast<Mode>(r->Int(i, 4));
      e.command = r->Bytes(i, 5);
      e.environment = r->Bytes(i, 6);
      e.primary_object = r->Bytes(i, 7);
      e.short_summary = r->Bytes(i, 8);
      e.scores = Scores{r->Double(i, 9), r->Double(i, 10), r->Double(i, 11), r->Double(i, 12)};
      context.lines.push_back(FormatStmLine(e));
      context.entries.push_back(std::move(e));
    }
    return context;
  }

  Result<bool> Clear(const std::string& session_id) override {
    auto conn = pool_.Acquire();
    auto r = conn->Exec("DELETE FROM stm_sessions WHERE session_id = $1", {Param::Text(session_id)});
    if (!r.ok()) return InDatabase(r.status(), name_);
    return r->affected() > 0;
  }

  Result<std::vector<SessionSummary>> List() override {
    LOCOMEM_RETURN_IF_ERROR(EvictIdle().status());
    auto conn = pool_.Acquire();
    auto r = conn->Exec(
        "SELECT s.session_id, count(e.seq), s.newest_timestamp FROM stm_sessions s "
        "LEFT JOIN stm_entries e USING (session_id) GROUP BY s.session_id, s.newest_timestamp "
        "ORDER BY s.session_id COLLATE \"C\"");
    if (!r.ok()) return InDatabase(r.status(), name_);
    std::vector<SessionSummary> out;
    for (int i = 0; i < r->size(); ++i) {
      out.push_back({r->Bytes(i, 0), static_cast<int>(r->Int(i, 1)), r->Double(i, 2)});
    }
    return out;
  }

  Result<std::size_t> EvictIdle() override {
    if (config_.idle_eviction.count() == 0) return std::size_t{0};
    auto conn = pool_.Acquire();
    auto r = conn->Exec(kEvictAllSql, {Param::Double(IdleSeconds(config_))});
    if (!r.ok()) return InDatabase(r.status(), name_);
    return static_cast<std::size_t>(r->affected());
  }

  Result<std::size_t> SessionCount() override {
    auto conn = pool_.Acquire();
    auto r = conn->Exec("SELECT count(*) FROM stm_sessions");
    if (!r.ok()) return InDatabase(r.status(), name_);
    return static_cast<std::size_t>(r->Int(0, 0));
  }

  std::string Describe() const override { return name_; }

 private:
  /// A session idle past the eviction starts afresh, as in process: its
  /// entries and its sequence are gone before the call reads or appends.
  Status EvictIfIdle(ConnectionPool::Lease& conn, const std::string& session_id) {
    if (config_.idle_eviction.count() == 0) return Status::Ok();
    auto r = conn->ExecPrepared("stm_evict_session", kEvictSessionSql,
                                {Param::Text(session_id), Param::Double(IdleSeconds(config_))});
    return r.ok() ? Status::Ok() : InDatabase(r.status(), name_);
  }

  StmConfig config_;
  std::string name_;
  ConnectionPool pool_;
};

}  // namespace

Result<std::unique_ptr<StmStore>> OpenPostgresStm(const StmConfig& config, const PostgresOptions& postgres) {
  if (postgres.dsn.empty()) {
    return InvalidArgument("stm store is postgres but no DSN is set (ltm.postgres.dsn or LOCOMEM_PG_DSN)");
  }
  const std::string name = "postgres:" + RedactDsn(postgres.dsn);
  auto stm = std::make_unique<PostgresStm>(config, name);
  for (std::size_t i = 0; i < config.postgres_connections; ++i) {
    auto conn = pg::Connection::Open(postgres.dsn, postgres.connect_timeout_seconds);
    if (!conn.ok()) return InDatabase(conn.status(), name);
    if (i == 0) LOCOMEM_RETURN_IF_ERROR(MigratePostgres(**conn, name));
    stm->pool().Add(std::move(*conn));
  }
  return std::unique_ptr<StmStore>(std::move(stm));
}

}  // namespace locomem::memory
