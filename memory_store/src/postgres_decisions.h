// The decision records in a PostgreSQL LTM database (docs/DECISIONS.md,
// "Storage"): the tables of migration 4 and the chained insert that
// LtmRecords::WriteGroup runs inside the group commit's transaction, in the
// event's savepoint (postgres_records.cc).
//
// The chain of a namespace is extended by one writer at a time, in any
// process: a write takes the namespace's transaction-level advisory lock
// (LockDecisionChains) before it reads the newest record, and holds it until
// its transaction ends, so the next writer reads the record it committed.
// (namespace, seq) is the primary key, so two records can never share a
// place in a chain even if that lock were bypassed.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "locomem/memory/decision.h"
#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "postgres_conn.h"

namespace locomem::memory {

/// Migration 4: ltm_decisions, ltm_decision_inputs, ltm_decision_feedback,
/// ltm_decision_configs and their indexes.
const std::vector<const char*>& PostgresDecisionTables();

/// Takes the chain lock of every namespace in `namespaces` for the open
/// transaction, in sorted order (writers of several namespaces at once never
/// wait on each other in a cycle).
Status LockDecisionChains(pg::Connection& conn, const std::set<std::string>& namespaces);

/// Appends `record` to its namespace's chain inside the caller's open
/// transaction (whose LockDecisionChains holds the namespace): sets seq,
/// prev_sha256 and record_sha256 from the newest stored record, inserts it
/// and its kept inputs (record.inputs, when set).
Status InsertPostgresDecision(pg::Connection& conn, DecisionRecord& record);

}  // namespace locomem::memory
