// The LTM database schema and its version check.
//
// Version history:
//   1: schema_version, namespaces, events (embeddings as float32 BLOBs).
#pragma once

#include <string>

#include "locomem/types.h"
#include "sqlite_db.h"

namespace locomem::memory {

inline constexpr int kLtmSchemaVersion = 1;

/// Creates the schema in an empty database, or checks that an existing one
/// has exactly kLtmSchemaVersion. FAILED_PRECONDITION with a message naming
/// the file and both versions when it does not, or when the file holds
/// tables but is not a locomem LTM database.
Status EnsureLtmSchema(sqlite::Database& db, const std::string& path);

/// The event metadata columns, in the order ReadEventColumns expects (column
/// 0 is the row id); embeddings are not included.
inline constexpr const char* kEventColumns =
    "row, id, namespace, session_id, mode, confirmed_mode, category, confidence, vagueness, discrepancy, "
    "importance_score, command, summary, timestamp, base_importance, last_reinforced, importance, "
    "access_count";

/// Reads the kEventColumns of the current row into an event (no embeddings).
LtmEvent ReadEventColumns(const sqlite::Statement& s, double* base_importance);

}  // namespace locomem::memory
