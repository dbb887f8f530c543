// The decision records' table in the LTM SQLite file: its schema and the
// insert that extends a namespace's hash chain (decision_sqlite.cc).
#pragma once

#include "locomem/memory/decision.h"
#include "sqlite_db.h"

namespace locomem::memory {

/// Schema version 4: the decision records (docs/DECISIONS.md).
extern const char* const kCreateDecisions;

/// Appends `record` to its namespace's chain inside the caller's open
/// transaction: sets seq, prev_sha256 and record_sha256 from the namespace's
/// newest stored record, then inserts it. The newest record is read from the
/// table itself (not cached), so a rolled-back savepoint leaves nothing stale.
Status InsertDecision(sqlite::Database& db, DecisionRecord& record);

}  // namespace locomem::memory
