// The LTM database schema and its version check.
//
// Version history:
//   1: schema_version, namespaces, events (embeddings as float32 BLOBs).
//   2: events.label_source (INTEGER, LabelSource) and events.frame_set (float32
//      BLOB or NULL, locomem/frame_set.h). A version-1 file is migrated in
//      place when opened (both columns added; old events have no frame set).
//   3: models (fitted models per namespace and kind, every version kept,
//      locomem/stored_model.h). A version-1 or -2 file is migrated in place
//      when opened (the table is added, empty).
//   4: decisions (the decision records, docs/DECISIONS.md; decision_sqlite.h).
//      Older files are migrated in place when opened (the table is added, empty).
//   5: decision_inputs and decision_feedback (decision_inputs_sqlite.h).
//   6: decision_inputs.context (the replay context) and decision_configs (the
//      configurations records name). A version-5 file gets the column (empty
//      for the inputs kept before) and the table.
//   7: decisions.principal and its index decisions_by_principal (a gateway's
//      list without a session reads its own records only). Files of versions
//      4-6 get the column, filled from each record's body.
#pragma once

#include <string>

#include "locomem/types.h"
#include "sqlite_db.h"

namespace locomem::memory {

inline constexpr int kLtmSchemaVersion = 7;

/// Creates the schema in an empty database, or checks that an existing one
/// has kLtmSchemaVersion (migrating an older version in one transaction).
/// FAILED_PRECONDITION with a message naming
/// the file and both versions when it does not, or when the file holds
/// tables but is not a locomem LTM database.
Status EnsureLtmSchema(sqlite::Database& db, const std::string& path);

/// The event metadata columns, in the order ReadEventColumns expects (column
/// 0 is the row id, the last kFrameSetColumn is the frame set, read by the
/// caller); the embeddings are not included.
inline constexpr const char* kEventColumns =
    "row, id, namespace, session_id, mode, confirmed_mode, category, confidence, vagueness, discrepancy, "
    "importance_score, command, summary, timestamp, base_importance, last_reinforced, importance, "
    "access_count, label_source, frame_set";
inline constexpr int kFrameSetColumn = 19;
/// First column after kEventColumns (text_embedding when selected next).
inline constexpr int kAfterEventColumns = 20;

/// Reads the kEventColumns of the current row into an event (no embeddings,
/// no frame set).
LtmEvent ReadEventColumns(const sqlite::Statement& s, double* base_importance);

}  // namespace locomem::memory
