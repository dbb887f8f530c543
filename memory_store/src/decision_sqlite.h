// The decision records' table in the LTM SQLite file: its schema and the
// insert that extends a namespace's hash chain (decision_sqlite.cc).
#pragma once

#include "locomem/memory/decision.h"
#include "sqlite_db.h"

namespace locomem::memory {

/// The decision records (docs/DECISIONS.md): schema version 4, with the
/// principal column of version 7.
extern const char* const kCreateDecisions;
/// Schema version 7 on a file holding the version-4 table: the principal
/// column and its index, backfilled from the bodies.
extern const char* const kAddDecisionPrincipal;

/// Appends `record` to its namespace's chain inside the caller's open
/// transaction: sets seq, prev_sha256 and record_sha256 from the namespace's
/// newest stored record, then inserts it. The newest record is read from the
/// table itself (not cached), so a rolled-back savepoint leaves nothing stale.
Status InsertDecision(sqlite::Database& db, DecisionRecord& record);

}  // namespace locomem::memory
