// The agent's answer in the API's terms: PredictionResult ->
// v1::PredictResult, its JSON (the protobuf JSON mapping, as REST answers
// and `locomem predict --json` prints), the condition enum mapping and the
// spellings of a mode. Its own library (locomem_result_convert): it is the
// one place that knows both the agent and the API.
// Pure functions, thread-safe.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "locomem/agent/pipeline.h"
#include "locomem/modes.h"
#include "locomem/status.h"
#include "locomem/types.h"
#include "locomem/v1/prediction.pb.h"

namespace locomem::service {

/// The full result; retrieved LTM events are sent without their embeddings.
v1::PredictResult PredictResultToProto(const agent::PredictionResult& r);
/// CONDITION_UNSPECIFIED maps to nullopt (the deployment default).
std::optional<agent::Condition> ConditionFromProto(v1::Condition c);
v1::Condition ConditionToProto(agent::Condition c);
/// A mode written as text, one rule for both transports: the enum constant
/// ("STAIR_ASCENSION") or the display name ("Stair Ascension"); nullopt otherwise.
std::optional<Mode> ModeFromSpelling(std::string_view text);
/// A message in the protobuf JSON mapping, every field printed (defaults
/// included); INTERNAL when it cannot be printed (a string holding invalid UTF-8).
Result<std::string> ApiJson(const google::protobuf::Message& message);

}  // namespace locomem::service
