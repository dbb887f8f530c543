// Decision records in the LTM SQLite file: the chained insert (run inside
// the group commit's transaction, sqlite_records.cc) and the reader.
#include "decision_sqlite.h"

#include <filesystem>

#include "decision_inputs_sqlite.h"
#include "locomem/memory/decision_log.h"

namespace locomem::memory {

// The body is the record (canonical JSON, hashed as stored); the other
// columns copy the fields queries filter on, and Verify checks that they
// still agree with the body. (namespace, session_id, capture_time) serves
// `list` by session and time; (namespace, seq) walks the chain.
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
  PRIMARY KEY (namespace, seq)
);
CREATE INDEX decisions_by_session ON decisions(namespace, session_id, capture_time);
CREATE INDEX decisions_by_event ON decisions(namespace, event_id);
)sql";

namespace {

constexpr const char* kDecisionColumns =
    "namespace, seq, event_id, session_id, capture_time, final_mode, needs_confirmation, body, prev_sha256, "
    "record_sha256";

// Reads one row of kDecisionColumns: the record from its body, the chain
// fields from their columns.
Result<DecisionRecord> ReadDecision(const sqlite::Statement& s) {
  std::string body = s.ColumnText(7);
  LOCOMEM_ASSIGN_OR_RETURN(DecisionRecord r, ParseDecisionBody(body));
  r.stored_body = std::move(body);
  r.prev_sha256 = s.ColumnText(8);
  r.record_sha256 = s.ColumnText(9);
  return r;
}

// Why a stored row's columns disagree with its body; empty when they agree.
std::string ColumnMismatch(const sqlite::Statement& s, const DecisionRecord& r) {
  if (s.ColumnText(0) != r.ns) return "its namespace column differs from its body";
  if (s.ColumnInt(1) != r.seq)
    return "its seq column (" + std::to_string(s.ColumnInt(1)) + ") differs from its body (" +
           std::to_string(r.seq) + "): moved";
  if (s.ColumnText(2) != r.event_id) return "its event_id column differs from its body";
  if (s.ColumnText(3) != r.session_id) return "its session_id column differs from its body";
  if (s.ColumnDouble(4) != r.capture_time) return "its capture_time column differs from its body";
  if (s.ColumnInt(5) != static_cast<std::int64_t>(r.final_mode))
    return "its final_mode column differs from its body";
  if ((s.ColumnInt(6) != 0) != r.needs_confirmation)
    return "its needs_confirmation column differs from its body";
  return "";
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
    return ReadDecision(s);
  }

  Result<DecisionPage> List(const DecisionQuery& q) override {
    // With a session, its index bounds the rows read (a session's records
    // in the capture window), which are then sorted by seq; left to itself
    // the planner walks the primary key in seq order over the whole namespace.
    std::string sql = std::string("SELECT ") + kDecisionColumns + " FROM decisions" +
                      (q.session_id ? " INDEXED BY decisions_by_session" : "") +
                      " WHERE namespace = ?1 AND seq > ?2";
    if (q.session_id) sql += " AND session_id = ?3";
    if (q.from) sql += " AND capture_time >= ?4";
    if (q.to) sql += " AND capture_time < ?5";
    if (q.mode) sql += " AND final_mode = ?6";
    if (q.needs_confirmation) sql += " AND needs_confirmation = ?7";
    // The principal is in the body only: the rows the other terms (and the
    // session index) leave are read for it (SQLite's built-in JSON functions).
    if (q.principal) sql += " AND json_extract(body, '$.principal') = ?9";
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
      LOCOMEM_ASSIGN_OR_RETURN(DecisionRecord r, ReadDecision(s));
      r.seq = s.ColumnInt(1);  // the page token follows the stored order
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
    std::string prev(kGenesisSha256);
    std::int64_t expected = 1;
    auto broken = [&](std::int64_t seq, std::string event_id, std::string why) {
      report.first_break = ChainBreak{ns, seq, std::move(event_id), std::move(why)};
      return Status::Ok();
    };
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
      if (!row) {
        if (expected > 1) report.heads.push_back({ns, expected - 1, prev});
        return Status::Ok();
      }
      const std::int64_t seq = s.ColumnInt(1);
      const std::string body = s.ColumnText(7);
      const std::string stored_prev = s.ColumnText(8);
      const std::string stored_hash = s.ColumnText(9);
      auto parsed = ParseDecisionBody(body);
      if (!parsed.ok())
        return broken(seq, s.ColumnText(2), "its body does not parse: " + parsed.status().message());
      if (std::string why = ColumnMismatch(s, *parsed); !why.empty())
        return broken(seq, parsed->event_id, why);
      if (ChainSha256(stored_prev, body) != stored_hash) {
        return broken(seq, parsed->event_id, "its hash does not match its contents: edited");
      }
      if (seq != expected) {
        return broken(seq, parsed->event_id,
                      "expected seq " + std::to_string(expected) + ": a record before it was deleted");
      }
      if (stored_prev != prev) {
        return broken(seq, parsed->event_id, "its prev_sha256 is not the previous record's hash");
      }
      prev = stored_hash;
      ++expected;
      ++report.records;
    }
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
                                                "prev_sha256, record_sha256) VALUES (?,?,?,?,?,?,?,?,?,?)"));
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
  return std::unique_ptr<DecisionLog>(new SqliteDecisionLog(path, std::move(db)));
}

}  // namespace locomem::memory
