// Decision records in the LTM SQLite file: the chained insert (run inside
// the group commit's transaction, sqlite_records.cc) and the reader.
#include "decision_sqlite.h"

#include <filesystem>

#include "decision_chain.h"
#include "decision_inputs_sqlite.h"
#include "locomem/memory/decision_log.h"

namespace locomem::memory {

// The body is the record (canonical JSON, hashed as stored); the other
// columns copy the fields queries filter on, and Verify checks that they
// still agree with the body. (namespace, session_id, capture_time) serves
// `list` by session and time; (namespace, principal, seq) a gateway's own
// records in commit order; (namespace, seq) walks the chain.
const char* const kCreateDecisions = R"sql(
CREATE TABLE decisions (
  namespace TEXT NOT NULL,
  seq INTEGER NOT NULL,
  event_id TEXT NOT NULL,
  session_id TEXT NOT NULL,
  capture_time REAL NOT NULL,
  final_mode INTEGER NOT NULL,
  needs_confirmation INTEGER NOT NULL,
  body TEXT NOT NULL,
  prev_sha256 TEXT NOT NULL,
  record_sha256 TEXT NOT NULL,
  principal TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (namespace, seq)
);
CREATE INDEX decisions_by_session ON decisions(namespace, session_id, capture_time);
CREATE INDEX decisions_by_event ON decisions(namespace, event_id);
CREATE INDEX decisions_by_principal ON decisions(namespace, principal, seq);
)sql";

// Schema version 7 on a file that has the table: the column, filled from
// each record's body (the body stays as it was: the chain is unchanged).
const char* const kAddDecisionPrincipal = R"sql(
ALTER TABLE decisions ADD COLUMN principal TEXT NOT NULL DEFAULT '';
UPDATE decisions SET principal = coalesce(json_extract(body, '$.principal'), '');
CREATE INDEX decisions_by_principal ON decisions(namespace, principal, seq);
)sql";

namespace {

constexpr const char* kDecisionColumns =
    "namespace, seq, event_id, session_id, capture_time, final_mode, needs_confirmation, body, prev_sha256, "
    "record_sha256, principal";

// One row of kDecisionColumns as stored.
StoredDecision RowOf(const sqlite::Statement& s) {
  StoredDecision row;
  row.ns = s.ColumnText(0);
  row.seq = s.ColumnInt(1);
  row.event_id = s.ColumnText(2);
  row.session_id = s.ColumnText(3);
  row.capture_time = s.ColumnDouble(4);
  row.final_mode = s.ColumnInt(5);
  row.needs_confirmation = s.ColumnInt(6) != 0;
  row.body = s.ColumnText(7);
  row.prev_sha256 = s.ColumnText(8);
  row.record_sha256 = s.ColumnText(9);
  row.principal = s.ColumnText(10);
  return row;
}

class SqliteDecisionLog final : public DecisionLog {
 public:
  SqliteDecisionLog(std::string path, sqlite::Database db) : path_(std::move(path)), db_(std::move(db)) {}

  Result<DecisionRecord> Get(const std::string& ns, const std::string& event_id) override {
    // An event id sent twice (NoMem events are not refused) has two records: the newest answers.
    LOCOMEM_ASSIGN_OR_RETURN(auto s, db_.Prepare(std::string("SELECT ") + kDecisionColumns +
                                                 " FROM decisions WHERE namespace = ? AND event_id = ? "
                                                 "ORDER BY seq DESC LIMIT 1"));
    LOCOMEM_RETURN_IF_ERROR(s.Bind(1, std::string_view(ns)));
    LOCOMEM_RETURN_IF_ERROR(s.Bind(2, std::string_view(event_id)));
    LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) return NotFound("no decision record of event '" + event_id + "' in namespace '" + ns + "'");
    return RecordOfRow(RowOf(s));
  }

  Result<DecisionPage> List(const DecisionQuery& q) override {
    // With a session, its index bounds the rows read (a session's records
    // in the capture window), which are then sorted by seq; a gateway's list
    // without one walks its own records in seq order; left to itself the
    // planner walks the primary key in seq order over the whole namespace.
    const char* index = q.session_id  ? " INDEXED BY decisions_by_session"
                        : q.principal ? " INDEXED BY decisions_by_principal"
                                      : "";
    std::string sql = std::string("SELECT ") + kDecisionColumns + " FROM decisions" + index +
                      " WHERE namespace = ?1 AND seq > ?2";
    if (q.session_id) sql += " AND session_id = ?3";
    if (q.from) sql += " AND capture_time >= ?4";
    if (q.to) sql += " AND capture_time < ?5";
    if (q.mode) sql += " AND final_mode = ?6";
    if (q.needs_confirmation) sql += " AND needs_confirmation = ?7";
    if (q.principal) sql += " AND principal = ?9";
    sql += " ORDER BY seq LIMIT ?8";
    LOCOMEM_ASSIGN_OR_RETURN(auto s, db_.Prepare(sql));
    LOCOMEM_RETURN_IF_ERROR(s.Bind(1, std::string_view(q.ns)));
    LOCOMEM_RETURN_IF_ERROR(s.Bind(2, q.after_seq));
    if (q.session_id) LOCOMEM_RETURN_IF_ERROR(s.Bind(3, std::string_view(*q.session_id)));
    if (q.from) LOCOMEM_RETURN_IF_ERROR(s.Bind(4, *q.from));
    if (q.to) LOCOMEM_RETURN_IF_ERROR(s.Bind(5, *q.to));
    if (q.mode) LOCOMEM_RETURN_IF_ERROR(s.Bind(6, static_cast<std::int64_t>(*q.mode)));
    if (q.needs_confirmation) LOCOMEM_RETURN_IF_ERROR(s.Bind(7, std::int64_t{*q.needs_confirmation ? 1 : 0}));
    if (q.principal) LOCOMEM_RETURN_IF_ERROR(s.Bind(9, std::string_view(*q.principal)));
    const int limit = q.limit > 0 ? q.limit : 100;
    // One more than asked: whether a next page exists.
    LOCOMEM_RETURN_IF_ERROR(s.Bind(8, static_cast<std::int64_t>(limit) + 1));
    DecisionPage page;
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
      if (!row) break;
      if (static_cast<int>(page.records.size()) == limit) {
        page.next_seq = page.records.back().seq;
        break;
      }
      LOCOMEM_ASSIGN_OR_RETURN(DecisionRecord r, RecordOfRow(RowOf(s)));
      page.records.push_back(std::move(r));
    }
    return page;
  }

  Result<std::vector<std::string>> Namespaces() override {
    LOCOMEM_ASSIGN_OR_RETURN(auto s,
                             db_.Prepare("SELECT DISTINCT namespace FROM decisions ORDER BY namespace"));
    std::vector<std::string> out;
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
      if (!row) break;
      out.push_back(s.ColumnText(0));
    }
    return out;
  }

  Result<DecisionInputs> Inputs(const std::string& ns, const std::string& event_id) override {
    return ReadDecisionInputs(db_, ns, event_id);
  }

  Result<StoredModel> Model(const std::string& ns, const std::string& model_id) override {
    LOCOMEM_ASSIGN_OR_RETURN(auto s, db_.Prepare("SELECT kind, version, body, description, created_at "
                                                 "FROM models WHERE namespace = ? AND id = ?"));
    LOCOMEM_RETURN_IF_ERROR(s.Bind(1, std::string_view(ns)));
    LOCOMEM_RETURN_IF_ERROR(s.Bind(2, std::string_view(model_id)));
    LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) return NotFound("no model '" + model_id + "' is stored for namespace '" + ns + "'");
    StoredModel m;
    m.ns = ns;
    m.kind = static_cast<ModelKind>(s.ColumnInt(0));
    m.version = s.ColumnInt(1);
    m.id = model_id;
    m.body = s.ColumnBytes(2);
    m.description = s.ColumnText(3);
    m.created_at = s.ColumnDouble(4);
    return m;
  }

  Status PutConfig(const std::string& sha256, const std::string& text) override {
    return InsertDecisionConfig(db_, sha256, text);
  }

  Result<std::string> Config(const std::string& sha256) override { return ReadDecisionConfig(db_, sha256); }

  Result<InputsPruned> PruneInputs(const InputRetention& retention, double now) override {
    return PruneDecisionInputs(db_, retention, now);
  }

  Status AddFeedback(DecisionFeedback& feedback) override { return InsertDecisionFeedback(db_, feedback); }

  Result<std::vector<DecisionFeedback>> FeedbackOf(const std::string& ns,
                                                   const std::string& event_id) override {
    return ReadDecisionFeedback(db_, ns, event_id);
  }

  Result<ChainReport> Verify(const std::string& ns) override {
    std::vector<std::string> names;
    if (ns.empty()) {
      LOCOMEM_ASSIGN_OR_RETURN(names, Namespaces());
    } else {
      names.push_back(ns);
    }
    ChainReport report;
    for (const auto& name : names) {
      ++report.namespaces;
      LOCOMEM_RETURN_IF_ERROR(VerifyOne(name, report));
      if (report.first_break) break;
    }
    return report;
  }

 private:
  Status VerifyOne(const std::string& ns, ChainReport& report) {
    LOCOMEM_ASSIGN_OR_RETURN(auto s, db_.Prepare(std::string("SELECT ") + kDecisionColumns +
                                                 " FROM decisions WHERE namespace = ? ORDER BY seq"));
    LOCOMEM_RETURN_IF_ERROR(s.Bind(1, std::string_view(ns)));
    ChainWalker walk(ns);
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
      if (!row) break;
      if (auto broken = walk.Next(RowOf(s))) {
        report.first_break = std::move(broken);
        break;
      }
    }
    report.records += walk.records();
    if (!report.first_break) {
      if (auto head = walk.head()) report.heads.push_back(*head);
    }
    return Status::Ok();
  }

  std::string path_;
  sqlite::Database db_;
};

}  // namespace

Status InsertDecision(sqlite::Database& db, DecisionRecord& r) {
  LOCOMEM_ASSIGN_OR_RETURN(
      auto* head,
      db.Cached("SELECT seq, record_sha256 FROM decisions WHERE namespace = ? ORDER BY seq DESC LIMIT 1"));
  LOCOMEM_RETURN_IF_ERROR(head->Bind(1, std::string_view(r.ns)));
  auto has = head->Step();
  if (!has.ok()) {
    head->Reset();
    return has.status();
  }
  r.seq = *has ? head->ColumnInt(0) + 1 : 1;
  r.prev_sha256 = *has ? head->ColumnText(1) : std::string(kGenesisSha256);
  head->Reset();
  const std::string body = CanonicalDecisionBody(r);
  r.record_sha256 = ChainSha256(r.prev_sha256, body);
  LOCOMEM_ASSIGN_OR_RETURN(auto* ins, db.Cached("INSERT INTO decisions(namespace, seq, event_id, session_id, "
                                                "capture_time, final_mode, needs_confirmation, body, "
                                                "prev_sha256, record_sha256, principal) "
                                                "VALUES (?,?,?,?,?,?,?,?,?,?,?)"));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(1, std::string_view(r.ns)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(2, r.seq));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(3, std::string_view(r.event_id)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(4, std::string_view(r.session_id)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(5, r.capture_time));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(6, static_cast<std::int64_t>(r.final_mode)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(7, std::int64_t{r.needs_confirmation ? 1 : 0}));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(8, std::string_view(body)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(9, std::string_view(r.prev_sha256)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(10, std::string_view(r.record_sha256)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(11, std::string_view(r.principal)));
  Status s = ins->Run();
  if (!s.ok()) {
    ins->Reset();
    return s;
  }
  return InsertDecisionInputs(db, r);
}

Result<std::unique_ptr<DecisionLog>> OpenSqliteDecisionLog(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return NotFound("no LTM database at '" + path + "'");
  LOCOMEM_ASSIGN_OR_RETURN(auto db, sqlite::Database::Open(path));
  LOCOMEM_RETURN_IF_ERROR(db.Exec("PRAGMA busy_timeout=5000"));
  {
    LOCOMEM_ASSIGN_OR_RETURN(
        auto s, db.Prepare("SELECT 1 FROM sqlite_master WHERE type='table' AND name='decisions'"));
    LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) {
      return FailedPrecondition("'" + path +
                                "' holds no decision records (an LTM database older than schema "
                                "version 4, or not one; opening it with locomem-memory or locomem-prediction "
                                "migrates it)");
    }
  }
  // A reader migrates nothing: a file no store has opened since version 7
  // lacks the principal column.
  if (!db.Prepare("SELECT principal FROM decisions LIMIT 0").ok()) {
    return FailedPrecondition(
        "'" + path +
        "' is an LTM database older than schema version 7 (no principal column); opening "
        "it with locomem-memory or locomem-prediction migrates it");
  }
  return std::unique_ptr<DecisionLog>(new SqliteDecisionLog(path, std::move(db)));
}

}  // namespace locomem::memory
