#include "ltm_schema.h"

#include "decision_inputs_sqlite.h"
#include "decision_sqlite.h"

namespace locomem::memory {
namespace {

// Version 3: the fitted models of a namespace, every version kept (the
// newest is the one in use). Not tied to the namespaces table: a model may be
// stored before the namespace holds any event.
constexpr const char* kCreateModels = R"sql(
CREATE TABLE models (
  namespace TEXT NOT NULL,
  kind INTEGER NOT NULL,                  -- ModelKind (1 fusion)
  version INTEGER NOT NULL,               -- 1, 2, ... per (namespace, kind)
  id TEXT NOT NULL,                       -- <kind>-v<version>-<12 hex of SHA-256(body)>
  body BLOB NOT NULL,                     -- the model's own serialisation, opaque
  description TEXT NOT NULL,
  created_at REAL NOT NULL,               -- wall-clock seconds
  PRIMARY KEY (namespace, kind, version)
);
)sql";

constexpr const char* kCreateSchema = R"sql(
CREATE TABLE schema_version (version INTEGER NOT NULL);
CREATE TABLE namespaces (
  name TEXT PRIMARY KEY,
  text_dim INTEGER NOT NULL,
  image_dim INTEGER NOT NULL
);
CREATE TABLE events (
  row INTEGER PRIMARY KEY AUTOINCREMENT,  -- never reused: doubles as the vector-index label
  id TEXT NOT NULL UNIQUE,
  namespace TEXT NOT NULL REFERENCES namespaces(name),
  session_id TEXT NOT NULL,
  mode INTEGER NOT NULL,
  confirmed_mode INTEGER,                 -- NULL when not labelled
  category INTEGER NOT NULL,              -- 1 routine, 2 safety_critical
  confidence REAL NOT NULL,
  vagueness REAL NOT NULL,
  discrepancy REAL NOT NULL,
  importance_score REAL NOT NULL,         -- the perception's importance score
  command TEXT NOT NULL,
  summary TEXT NOT NULL,
  timestamp REAL NOT NULL,
  base_importance REAL NOT NULL,          -- importance at last_reinforced; decay runs from here
  last_reinforced REAL NOT NULL,
  importance REAL NOT NULL,               -- current importance as of the last maintenance
  access_count INTEGER NOT NULL,
  text_embedding BLOB NOT NULL,
  image_embedding BLOB NOT NULL,
  label_source INTEGER NOT NULL DEFAULT 0,
  frame_set BLOB
);
-- label_source: LabelSource (0 prediction, 1 self-labelled, 2 guard override);
-- frame_set: float32 per-frame descriptors, NULL when absent. (No comment
-- after the last column: SQLite's ALTER TABLE rewrites that text.)
CREATE INDEX events_by_namespace ON events(namespace);
)sql";

Result<bool> TableExists(sqlite::Database& db, const char* name) {
  LOCOMEM_ASSIGN_OR_RETURN(auto stmt,
                           db.Prepare("SELECT 1 FROM sqlite_master WHERE type='table' AND name=?"));
  LOCOMEM_RETURN_IF_ERROR(stmt.Bind(1, std::string_view(name)));
  return stmt.Step();
}

}  // namespace

/// Reads the metadata columns (kEventColumns order) into an event.
LtmEvent ReadEventColumns(const sqlite::Statement& s, double* base_importance) {
  LtmEvent e;
  e.id = s.ColumnText(1);
  e.ns = s.ColumnText(2);
  e.session_id = s.ColumnText(3);
  e.mode = static_cast<Mode>(s.ColumnInt(4));
  if (!s.ColumnIsNull(5)) e.confirmed_mode = static_cast<Mode>(s.ColumnInt(5));
  e.category = static_cast<LtmCategory>(s.ColumnInt(6));
  e.scores.confidence = s.ColumnDouble(7);
  e.scores.vagueness = s.ColumnDouble(8);
  e.scores.discrepancy = s.ColumnDouble(9);
  e.scores.importance = s.ColumnDouble(10);
  e.command = s.ColumnText(11);
  e.summary = s.ColumnText(12);
  e.timestamp = s.ColumnDouble(13);
  *base_importance = s.ColumnDouble(14);
  e.last_reinforced = s.ColumnDouble(15);
  e.importance = s.ColumnDouble(16);
  e.access_count = s.ColumnInt(17);
  const auto source = s.ColumnInt(18);
  e.label_source = source >= 0 && source <= 2 ? static_cast<LabelSource>(source) : LabelSource::kPrediction;
  return e;
}

Status EnsureLtmSchema(sqlite::Database& db, const std::string& path) {
  LOCOMEM_ASSIGN_OR_RETURN(bool has_version, TableExists(db, "schema_version"));
  if (!has_version) {
    LOCOMEM_ASSIGN_OR_RETURN(auto count_stmt, db.Prepare("SELECT count(*) FROM sqlite_master"));
    LOCOMEM_ASSIGN_OR_RETURN(bool row, count_stmt.Step());
    if (row && count_stmt.ColumnInt(0) > 0) {
      return FailedPrecondition(
          "'" + path + "' is a SQLite database without a schema_version table: not a locomem LTM store");
    }
    sqlite::Transaction txn(db);
    LOCOMEM_RETURN_IF_ERROR(txn.Begin());
    LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateSchema));
    LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateModels));
    LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateDecisions));
    LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateDecisionInputs));
    LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateDecisionConfigs));
    LOCOMEM_RETURN_IF_ERROR(
        db.Exec("INSERT INTO schema_version(version) VALUES (" + std::to_string(kLtmSchemaVersion) + ")"));
    return txn.Commit();
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto stmt, db.Prepare("SELECT version FROM schema_version"));
  LOCOMEM_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return FailedPrecondition("'" + path + "' has an empty schema_version table");
  const auto version = stmt.ColumnInt(0);
  if (version >= 1 && version < kLtmSchemaVersion) {
    stmt = sqlite::Statement();
    sqlite::Transaction txn(db);
    LOCOMEM_RETURN_IF_ERROR(txn.Begin());
    // Another process may have migrated the file between the read above and
    // this write lock (BEGIN IMMEDIATE): read the version again under it.
    LOCOMEM_ASSIGN_OR_RETURN(auto again, db.Prepare("SELECT version FROM schema_version"));
    LOCOMEM_ASSIGN_OR_RETURN(bool still, again.Step());
    const auto current = still ? again.ColumnInt(0) : version;
    again = sqlite::Statement();
    if (current == kLtmSchemaVersion) return txn.Commit();
    if (current < 1 || current > kLtmSchemaVersion) {
      return FailedPrecondition("LTM database '" + path + "' changed to schema version " +
                                std::to_string(current) + " while it was being opened");
    }
    if (current == 1) {
      // Version 1 had no label source and no frame sets: add both columns.
      LOCOMEM_RETURN_IF_ERROR(
          db.Exec("ALTER TABLE events ADD COLUMN label_source INTEGER NOT NULL DEFAULT 0;"
                  "ALTER TABLE events ADD COLUMN frame_set BLOB;"));
    }
    // Versions 1 and 2 had no fitted models, versions 1 to 3 no decision
    // records, versions 1 to 4 no kept inputs, version 5 no replay context,
    // versions 4 to 6 no principal column.
    if (current < 3) LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateModels));
    if (current < 4) LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateDecisions));
    if (current >= 4) LOCOMEM_RETURN_IF_ERROR(db.Exec(kAddDecisionPrincipal));
    if (current < 5) LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateDecisionInputs));
    if (current == 5) LOCOMEM_RETURN_IF_ERROR(db.Exec(kAddReplayContext));
    if (current < 6) LOCOMEM_RETURN_IF_ERROR(db.Exec(kCreateDecisionConfigs));
    LOCOMEM_RETURN_IF_ERROR(
        db.Exec("UPDATE schema_version SET version = " + std::to_string(kLtmSchemaVersion) + ";"));
    return txn.Commit();
  }
  if (version != kLtmSchemaVersion) {
    return FailedPrecondition("LTM database '" + path + "' has schema version " + std::to_string(version) +
                              "; this build of locomem reads version " + std::to_string(kLtmSchemaVersion) +
                              " only");
  }
  return Status::Ok();
}

}  // namespace locomem::memory
