// The PostgreSQL LTM schema: versioned migrations recorded in
// schema_migrations (postgres_records.h).
#pragma once

#include <string>

#include "locomem/status.h"
#include "postgres_conn.h"

namespace locomem::memory {

/// Applies the migrations the database lacks, in one transaction under an
/// advisory lock (concurrent openers migrate once). FAILED_PRECONDITION when
/// the database holds a migration newer than kPostgresSchemaVersion, or LTM
/// tables without a schema_migrations record.
Status MigratePostgres(pg::Connection& conn, const std::string& name);

/// The event columns every read selects, in this order (embeddings excluded):
/// row_id, id, namespace, session_id, mode, confirmed_mode, category,
/// confidence, vagueness, discrepancy, importance_score, command, summary,
/// captured_at, base_importance, last_reinforced, importance, access_count,
/// label_source, frame_set.
inline constexpr const char* kPgEventColumns =
    "row_id, id, namespace, session_id, mode, confirmed_mode, category, confidence, vagueness, discrepancy, "
    "importance_score, command, summary, captured_at, base_importance, last_reinforced, importance, "
    "access_count, label_source, frame_set";
inline constexpr int kPgFrameSetColumn = 19;
inline constexpr int kPgAfterEventColumns = 20;

}  // namespace locomem::memory
