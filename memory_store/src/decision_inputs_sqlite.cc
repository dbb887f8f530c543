#include "decision_inputs_sqlite.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <utility>
#include <vector>

namespace locomem::memory {

// stored_at orders pruning (oldest first); bytes is the grid, audio and
// context together, so the size cap is one SUM over the table; context is
// the replay context (schema version 6).
const char* const kCreateDecisionInputs = R"sql(
CREATE TABLE decision_inputs (
  namespace TEXT NOT NULL,
  seq INTEGER NOT NULL,
  event_id TEXT NOT NULL,
  grid BLOB NOT NULL,
  audio BLOB NOT NULL,
  bytes INTEGER NOT NULL,
  stored_at REAL NOT NULL,
  context BLOB NOT NULL DEFAULT x'',
  PRIMARY KEY (namespace, seq)
);
CREATE INDEX decision_inputs_by_age ON decision_inputs(stored_at);
CREATE TABLE decision_feedback (
  namespace TEXT NOT NULL,
  event_id TEXT NOT NULL,
  decision_seq INTEGER NOT NULL,
  decision_sha256 TEXT NOT NULL,
  confirmed_mode INTEGER NOT NULL,
  principal TEXT NOT NULL,
  at REAL NOT NULL
);
CREATE INDEX decision_feedback_by_event ON decision_feedback(namespace, event_id);
)sql";

const char* const kAddReplayContext = R"sql(
ALTER TABLE decision_inputs ADD COLUMN context BLOB NOT NULL DEFAULT x'';
)sql";

// The effective configurations records were answered under, by the SHA-256
// their records name (DecisionRecord::config_hash).
const char* const kCreateDecisionConfigs = R"sql(
CREATE TABLE decision_configs (
  sha256 TEXT PRIMARY KEY,
  body TEXT NOT NULL,
  first_used REAL NOT NULL
);
)sql";

Status InsertDecisionConfig(sqlite::Database& db, const std::string& sha256, const std::string& text) {
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  LOCOMEM_ASSIGN_OR_RETURN(
      auto ins,
      db.Prepare("INSERT OR IGNORE INTO decision_configs(sha256, body, first_used) VALUES (?,?,?)"));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(1, std::string_view(sha256)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(2, std::string_view(text)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(3, now));
  return ins.Run();
}

Result<std::string> ReadDecisionConfig(sqlite::Database& db, const std::string& sha256) {
  LOCOMEM_ASSIGN_OR_RETURN(auto s, db.Prepare("SELECT body FROM decision_configs WHERE sha256 = ?"));
  LOCOMEM_RETURN_IF_ERROR(s.Bind(1, std::string_view(sha256)));
  LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
  if (!row) return NotFound("no configuration with SHA-256 " + sha256 + " is stored");
  return s.ColumnText(0);
}

Status InsertDecisionInputs(sqlite::Database& db, const DecisionRecord& r) {
  if (r.inputs == nullptr) return Status::Ok();
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  LOCOMEM_ASSIGN_OR_RETURN(auto* ins, db.Cached("INSERT INTO decision_inputs(namespace, seq, event_id, grid, "
                                                "audio, bytes, stored_at, context) "
                                                "VALUES (?,?,?,?,?,?,?,?)"));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(1, std::string_view(r.ns)));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(2, r.seq));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(3, std::string_view(r.event_id)));
  LOCOMEM_RETURN_IF_ERROR(ins->BindBytes(4, r.inputs->grid));
  LOCOMEM_RETURN_IF_ERROR(ins->BindBytes(5, r.inputs->audio));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(6, r.inputs->bytes()));
  LOCOMEM_RETURN_IF_ERROR(ins->Bind(7, now));
  LOCOMEM_RETURN_IF_ERROR(ins->BindBytes(8, r.inputs->context));
  Status s = ins->Run();
  if (!s.ok()) ins->Reset();
  return s;
}

Result<DecisionInputs> ReadDecisionInputs(sqlite::Database& db, const std::string& ns,
                                          const std::string& event_id) {
  // The newest record of the event, as DecisionLog::Get answers.
  LOCOMEM_ASSIGN_OR_RETURN(auto s, db.Prepare("SELECT i.grid, i.audio, i.context FROM decisions d "
                                              "JOIN decision_inputs i "
                                              "ON i.namespace = d.namespace AND i.seq = d.seq "
                                              "WHERE d.namespace = ? AND d.event_id = ? "
                                              "ORDER BY d.seq DESC LIMIT 1"));
  LOCOMEM_RETURN_IF_ERROR(s.Bind(1, std::string_view(ns)));
  LOCOMEM_RETURN_IF_ERROR(s.Bind(2, std::string_view(event_id)));
  LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
  if (!row)
    return NotFound("no inputs kept for event '" + event_id + "' in namespace '" + ns +
                    "' (decisions.keep_inputs, or pruned)");
  DecisionInputs in;
  in.grid = s.ColumnBytes(0);
  in.audio = s.ColumnBytes(1);
  in.context = s.ColumnBytes(2);
  return in;
}

Result<InputsPruned> PruneDecisionInputs(sqlite::Database& db, const InputRetention& retention, double now) {
  InputsPruned out;
  sqlite::Transaction txn(db);
  LOCOMEM_RETURN_IF_ERROR(txn.Begin());
  // Count and bytes of the inputs stored before `before` (all when nullopt).
  auto sum = [&](std::optional<double> before) -> Result<std::pair<std::int64_t, std::int64_t>> {
    LOCOMEM_ASSIGN_OR_RETURN(auto s, db.Prepare(std::string("SELECT count(*), coalesce(sum(bytes), 0) FROM "
                                                            "decision_inputs") +
                                                (before ? " WHERE stored_at < ?" : "")));
    if (before) LOCOMEM_RETURN_IF_ERROR(s.Bind(1, *before));
    LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) return std::make_pair(std::int64_t{0}, std::int64_t{0});
    return std::make_pair(s.ColumnInt(0), s.ColumnInt(1));
  };
  if (retention.retention_days > 0) {
    const double cutoff = now - retention.retention_days * 86400.0;
    LOCOMEM_ASSIGN_OR_RETURN(auto old, sum(cutoff));
    LOCOMEM_ASSIGN_OR_RETURN(auto del, db.Prepare("DELETE FROM decision_inputs WHERE stored_at < ?"));
    LOCOMEM_RETURN_IF_ERROR(del.Bind(1, cutoff));
    LOCOMEM_RETURN_IF_ERROR(del.Run());
    out.by_age = old.first;
    out.bytes += old.second;
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto left, sum(std::nullopt));
  out.kept = left.first;
  out.kept_bytes = left.second;
  if (retention.max_bytes > 0 && out.kept_bytes > retention.max_bytes) {
    // Oldest first until the rest fits: walk by age, summing what goes.
    LOCOMEM_ASSIGN_OR_RETURN(
        auto walk, db.Prepare("SELECT namespace, seq, bytes FROM decision_inputs ORDER BY stored_at, seq"));
    LOCOMEM_ASSIGN_OR_RETURN(auto del,
                             db.Prepare("DELETE FROM decision_inputs WHERE namespace = ? AND seq = ?"));
    std::vector<std::pair<std::string, std::int64_t>> doomed;
    std::int64_t over = out.kept_bytes - retention.max_bytes;
    while (over > 0) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, walk.Step());
      if (!row) break;
      doomed.emplace_back(walk.ColumnText(0), walk.ColumnInt(1));
      over -= walk.ColumnInt(2);
      out.bytes += walk.ColumnInt(2);
      out.kept_bytes -= walk.ColumnInt(2);
    }
    walk = sqlite::Statement();
    for (const auto& [ns, seq] : doomed) {
      LOCOMEM_RETURN_IF_ERROR(del.Bind(1, std::string_view(ns)));
      LOCOMEM_RETURN_IF_ERROR(del.Bind(2, seq));
      LOCOMEM_RETURN_IF_ERROR(del.Run());
    }
    out.by_size = static_cast<std::int64_t>(doomed.size());
    out.kept -= out.by_size;
  }
  LOCOMEM_RETURN_IF_ERROR(txn.Commit());
  return out;
}

Status InsertDecisionFeedback(sqlite::Database& db, DecisionFeedback& f) {
  LOCOMEM_ASSIGN_OR_RETURN(auto head,
                           db.Prepare("SELECT seq, record_sha256 FROM decisions WHERE namespace = ? "
                                      "AND event_id = ? ORDER BY seq DESC LIMIT 1"));
  LOCOMEM_RETURN_IF_ERROR(head.Bind(1, std::string_view(f.ns)));
  LOCOMEM_RETURN_IF_ERROR(head.Bind(2, std::string_view(f.event_id)));
  LOCOMEM_ASSIGN_OR_RETURN(bool row, head.Step());
  if (!row) return NotFound("no decision record of event '" + f.event_id + "' in namespace '" + f.ns + "'");
  f.decision_seq = head.ColumnInt(0);
  f.decision_sha256 = head.ColumnText(1);
  head = sqlite::Statement();
  LOCOMEM_ASSIGN_OR_RETURN(auto ins,
                           db.Prepare("INSERT INTO decision_feedback(namespace, event_id, decision_seq, "
                                      "decision_sha256, confirmed_mode, principal, at) "
                                      "VALUES (?,?,?,?,?,?,?)"));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(1, std::string_view(f.ns)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(2, std::string_view(f.event_id)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(3, f.decision_seq));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(4, std::string_view(f.decision_sha256)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(5, static_cast<std::int64_t>(f.confirmed_mode)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(6, std::string_view(f.principal)));
  LOCOMEM_RETURN_IF_ERROR(ins.Bind(7, f.at));
  return ins.Run();
}

Result<std::vector<DecisionFeedback>> ReadDecisionFeedback(sqlite::Database& db, const std::string& ns,
                                                           const std::string& event_id) {
  LOCOMEM_ASSIGN_OR_RETURN(auto s,
                           db.Prepare("SELECT decision_seq, decision_sha256, confirmed_mode, principal, at "
                                      "FROM decision_feedback WHERE namespace = ? AND event_id = ? "
                                      "ORDER BY at, rowid"));
  LOCOMEM_RETURN_IF_ERROR(s.Bind(1, std::string_view(ns)));
  LOCOMEM_RETURN_IF_ERROR(s.Bind(2, std::string_view(event_id)));
  std::vector<DecisionFeedback> out;
  while (true) {
    LOCOMEM_ASSIGN_OR_RETURN(bool row, s.Step());
    if (!row) break;
    DecisionFeedback f;
    f.ns = ns;
    f.event_id = event_id;
    f.decision_seq = s.ColumnInt(0);
    f.decision_sha256 = s.ColumnText(1);
    const auto mode = s.ColumnInt(2);
    f.confirmed_mode = mode >= 1 && mode <= kModeCount ? static_cast<Mode>(mode) : Mode::kLevelGround;
    f.principal = s.ColumnText(3);
    f.at = s.ColumnDouble(4);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace locomem::memory
