// Domain -> API conversions specific to the prediction service
// (PredictionResult -> v1::PredictResult), the condition enum mapping and
// the spellings of a mode.
// Pure functions, thread-safe.
#pragma once

#include <optional>
#include <string_view>

#include "locomem/agent/pipeline.h"
#include "locomem/modes.h"
#include "locomem/types.h"
#include "locomem/v1/prediction.pb.h"

namespace locomem::prediction {

/// The full result; retrieved LTM events are sent without their embeddings.
v1::PredictResult PredictResultToProto(const agent::PredictionResult& r);
/// CONDITION_UNSPECIFIED maps to nullopt (the deployment default).
std::optional<agent::Condition> ConditionFromProto(v1::Condition c);
v1::Condition ConditionToProto(agent::Condition c);
/// A mode written as text, one rule for both transports: the enum constant
/// ("STAIR_ASCENSION") or the display name ("Stair Ascension"); nullopt otherwise.
std::optional<Mode> ModeFromSpelling(std::string_view text);

}  // namespace locomem::prediction
