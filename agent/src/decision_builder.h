// Internal: the decision record of one answer (docs/DECISIONS.md), built at
// the pipeline's store step from the result, its stored inputs and the
// caller's context.
#pragma once

#include "locomem/agent/pipeline.h"
#include "locomem/memory/decision.h"

namespace locomem::agent {

/// The memory condition as the record names it, and back (Agent::Replay).
memory::DecisionCondition RecordedCondition(Condition c);
Condition ConditionOfRecord(memory::DecisionCondition c);

/// Wall-clock seconds (the record's server times).
double WallSeconds();

/// The record of `committed` (a cascade revision when opts.decision_answered
/// names the answer given first: that answer is the outcome and `committed`
/// its revision). Chain fields are left for the store.
memory::DecisionRecord BuildDecisionRecord(const PredictionResult& committed, const DeferredStore& d,
                                           const RequestOptions& opts);

/// Writes a record of an event that wrote nothing to LTM. A failure does not
/// fail the answer (the worker's exoskeleton still gets it): it is logged
/// and named in the result's fallback_reason.
void RecordAlone(memory::DecisionRecorder& recorder, memory::DecisionRecord& record, PredictionResult& r);

}  // namespace locomem::agent
