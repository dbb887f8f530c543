// LtmRecords over one SQLite file (WAL journal): the embedded and single-node
// system of record. Schema and migrations in ltm_schema.cc.
#include <string_view>

#include "decision_sqlite.h"
#include "locomem/memory/database_lock.h"
#include "locomem/memory/ltm_records.h"
#include "ltm_schema.h"
#include "sqlite_db.h"

namespace locomem::memory {
namespace {

constexpr const char* kInsertEvent =
    "INSERT INTO events(id, namespace, session_id, mode, confirmed_mode, category, "
    "confidence, vagueness, discrepancy, importance_score, command, summary, timestamp, "
    "base_importance, last_reinforced, importance, access_count, text_embedding, "
    "image_embedding, label_source, frame_set) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)";

// Binds one event to kInsertEvent (or its OR IGNORE form).
Status BindEvent(sqlite::Statement& ins, const LtmEvent& e, double base, const LtmEvent& vectors) {
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(1, std::string_view(e.id)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(2, std::string_view(e.ns)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(3, std::string_view(e.session_id)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(4, static_cast<std::int64_t>(e.mode)));
  if (e.confirmed_mode) {
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(5, static_cast<std::int64_t>(*e.confirmed_mode)));
  } else {
    LOCOMEM_RETURN_IF_ERROR(ins.BindNull(5));
  }
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(6, static_cast<std::int64_t>(e.category)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(7, e.scores.confidence));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(8, e.scores.vagueness));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(9, e.scores.discrepancy));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(10, e.scores.importance));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(11, std::string_view(e.command)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(12, std::string_view(e.summary)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(13, e.timestamp));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(14, base));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(15, e.last_reinforced));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(16, e.importance));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(17, e.access_count));
  LOCOMEM_RETURN_IF_ERROR(ins.BindBlob(18, vectors.text_embedding));
  LOCOMEM_RETURN_IF_ERROR(ins.BindBlob(19, vectors.image_embedding));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(20, static_cast<std::int64_t>(e.label_source)));
  return ins.BindBlob(21, vectors.frame_set);
}

Status BindNamespace(sqlite::Statement& ns_ins, const std::string& name, std::pair<int, int> dims) {
  LOCOMEM_RETURN_IF_ERROR(ns_ins.Bind(1, std::string_view(name)));
  LOCOMEM_RETURN_IF_ERROR(ns_ins.Bind(2, static_cast<std::int64_t>(dims.first)));
  LOCOMEM_RETURN_IF_ERROR(ns_ins.Bind(3, static_cast<std::int64_t>(dims.second)));
  return ns_ins.Run();
}

class SqliteRecords final : public LtmRecords {
 public:
  SqliteRecords(std::string path, sqlite::Database db, DatabaseLock lock)
      : path_(std::move(path)), db_(std::move(db)), lock_(std::move(lock)) {}
  ~SqliteRecords() override { (void)Close(); }

  const std::string& name() const override { return path_; }
  std::optional<std::string> file_path() const override {
    if (path_ == ":memory:") return std::nullopt;
    return path_;
  }
  StoreKind kind() const override { return StoreKind::kSqlite; }
  bool is_open() const override { return db_.handle() != nullptr; }

  Status Close() override {
    if (db_.handle() == nullptr) return Status::Ok();
    Status s = db_.Close();
    lock_.Release();  // after SQLite closed the file (database_lock.h)
    return s;
  }

  Result<std::vector<NamespaceRecord>> Namespaces() override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    std::vector<NamespaceRecord> out;
    LOCOMEM_ASSIGN_OR_RETURN(auto stmt, db_.Prepare("SELECT name, text_dim, image_dim FROM namespaces"));
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      out.push_back(
          {stmt.ColumnText(0), static_cast<int>(stmt.ColumnInt(1)), static_cast<int>(stmt.ColumnInt(2))});
    }
    return out;
  }

  Status ScanEvents(const std::string& ns, bool with_embeddings,
                    const std::function<Status(RecordRow&&)>& fn) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    std::string sql = std::string("SELECT ") + kEventColumns;
    if (with_embeddings) sql += ", text_embedding, image_embedding";
    sql += " FROM events";
    if (!ns.empty()) sql += " WHERE namespace = ?";
    sql += " ORDER BY row";
    LOCOMEM_ASSIGN_OR_RETURN(auto stmt, db_.Prepare(sql));
    if (!ns.empty()) LOCOMEM_RETURN_IF_ERROR(stmt.Bind(1, std::string_view(ns)));
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool has, stmt.Step());
      if (!has) break;
      LOCOMEM_ASSIGN_OR_RETURN(RecordRow r, ReadRow(stmt, with_embeddings));
      LOCOMEM_RETURN_IF_ERROR(fn(std::move(r)));
    }
    return Status::Ok();
  }

  Status ScanEmbeddings(
      const std::string& ns, const std::vector<std::int64_t>* rows,
      const std::function<Status(std::int64_t, std::vector<float>&&, std::vector<float>&&)>& fn) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    if (rows == nullptr) {
      LOCOMEM_ASSIGN_OR_RETURN(auto stmt,
                               db_.Prepare("SELECT row, text_embedding, image_embedding FROM events "
                                           "WHERE namespace = ? ORDER BY row"));
      LOCOMEM_RETURN_IF_ERROR(stmt.Bind(1, std::string_view(ns)));
      while (true) {
        LOCOMEM_ASSIGN_OR_RETURN(bool has, stmt.Step());
        if (!has) break;
        LOCOMEM_ASSIGN_OR_RETURN(auto text, stmt.ColumnFloats(1));
        LOCOMEM_ASSIGN_OR_RETURN(auto image, stmt.ColumnFloats(2));
        LOCOMEM_RETURN_IF_ERROR(fn(stmt.ColumnInt(0), std::move(text), std::move(image)));
      }
      return Status::Ok();
    }
    LOCOMEM_ASSIGN_OR_RETURN(auto stmt,
                             db_.Prepare("SELECT text_embedding, image_embedding FROM events WHERE row = ?"));
    for (std::int64_t row : *rows) {
      LOCOMEM_RETURN_IF_ERROR(stmt.Bind(1, row));
      LOCOMEM_ASSIGN_OR_RETURN(bool has, stmt.Step());
      if (!has) return Internal("event row " + std::to_string(row) + " vanished while loading");
      LOCOMEM_ASSIGN_OR_RETURN(auto text, stmt.ColumnFloats(0));
      LOCOMEM_ASSIGN_OR_RETURN(auto image, stmt.ColumnFloats(1));
      stmt.Reset();
      LOCOMEM_RETURN_IF_ERROR(fn(row, std::move(text), std::move(image)));
    }
    return Status::Ok();
  }

  Result<RecordRow> ReadEvent(std::int64_t row) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto sel,
                             db_.Prepare(std::string("SELECT ") + kEventColumns +
                                         ", text_embedding, image_embedding FROM events WHERE row = ?"));
    LOCOMEM_RETURN_IF_ERROR(sel.Bind(1, row));
    LOCOMEM_ASSIGN_OR_RETURN(bool has, sel.Step());
    if (!has) return NotFound("no event row " + std::to_string(row) + " in '" + path_ + "'");
    return ReadRow(sel, true);
  }

  Status ReadEvents(const std::vector<std::int64_t>& rows,
                    const std::function<Status(RecordRow&&)>& fn) override {
    for (std::int64_t row : rows) {
      auto r = ReadEvent(row);
      if (r.status().code() == StatusCode::kNotFound) continue;
      if (!r.ok()) return r.status();
      LOCOMEM_RETURN_IF_ERROR(fn(std::move(*r)));
    }
    return Status::Ok();
  }

  Status WriteGroup(const std::vector<RecordWrite*>& group) override {
    auto fail_all = [&](const Status& s) {
      for (RecordWrite* w : group) {
        if (w->status.ok()) w->status = s;
        w->rows.clear();
      }
      return s;
    };
    if (Status s = CheckOpen(); !s.ok()) return fail_all(s);
    sqlite::Transaction txn(db_);
    if (Status s = txn.Begin(); !s.ok()) return fail_all(s);
    // A namespace queued by two calls of one group is inserted by whichever
    // runs first; OR IGNORE lets the other (or a later group) pass. The
    // statements are the connection's cached ones: every group runs them.
    auto ns_ins = db_.Cached("INSERT OR IGNORE INTO namespaces(name, text_dim, image_dim) VALUES (?, ?, ?)");
    auto ins = db_.Cached(kInsertEvent);
    auto upd = db_.Cached(
        "UPDATE events SET access_count = ?, base_importance = ?, last_reinforced = ?, importance = ? "
        "WHERE row = ?");
    if (!ns_ins.ok()) return fail_all(ns_ins.status());
    if (!ins.ok()) return fail_all(ins.status());
    if (!upd.ok()) return fail_all(upd.status());
    sqlite::Statement& ns_stmt = **ns_ins;
    sqlite::Statement& ins_stmt = **ins;
    sqlite::Statement& upd_stmt = **upd;
    bool any = false;
    for (RecordWrite* w : group) {
      if (Status s = db_.ExecCached("SAVEPOINT add_call"); !s.ok()) return fail_all(s);
      Status s =
          w->events != nullptr ? InsertWrite(ns_stmt, ins_stmt, *w) : WriteAccess(upd_stmt, *w->access);
      if (!s.ok()) {
        // Undo just this call; the statements may be mid-step.
        ns_stmt.Reset();
        ins_stmt.Reset();
        upd_stmt.Reset();
        if (Status u = db_.Exec("ROLLBACK TO add_call"); !u.ok()) return fail_all(u);
        w->status = s;
        w->rows.clear();
      } else {
        any = true;
      }
      if (Status rs = db_.ExecCached("RELEASE add_call"); !rs.ok()) return fail_all(rs);
    }
    if (!any) return Status::Ok();  // the transaction rolls back (nothing to keep)
    if (Status s = txn.Commit(); !s.ok()) return fail_all(s);
    return Status::Ok();
  }

  Status SetLabel(std::int64_t row, Mode confirmed_mode, LtmCategory category) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto upd,
                             db_.Prepare("UPDATE events SET confirmed_mode = ?, category = ? WHERE row = ?"));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(1, static_cast<std::int64_t>(confirmed_mode)));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(2, static_cast<std::int64_t>(category)));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(3, row));
    return upd.Run();
  }

  Status ApplyMaintenance(const std::vector<std::pair<std::int64_t, double>>& decayed,
                          const std::vector<std::int64_t>& deleted) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    sqlite::Transaction txn(db_);
    LOCOMEM_RETURN_IF_ERROR(txn.Begin());
    LOCOMEM_ASSIGN_OR_RETURN(auto upd, db_.Prepare("UPDATE events SET importance = ? WHERE row = ?"));
    for (const auto& [row, importance] : decayed) {
      LOCOMEM_RETURN_IF_ERROR(upd.Bind(1, importance));
      LOCOMEM_RETURN_IF_ERROR(upd.Bind(2, row));
      LOCOMEM_RETURN_IF_ERROR(upd.Run());
    }
    LOCOMEM_ASSIGN_OR_RETURN(auto del, db_.Prepare("DELETE FROM events WHERE row = ?"));
    for (std::int64_t row : deleted) {
      LOCOMEM_RETURN_IF_ERROR(del.Bind(1, row));
      LOCOMEM_RETURN_IF_ERROR(del.Run());
    }
    return txn.Commit();
  }

  // One process owns the file (database_lock.h): nobody else can maintain it.
  Result<bool> BeginMaintenance(const std::string& /*ns*/, double /*min_interval_seconds*/) override {
    return true;
  }
  void EndMaintenance(const std::string& /*ns*/) override {}

  Result<StoredModel> PutModel(const StoredModel& model) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    StoredModel out = model;
    // One transaction: the next version is read and written under the write
    // lock (BEGIN IMMEDIATE), so concurrent writers, in this process or
    // another, never get the same version.
    sqlite::Transaction txn(db_);
    LOCOMEM_RETURN_IF_ERROR(txn.Begin());
    {
      LOCOMEM_ASSIGN_OR_RETURN(
          auto sel,
          db_.Prepare("SELECT COALESCE(MAX(version), 0) FROM models WHERE namespace = ? AND kind = ?"));
      LOCOMEM_RETURN_IF_ERROR(sel.Bind(1, std::string_view(out.ns)));
      LOCOMEM_RETURN_IF_ERROR(sel.Bind(2, static_cast<std::int64_t>(out.kind)));
      LOCOMEM_ASSIGN_OR_RETURN(bool row, sel.Step());
      out.version = (row ? sel.ColumnInt(0) : 0) + 1;
    }
    out.id = ModelId(out.kind, out.version, out.body);
    LOCOMEM_RETURN_IF_ERROR(InsertModel(out, false).status());
    LOCOMEM_RETURN_IF_ERROR(txn.Commit());
    return out;
  }

  Result<StoredModel> GetModel(const std::string& ns, ModelKind kind) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto sel,
                             db_.Prepare("SELECT namespace, kind, version, id, body, description, created_at "
                                         "FROM models WHERE namespace = ? AND kind = ? "
                                         "ORDER BY version DESC LIMIT 1"));
    LOCOMEM_RETURN_IF_ERROR(sel.Bind(1, std::string_view(ns)));
    LOCOMEM_RETURN_IF_ERROR(sel.Bind(2, static_cast<std::int64_t>(kind)));
    LOCOMEM_ASSIGN_OR_RETURN(bool row, sel.Step());
    if (!row) {
      return NotFound("no " + std::string(ModelKindName(kind)) + " model is stored for namespace '" + ns +
                      "'");
    }
    return ReadModel(sel);
  }

  Result<std::vector<StoredModel>> AllModels() override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    LOCOMEM_ASSIGN_OR_RETURN(auto sel,
                             db_.Prepare("SELECT namespace, kind, version, id, body, description, created_at "
                                         "FROM models ORDER BY namespace, kind, version"));
    std::vector<StoredModel> out;
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, sel.Step());
      if (!row) break;
      out.push_back(ReadModel(sel));
    }
    return out;
  }

  Result<std::int64_t> ImportEvents(const std::vector<RecordRow>& events) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    sqlite::Transaction txn(db_);
    LOCOMEM_RETURN_IF_ERROR(txn.Begin());
    LOCOMEM_ASSIGN_OR_RETURN(
        auto ns_ins,
        db_.Prepare("INSERT OR IGNORE INTO namespaces(name, text_dim, image_dim) VALUES (?, ?, ?)"));
    const std::string sql = std::string(kInsertEvent).replace(0, 6, "INSERT OR IGNORE");
    LOCOMEM_ASSIGN_OR_RETURN(auto ins, db_.Prepare(sql));
    std::int64_t inserted = 0;
    for (const RecordRow& r : events) {
      LOCOMEM_RETURN_IF_ERROR(BindNamespace(ns_ins, r.event.ns,
                                            {static_cast<int>(r.event.text_embedding.size()),
                                             static_cast<int>(r.event.image_embedding.size())}));
      LOCOMEM_RETURN_IF_ERROR(BindEvent(ins, r.event, r.base_importance, r.event));
      LOCOMEM_RETURN_IF_ERROR(ins.Run());
      inserted += sqlite3_changes(db_.handle());
    }
    LOCOMEM_RETURN_IF_ERROR(txn.Commit());
    return inserted;
  }

  Result<bool> ImportModel(const StoredModel& model) override {
    LOCOMEM_RETURN_IF_ERROR(CheckOpen());
    return InsertModel(model, true);
  }

 private:
  Status CheckOpen() const {
    if (db_.handle() == nullptr) return Unavailable("LTM store '" + path_ + "' is closed");
    return Status::Ok();
  }

  static Result<RecordRow> ReadRow(const sqlite::Statement& s, bool with_embeddings) {
    RecordRow r;
    r.row = s.ColumnInt(0);
    r.event = ReadEventColumns(s, &r.base_importance);
    LOCOMEM_ASSIGN_OR_RETURN(r.event.frame_set, s.ColumnFloats(kFrameSetColumn));
    if (with_embeddings) {
      LOCOMEM_ASSIGN_OR_RETURN(r.event.text_embedding, s.ColumnFloats(kAfterEventColumns));
      LOCOMEM_ASSIGN_OR_RETURN(r.event.image_embedding, s.ColumnFloats(kAfterEventColumns + 1));
    }
    return r;
  }

  static StoredModel ReadModel(const sqlite::Statement& sel) {
    StoredModel out;
    out.ns = sel.ColumnText(0);
    out.kind = static_cast<ModelKind>(sel.ColumnInt(1));
    out.version = sel.ColumnInt(2);
    out.id = sel.ColumnText(3);
    out.body = sel.ColumnBytes(4);
    out.description = sel.ColumnText(5);
    out.created_at = sel.ColumnDouble(6);
    return out;
  }

  Result<bool> InsertModel(const StoredModel& m, bool or_ignore) {
    LOCOMEM_ASSIGN_OR_RETURN(
        auto ins, db_.Prepare(std::string(or_ignore ? "INSERT OR IGNORE" : "INSERT") +
                              " INTO models(namespace, kind, version, id, body, description, created_at) "
                              "VALUES (?,?,?,?,?,?,?)"));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(1, std::string_view(m.ns)));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(2, static_cast<std::int64_t>(m.kind)));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(3, m.version));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(4, std::string_view(m.id)));
    LOCOMEM_RETURN_IF_ERROR(ins.BindBytes(5, m.body));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(6, std::string_view(m.description)));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(7, m.created_at));
    LOCOMEM_RETURN_IF_ERROR(ins.Run());
    return sqlite3_changes(db_.handle()) > 0;
  }

  Status InsertWrite(sqlite::Statement& ns_ins, sqlite::Statement& ins, RecordWrite& w) {
    for (const auto& [name, dims] : *w.namespaces) LOCOMEM_RETURN_IF_ERROR(BindNamespace(ns_ins, name, dims));
    for (std::size_t i = 0; i < w.events->size(); ++i) {
      const LtmEvent& e = (*w.events)[i];
      LOCOMEM_RETURN_IF_ERROR(BindEvent(ins, e, e.importance, (*w.source)[i]));
      LOCOMEM_RETURN_IF_ERROR(ins.Run());
      w.rows.push_back(db_.LastInsertRowId());
    }
    if (w.decision != nullptr) LOCOMEM_RETURN_IF_ERROR(InsertDecision(db_, *w.decision));
    return Status::Ok();
  }

  static Status WriteAccess(sqlite::Statement& upd, const std::vector<AccessWrite>& access) {
    for (const auto& u : access) {
      LOCOMEM_RETURN_IF_ERROR(upd.Bind(1, u.access_count));
      LOCOMEM_RETURN_IF_ERROR(upd.Bind(2, u.base));
      LOCOMEM_RETURN_IF_ERROR(upd.Bind(3, u.last_reinforced));
      LOCOMEM_RETURN_IF_ERROR(upd.Bind(4, u.importance));
      LOCOMEM_RETURN_IF_ERROR(upd.Bind(5, u.row));
      LOCOMEM_RETURN_IF_ERROR(upd.Run());
    }
    return Status::Ok();
  }

  std::string path_;
  sqlite::Database db_;
  DatabaseLock lock_;  // released after db_ closed
};

}  // namespace

Result<std::unique_ptr<LtmRecords>> OpenSqliteRecords(const std::string& path, const LtmConfig& config) {
  if (path.empty()) return InvalidArgument("LTM database path is empty");
  // One process per database: a second one writing the same file would
  // interleave with this one's group commits and index state.
  LOCOMEM_ASSIGN_OR_RETURN(DatabaseLock lock, DatabaseLock::Acquire(path));
  LOCOMEM_ASSIGN_OR_RETURN(auto db, sqlite::Database::Open(path));
  LOCOMEM_RETURN_IF_ERROR(db.Exec("PRAGMA busy_timeout=" + std::to_string(config.busy_timeout_ms)));
  // WAL: readers never block the writer and a commit is one append to the
  // log. Checked by querying the mode back (":memory:" reports "memory").
  {
    LOCOMEM_ASSIGN_OR_RETURN(auto stmt, db.Prepare("PRAGMA journal_mode=WAL"));
    auto row = stmt.Step();
    if (!row.ok()) return row.status().WithContext("LTM database '" + path + "'");
    const std::string mode = *row ? stmt.ColumnText(0) : "";
    if (mode != "wal" && mode != "memory") {
      return FailedPrecondition("LTM database '" + path + "' could not switch to WAL (journal_mode=" + mode +
                                ")");
    }
  }
  LOCOMEM_RETURN_IF_ERROR(
      db.Exec(config.sync == SyncMode::kFull ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL"));
  LOCOMEM_RETURN_IF_ERROR(db.Exec("PRAGMA foreign_keys=ON"));
  LOCOMEM_RETURN_IF_ERROR(EnsureLtmSchema(db, path));
  return std::unique_ptr<LtmRecords>(new SqliteRecords(path, std::move(db), std::move(lock)));
}

}  // namespace locomem::memory
