// The inputs kept beside decision records in the LTM SQLite file
// (locomem/memory/decision_inputs.h; schema version 5).
#pragma once

#include "locomem/memory/decision_inputs.h"
#include "sqlite_db.h"

namespace locomem::memory {

/// Schema version 5: one row per record that kept its inputs, keyed like the record.
extern const char* const kCreateDecisionInputs;

/// Stores `record.inputs` (when set) beside the record just inserted, in the
/// caller's open transaction.
Status InsertDecisionInputs(sqlite::Database& db, const DecisionRecord& record);
/// The newest record's kept inputs of an event; NOT_FOUND when none.
Result<DecisionInputs> ReadDecisionInputs(sqlite::Database& db, const std::string& ns,
                                          const std::string& event_id);
/// Deletes inputs stored before `now - retention_days`, then the oldest
/// beyond `max_bytes`, in one transaction.
Result<InputsPruned> PruneDecisionInputs(sqlite::Database& db, const InputRetention& retention, double now);

}  // namespace locomem::memory
