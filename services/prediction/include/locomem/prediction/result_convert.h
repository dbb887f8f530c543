// Domain -> API conversions specific to the prediction service
// (PredictionResult -> v1::PredictResult) and the condition enum mapping.
// Pure functions, thread-safe.
#pragma once

#include "locomem/agent/pipeline.h"
#include "locomem/types.h"
#include "locomem/v1/prediction.pb.h"

namespace locomem::prediction {

/// The full result; retrieved LTM events are sent without their embeddings.
v1::PredictResult PredictResultToProto(const agent::PredictionResult& r);
/// CONDITION_UNSPECIFIED maps to nullopt (the deployment default).
std::optional<agent::Condition> ConditionFromProto(v1::Condition c);
v1::Condition ConditionToProto(agent::Condition c);

}  // namespace locomem::prediction
