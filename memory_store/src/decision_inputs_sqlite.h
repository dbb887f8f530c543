// What is kept beside decision records in the LTM SQLite file (schema
// versions 5 and 6): their inputs (locomem/memory/decision_inputs.h) and the
// feedback linked to them (decision_feedback.h).
#pragma once

#include <vector>

#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "sqlite_db.h"

namespace locomem::memory {

/// Schema version 5: one row per record that kept its inputs, keyed like
/// the record, and one per feedback naming the record it corrects.
extern const char* const kCreateDecisionInputs;
/// Schema version 6: the replay context beside the inputs, and the
/// configurations the records name.
extern const char* const kAddReplayContext;
extern const char* const kCreateDecisionConfigs;

/// Stores an effective configuration under its SHA-256 (kept once).
Status InsertDecisionConfig(sqlite::Database& db, const std::string& sha256, const std::string& text);
/// NOT_FOUND when no configuration of that hash is stored.
Result<std::string> ReadDecisionConfig(sqlite::Database& db, const std::string& sha256);

/// Stores `record.inputs` (when set) beside the record just inserted, in the
/// caller's open transaction.
Status InsertDecisionInputs(sqlite::Database& db, const DecisionRecord& record);
/// The newest record's kept inputs of an event; NOT_FOUND when none.
Result<DecisionInputs> ReadDecisionInputs(sqlite::Database& db, const std::string& ns,
                                          const std::string& event_id);
/// Deletes inputs stored before `now - retention_days`, then the oldest
/// beyond `max_bytes`, in one transaction.
Result<InputsPruned> PruneDecisionInputs(sqlite::Database& db, const InputRetention& retention, double now);

/// Links `feedback` to its event's newest record and stores it.
Status InsertDecisionFeedback(sqlite::Database& db, DecisionFeedback& feedback);
/// An event's feedback, oldest first.
Result<std::vector<DecisionFeedback>> ReadDecisionFeedback(sqlite::Database& db, const std::string& ns,
                                                           const std::string& event_id);

}  // namespace locomem::memory
