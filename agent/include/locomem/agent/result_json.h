// JSON rendering of a PredictionResult with the field names and enum spellings
// of the API's PredictResult under protobuf's JSON mapping (lowerCamelCase,
// enum value names, int64 as strings), so that tools print what the REST API
// returns. Embeddings of retrieved events are omitted, as in the API.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "locomem/agent/pipeline.h"

namespace locomem::agent {

/// "CONSTRUCTION_LADDER_DOWN_CLIMBING" for Mode::kConstructionLadderDown.
std::string ModeEnumName(Mode m);
/// "NO_MEM" | "STM_ONLY" | "STM_LTM".
std::string ConditionEnumName(Condition c);

nlohmann::json PerceptionToApiJson(const Perception& p);
nlohmann::json PredictionResultToJson(const PredictionResult& r);

}  // namespace locomem::agent
