// LtmRecords over PostgreSQL (postgres_records.h).
#include "locomem/memory/postgres_records.h"

#include <algorithm>
#include <iterator>
#include <set>
#include <unordered_map>

#include "postgres_conn.h"
#include "postgres_decisions.h"
#include "postgres_rows.h"
#include "postgres_schema.h"

namespace locomem::memory {
namespace {

using pg::Param;

// Rows fetched per statement when scanning (keyset pagination on row_id).
constexpr int kScanPage = 2048;
// Advisory lock taken by every write before it numbers its changes, so that
// change sequences follow commit order ("ltmchg" in ASCII).
constexpr std::int64_t kChangeLock = 0x6c746d636867;
constexpr const char* kChangeChannel = "ltm_changes";
// Class half of the per-namespace maintenance advisory lock ("lm" in ASCII).
constexpr std::int64_t kMaintenanceLockClass = 0x6c6d;

class PostgresRecords final : public LtmRecords {
 public:
  PostgresRecords(std::string name, PostgresOptions options, std::unique_ptr<pg::Connection> conn)
      : name_(std::move(name)), options_(std::move(options)), conn_(std::move(conn)) {}

  const std::string& name() const override { return name_; }
  std::optional<std::string> file_path() const override { return std::nullopt; }
  StoreKind kind() const override { return StoreKind::kPostgres; }
  bool is_open() const override { return conn_->is_open(); }
  Status Close() override {
    conn_->Close();
    listen_.reset();
    return Status::Ok();
  }

  Result<std::vector<NamespaceRecord>> Namespaces() override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec("SELECT name, text_dim, image_dim FROM ltm_namespaces"));
    std::vector<NamespaceRecord> out;
    for (int i = 0; i < r.size(); ++i) {
      out.push_back({r.Bytes(i, 0), static_cast<int>(r.Int(i, 1)), static_cast<int>(r.Int(i, 2))});
    }
    return out;
  }

  Status ScanEvents(const std::string& ns, bool with_embeddings,
                    const std::function<Status(RecordRow&&)>& fn) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    std::string sql = std::string("SELECT ") + kPgEventColumns;
    if (with_embeddings) sql += ", text_embedding, image_embedding";
    sql += " FROM ltm_events WHERE row_id > $1 AND ($2 = '' OR namespace = $2) ORDER BY row_id LIMIT " +
           std::to_string(kScanPage);
    std::int64_t after = 0;
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(sql, {Param::Int(after), Param::Text(ns)}));
      for (int i = 0; i < r.size(); ++i) {
        LOCOMEM_ASSIGN_OR_RETURN(RecordRow row, ReadRow(r, i, with_embeddings));
        after = row.row;
        LOCOMEM_RETURN_IF_ERROR(fn(std::move(row)));
      }
      if (r.size() < kScanPage) return Status::Ok();
    }
  }

  Status ScanEmbeddings(
      const std::string& ns, const std::vector<std::int64_t>* rows,
      const std::function<Status(std::int64_t, std::vector<float>&&, std::vector<float>&&)>& fn) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    auto deliver = [&](const pg::Rows& r, std::int64_t* last) -> Status {
      for (int i = 0; i < r.size(); ++i) {
        LOCOMEM_ASSIGN_OR_RETURN(auto text, r.Floats(i, 1));
        LOCOMEM_ASSIGN_OR_RETURN(auto image, r.Floats(i, 2));
        *last = r.Int(i, 0);
        LOCOMEM_RETURN_IF_ERROR(fn(*last, std::move(text), std::move(image)));
      }
      return Status::Ok();
    };
    std::int64_t last = 0;
    if (rows == nullptr) {
      const std::string sql =
          "SELECT row_id, text_embedding, image_embedding FROM ltm_events WHERE namespace = $1 AND row_id > "
          "$2 "
          "ORDER BY row_id LIMIT " +
          std::to_string(kScanPage);
      while (true) {
        LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(sql, {Param::Text(ns), Param::Int(last)}));
        LOCOMEM_RETURN_IF_ERROR(deliver(r, &last));
        if (r.size() < kScanPage) return Status::Ok();
      }
    }
    for (std::size_t start = 0; start < rows->size(); start += kScanPage) {
      const std::size_t n = std::min<std::size_t>(kScanPage, rows->size() - start);
      const std::span<const std::int64_t> page(rows->data() + start, n);
      LOCOMEM_ASSIGN_OR_RETURN(auto r,
                               conn_->Exec("SELECT row_id, text_embedding, image_embedding FROM "
                                           "ltm_events WHERE row_id = ANY($1::bigint[]) ORDER BY row_id",
                                           {Param::Ints(page)}));
      if (static_cast<std::size_t>(r.size()) != n) {
        return Internal("event rows vanished from '" + name_ + "' while loading");
      }
      LOCOMEM_RETURN_IF_ERROR(deliver(r, &last));
    }
    return Status::Ok();
  }

  Result<RecordRow> ReadEvent(std::int64_t row) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(std::string("SELECT ") + kPgEventColumns +
                                                     ", text_embedding, image_embedding FROM ltm_events "
                                                     "WHERE row_id = $1",
                                                 {Param::Int(row)}));
    if (r.size() == 0) return NotFound("no event row " + std::to_string(row) + " in '" + name_ + "'");
    return ReadRow(r, 0, true);
  }

  Status ReadEvents(const std::vector<std::int64_t>& rows,
                    const std::function<Status(RecordRow&&)>& fn) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    for (std::size_t start = 0; start < rows.size(); start += kScanPage) {
      const std::span<const std::int64_t> page(rows.data() + start,
                                               std::min<std::size_t>(kScanPage, rows.size() - start));
      LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(std::string("SELECT ") + kPgEventColumns +
                                                       ", text_embedding, image_embedding FROM ltm_events "
                                                       "WHERE row_id = ANY($1::bigint[]) ORDER BY row_id",
                                                   {Param::Ints(page)}));
      for (int i = 0; i < r.size(); ++i) {
        LOCOMEM_ASSIGN_OR_RETURN(RecordRow row, ReadRow(r, i, true));
        LOCOMEM_RETURN_IF_ERROR(fn(std::move(row)));
      }
    }
    return Status::Ok();
  }

  bool logs_changes() const override { return true; }

  Result<std::int64_t> LatestChange() override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec("SELECT COALESCE(MAX(seq), 0)::bigint FROM ltm_changes"));
    return r.Int(0, 0);
  }

  Result<std::vector<RecordChange>> ChangesSince(std::int64_t seq, int limit) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto r,
                             conn_->ExecPrepared("changes_since",
                                                 "SELECT seq, op, row_id FROM ltm_changes WHERE seq > $1 "
                                                 "ORDER BY seq LIMIT $2",
                                                 {Param::Int(seq), Param::Int(limit)}));
    std::vector<RecordChange> out;
    for (int i = 0; i < r.size(); ++i) {
      out.push_back({r.Int(i, 0), r.Int(i, 1) == 2 ? RecordChange::Op::kDelete : RecordChange::Op::kUpsert,
                     r.Int(i, 2)});
    }
    return out;
  }

  Result<bool> WaitForChanges(std::chrono::milliseconds timeout) override {
    if (listen_ == nullptr) {
      // (Re)connect and LISTEN; whatever was committed meanwhile is found by
      // the caller's catch-up, hence "true".
      LOCOMEM_ASSIGN_OR_RETURN(listen_, pg::Connection::Open(options_.dsn, options_.connect_timeout_seconds));
      if (auto r = listen_->Exec(std::string("LISTEN ") + kChangeChannel); !r.ok()) {
        listen_.reset();
        return r.status();
      }
      return true;
    }
    auto notified = listen_->WaitForNotification(timeout);
    if (!notified.ok()) listen_.reset();
    return notified;
  }

  Status WriteGroup(const std::vector<RecordWrite*>& group) override {
    auto fail_all = [&](const Status& s) {
      conn_->Rollback();
      for (RecordWrite* w : group) {
        if (w->status.ok()) w->status = s;
        w->rows.clear();
      }
      return s;
    };
    if (Status s = CheckOpen(); !s.ok()) return fail_all(s);
    if (Status s = conn_->Begin(); !s.ok()) return fail_all(s);
    // The chains this group extends are locked first, once, in sorted
    // order, and held to the commit (postgres_decisions.h).
    std::set<std::string> chains;
    for (const RecordWrite* w : group) {
      if (w->decision != nullptr) chains.insert(w->decision->ns);
    }
    if (Status s = LockDecisionChains(*conn_, chains); !s.ok()) return fail_all(s);
    bool any = false;
    for (RecordWrite* w : group) {
      if (auto r = conn_->Exec("SAVEPOINT add_call"); !r.ok()) return fail_all(r.status());
      Status s = w->events != nullptr ? InsertWrite(*w) : WriteAccess(*w->access);
      // The record rides in its event's savepoint: both are stored or neither.
      if (s.ok() && w->decision != nullptr) s = InsertPostgresDecision(*conn_, *w->decision);
      if (!s.ok()) {
        if (auto r = conn_->Exec("ROLLBACK TO SAVEPOINT add_call"); !r.ok()) return fail_all(r.status());
        w->status = s;
        w->rows.clear();
      } else {
        any = true;
      }
      if (auto r = conn_->Exec("RELEASE SAVEPOINT add_call"); !r.ok()) return fail_all(r.status());
    }
    if (!any) {
      conn_->Rollback();
      return Status::Ok();
    }
    std::vector<std::int64_t> changed;
    for (const RecordWrite* w : group) {
      if (!w->status.ok()) continue;
      changed.insert(changed.end(), w->rows.begin(), w->rows.end());
      if (w->access != nullptr) {
        for (const auto& u : *w->access) changed.push_back(u.row);
      }
    }
    if (Status s = LogChanges(RecordChange::Op::kUpsert, changed); !s.ok()) return fail_all(s);
    if (Status s = conn_->Commit(); !s.ok()) return fail_all(s);
    return Status::Ok();
  }

  Status SetLabel(std::int64_t row, Mode confirmed_mode, LtmCategory category) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_RETURN_IF_ERROR(conn_->Begin());
    auto r = conn_->Exec("UPDATE ltm_events SET confirmed_mode = $1, category = $2 WHERE row_id = $3",
                         {Param::Int(static_cast<std::int64_t>(confirmed_mode)),
                          Param::Int(static_cast<std::int64_t>(category)), Param::Int(row)});
    Status s = r.ok() ? LogChanges(RecordChange::Op::kUpsert, {row}) : r.status();
    if (!s.ok()) {
      conn_->Rollback();
      return s;
    }
    return conn_->Commit();
  }

  Status ApplyMaintenance(const std::vector<std::pair<std::int64_t, double>>& decayed,
                          const std::vector<std::int64_t>& deleted) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_RETURN_IF_ERROR(conn_->Begin());
    auto fail = [&](const Status& s) {
      conn_->Rollback();
      return s;
    };
    if (!decayed.empty()) {
      std::vector<std::int64_t> rows;
      std::string values = "{";
      for (const auto& [row, importance] : decayed) {
        rows.push_back(row);
        if (values.size() > 1) values += ',';
        values += *Param::Double(importance).value;
      }
      values += '}';
      auto r = conn_->Exec(
          "UPDATE ltm_events AS e SET importance = u.importance FROM unnest($1::bigint[], $2::float8[]) AS "
          "u(row_id, importance) WHERE e.row_id = u.row_id",
          {Param::Ints(rows), Param::Text(values)});
      if (!r.ok()) return fail(r.status());
    }
    if (!deleted.empty()) {
      auto r = conn_->Exec("DELETE FROM ltm_events WHERE row_id = ANY($1::bigint[])", {Param::Ints(deleted)});
      if (!r.ok()) return fail(r.status());
    }
    std::vector<std::int64_t> updated;
    for (const auto& [row, importance] : decayed) updated.push_back(row);
    if (Status s = LogChanges(RecordChange::Op::kUpsert, updated); !s.ok()) return fail(s);
    if (Status s = LogChanges(RecordChange::Op::kDelete, deleted); !s.ok()) return fail(s);
    return conn_->Commit();
  }

  // A session-level advisory lock per namespace (class kMaintenanceLockClass,
  // key hashtext(ns)) makes a pass exclusive while it runs; the ltm_maintenance
  // row makes it once per interval. Both are taken on the store's one
  // connection, so a replica that dies releases its lock with its session.
  Result<bool> BeginMaintenance(const std::string& ns, double min_interval_seconds) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    auto locked = conn_->Exec("SELECT pg_try_advisory_lock($1::integer, hashtext($2))",
                              {Param::Int(kMaintenanceLockClass), Param::Text(ns)});
    if (!locked.ok()) return locked.status();
    if (locked->Bytes(0, 0) != std::string(1, '\1')) return false;
    auto claimed = conn_->Exec(
        "INSERT INTO ltm_maintenance AS m (namespace, last_run) VALUES ($1, now()) ON CONFLICT (namespace) "
        "DO UPDATE SET last_run = now() WHERE m.last_run < now() - make_interval(secs => $2::float8) "
        "RETURNING 1",
        {Param::Text(ns), Param::Double(min_interval_seconds)});
    if (claimed.ok() && claimed->size() == 1) return true;
    EndMaintenance(ns);
    if (!claimed.ok()) return claimed.status();
    return false;
  }

  void EndMaintenance(const std::string& ns) override {
    if (!CheckOpen().ok()) return;
    (void)conn_->Exec("SELECT pg_advisory_unlock($1::integer, hashtext($2))",
                      {Param::Int(kMaintenanceLockClass), Param::Text(ns)});
  }

  Result<StoredModel> PutModel(const StoredModel& model) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    StoredModel out = model;
    LOCOMEM_RETURN_IF_ERROR(conn_->Begin());
    auto fail = [&](const Status& s) {
      conn_->Rollback();
      return s;
    };
    // Writers of one (namespace, kind), in any process, take turns: each
    // reads the newest version under the lock and writes the next.
    const auto kind = static_cast<std::int64_t>(out.kind);
    if (auto r = conn_->Exec("SELECT pg_advisory_xact_lock(hashtext($1), $2::integer)",
                             {Param::Text(out.ns), Param::Int(kind)});
        !r.ok())
      return fail(r.status());
    auto newest = conn_->Exec(
        "SELECT COALESCE(MAX(version), 0)::bigint FROM ltm_models WHERE namespace = $1 AND kind = $2",
        {Param::Text(out.ns), Param::Int(kind)});
    if (!newest.ok()) return fail(newest.status());
    out.version = newest->Int(0, 0) + 1;
    out.id = ModelId(out.kind, out.version, out.body);
    if (auto r = InsertModel(out, false); !r.ok()) return fail(r.status());
    LOCOMEM_RETURN_IF_ERROR(conn_->Commit());
    return out;
  }

  Result<StoredModel> GetModel(const std::string& ns, ModelKind kind) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto r,
                             conn_->Exec(std::string("SELECT ") + kModelColumns +
                                             " FROM ltm_models WHERE namespace = $1 AND kind = $2 "
                                             "ORDER BY version DESC LIMIT 1",
                                         {Param::Text(ns), Param::Int(static_cast<std::int64_t>(kind))}));
    if (r.size() == 0) {
      return NotFound("no " + std::string(ModelKindName(kind)) + " model is stored for namespace '" + ns +
                      "'");
    }
    return ReadModel(r, 0);
  }

  Result<std::vector<StoredModel>> AllModels() override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(std::string("SELECT ") + kModelColumns +
                                                 " FROM ltm_models ORDER BY namespace, kind, version"));
    std::vector<StoredModel> out;
    for (int i = 0; i < r.size(); ++i) out.push_back(ReadModel(r, i));
    return out;
  }

  Result<std::int64_t> ImportEvents(const std::vector<RecordRow>& events) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_RETURN_IF_ERROR(conn_->Begin());
    auto fail = [&](const Status& s) {
      conn_->Rollback();
      return s;
    };
    std::vector<std::int64_t> inserted;
    for (const RecordRow& row : events) {
      const LtmEvent& e = row.event;
      if (Status s = EnsureNamespace(
              e.ns, {static_cast<int>(e.text_embedding.size()), static_cast<int>(e.image_embedding.size())});
          !s.ok())
        return fail(s);
      auto r = conn_->ExecPrepared("import_event",
                                   InsertEventSql() + " ON CONFLICT (id) DO NOTHING RETURNING row_id",
                                   EventParams(e, row.base_importance, e));
      if (!r.ok()) return fail(r.status());
      if (r->size() == 1) inserted.push_back(r->Int(0, 0));
    }
    if (Status s = LogChanges(RecordChange::Op::kUpsert, inserted); !s.ok()) return fail(s);
    LOCOMEM_RETURN_IF_ERROR(conn_->Commit());
    return static_cast<std::int64_t>(inserted.size());
  }

  Result<bool> ImportModel(const StoredModel& model) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto r, InsertModel(model, true));
    return r.affected() > 0;
  }

 private:
  // Numbers the changes of the open transaction (under kChangeLock, held
  // until its commit, so sequences follow commit order) and notifies the
  // stores that follow this database, at commit.
  Status LogChanges(RecordChange::Op op, const std::vector<std::int64_t>& rows) {
    if (rows.empty()) return Status::Ok();
    LOCOMEM_RETURN_IF_ERROR(
        conn_->Exec("SELECT pg_advisory_xact_lock($1)", {Param::Int(kChangeLock)}).status());
    LOCOMEM_RETURN_IF_ERROR(
        conn_
            ->ExecPrepared("log_changes",
                           "INSERT INTO ltm_changes(op, row_id) SELECT $1, unnest($2::bigint[])",
                           {Param::Int(static_cast<std::int64_t>(op)), Param::Ints(rows)})
            .status());
    return conn_->Exec("SELECT pg_notify($1, '')", {Param::Text(kChangeChannel)}).status();
  }

  Status CheckOpen() const {
    if (!conn_->is_open()) return Unavailable("LTM store '" + name_ + "' is closed");
    return Status::Ok();
  }

  Result<pg::Rows> InsertModel(const StoredModel& m, bool skip_existing) {
    return conn_->Exec(
        std::string("INSERT INTO ltm_models(") + kModelColumns + ") VALUES ($1,$2,$3,$4,$5,$6,$7)" +
            (skip_existing ? " ON CONFLICT (namespace, kind, version) DO NOTHING" : ""),
        {Param::Text(m.ns), Param::Int(static_cast<std::int64_t>(m.kind)), Param::Int(m.version),
         Param::Text(m.id), Param::Bytes(m.body), Param::Text(m.description), Param::Double(m.created_at)});
  }

  // Creates the namespace unless it exists; INVALID_ARGUMENT when it exists
  // with other dimensions (another process created it first).
  Status EnsureNamespace(const std::string& name, std::pair<int, int> dims) {
    LOCOMEM_RETURN_IF_ERROR(
        conn_
            ->ExecPrepared("insert_namespace",
                           "INSERT INTO ltm_namespaces(name, text_dim, image_dim) VALUES "
                           "($1, $2, $3) ON CONFLICT (name) DO NOTHING",
                           {Param::Text(name), Param::Int(dims.first), Param::Int(dims.second)})
            .status());
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->ExecPrepared("namespace_dims",
                                                         "SELECT text_dim, image_dim FROM ltm_namespaces "
                                                         "WHERE name = $1",
                                                         {Param::Text(name)}));
    if (r.size() == 1 && (r.Int(0, 0) != dims.first || r.Int(0, 1) != dims.second)) {
      return InvalidArgument("namespace '" + name + "' holds " + std::to_string(r.Int(0, 0)) +
                             "-d text and " + std::to_string(r.Int(0, 1)) + "-d image embeddings, got " +
                             std::to_string(dims.first) + "-d and " + std::to_string(dims.second) + "-d");
    }
    return Status::Ok();
  }

  Status InsertWrite(RecordWrite& w) {
    for (const auto& [name, dims] : *w.namespaces) LOCOMEM_RETURN_IF_ERROR(EnsureNamespace(name, dims));
    const std::vector<LtmEvent>& events = *w.events;
    if (events.size() == 1) {
      const LtmEvent& e = events[0];
      LOCOMEM_ASSIGN_OR_RETURN(auto r,
                               conn_->ExecPrepared("insert_event", InsertEventSql() + " RETURNING row_id",
                                                   EventParams(e, e.importance, (*w.source)[0])));
      if (r.size() != 1) return Internal("INSERT returned no row id");
      w.rows.push_back(r.Int(0, 0));
      return Status::Ok();
    }
    // A batch goes in chunks of multi-row INSERTs: a round trip per chunk
    // rather than per event. RETURNING's order is not promised, so rows are
    // matched to events by id (unique in the table, so within the chunk).
    for (std::size_t start = 0; start < events.size(); start += kInsertChunk) {
      const std::size_t n = std::min(kInsertChunk, events.size() - start);
      std::vector<Param> params;
      params.reserve(n * kEventParams);
      for (std::size_t i = start; i < start + n; ++i) {
        auto one = EventParams(events[i], events[i].importance, (*w.source)[i]);
        std::move(one.begin(), one.end(), std::back_inserter(params));
      }
      LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(MultiRowInsertSql(n), params));
      if (static_cast<std::size_t>(r.size()) != n)
        return Internal("INSERT returned fewer row ids than events");
      std::unordered_map<std::string, std::int64_t> row_of;
      for (int k = 0; k < r.size(); ++k) row_of.emplace(r.Bytes(k, 0), r.Int(k, 1));
      for (std::size_t i = start; i < start + n; ++i) {
        const auto it = row_of.find(events[i].id);
        if (it == row_of.end()) return Internal("INSERT returned no row id for '" + events[i].id + "'");
        w.rows.push_back(it->second);
      }
    }
    return Status::Ok();
  }

  Status WriteAccess(const std::vector<AccessWrite>& access) {
    for (const auto& u : access) {
      LOCOMEM_RETURN_IF_ERROR(
          conn_
              ->ExecPrepared(
                  "write_access",
                  "UPDATE ltm_events SET access_count = $1, base_importance = $2, "
                  "last_reinforced = $3, importance = $4 WHERE row_id = $5",
                  {Param::Int(u.access_count), Param::Double(u.base), Param::Double(u.last_reinforced),
                   Param::Double(u.importance), Param::Int(u.row)})
              .status());
    }
    return Status::Ok();
  }

  std::string name_;
  PostgresOptions options_;
  std::unique_ptr<pg::Connection> conn_;
  std::unique_ptr<pg::Connection> listen_;  // WaitForChanges only (its own thread)
};

}  // namespace

Result<std::unique_ptr<LtmRecords>> OpenPostgresRecords(const PostgresOptions& options) {
  if (options.dsn.empty()) return InvalidArgument("no PostgreSQL DSN (ltm.postgres.dsn or LOCOMEM_PG_DSN)");
  const std::string name = "postgres:" + RedactDsn(options.dsn);
  auto conn = pg::Connection::Open(options.dsn, options.connect_timeout_seconds);
  if (!conn.ok()) return conn.status().WithContext("LTM database '" + name + "'");
  LOCOMEM_RETURN_IF_ERROR(MigratePostgres(**conn, name));
  return std::unique_ptr<LtmRecords>(new PostgresRecords(name, options, std::move(*conn)));
}

}  // namespace locomem::memory
