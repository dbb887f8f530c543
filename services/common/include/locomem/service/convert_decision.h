// Conversions between the decision messages (proto/locomem/v1/decisions.proto
// and the decision RPCs of memory.proto) and memory::DecisionRecord: what the
// prediction service's DecisionService answers and what travels between
// locomem-prediction and a remote locomem-memory, which stores the records.
//
// A record travels as its canonical body (docs/DECISIONS.md), the one
// serialisation of every field, so both sides agree on it byte for byte.
#pragma once

#include <vector>

#include "locomem/memory/decision.h"
#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/status.h"
#include "locomem/v1/decisions.pb.h"
#include "locomem/v1/memory.pb.h"

namespace locomem::service {

/// A stored record: its indexed fields, its chain fields and its body as stored.
void ToProto(const memory::DecisionRecord& in, v1::DecisionRecord* out);
/// A stored record read back: parsed from its body, the chain fields and the
/// stored body from the message. DATA_LOSS when the body does not parse.
Result<memory::DecisionRecord> FromProto(const v1::DecisionRecord& in);

void ToProto(const memory::DecisionFeedback& in, v1::DecisionFeedback* out);
/// `ns` and `event_id` are the record's (the message does not repeat them).
memory::DecisionFeedback FromProto(const v1::DecisionFeedback& in, const std::string& ns,
                                   const std::string& event_id);

/// A record to store: its canonical body and the inputs kept beside it.
void ToProto(const memory::DecisionRecord& record, v1::DecisionWrite* out);
/// The record a DecisionWrite asks to store (chain fields empty; the store
/// sets them). INVALID_ARGUMENT when the body is not a record's.
Result<memory::DecisionRecord> FromProto(const v1::DecisionWrite& in);

void ToProto(const memory::DecisionInputs& in, v1::DecisionInputsBytes* out);
memory::DecisionInputs FromProto(const v1::DecisionInputsBytes& in);

}  // namespace locomem::service
