// ValidatePerception and the JSON (de)serialisation of the perception record.
#include <cmath>
#include <exception>
#include <string>

#include "locomem/agent/perception_backend.h"
#include "locomem/agent/perception_json.h"
#include "text_util.h"

namespace locomem::agent {
namespace {

using nlohmann::json;

Status CheckScore(const char* field, double v) {
  if (!std::isfinite(v)) return InvalidArgument(std::string(field) + " is not a finite number");
  if (v < 0.0 || v > 1.0) {
    return InvalidArgument(std::string(field) + " is " + text::FormatNumber(v, 4) + ", outside [0,1]");
  }
  return Status::Ok();
}

Status CheckText(const char* field, const std::string& s) {
  if (s.size() > kMaxPerceptionFieldBytes) {
    return InvalidArgument(std::string(field) + " is " + std::to_string(s.size()) + " bytes, more than " +
                           std::to_string(kMaxPerceptionFieldBytes));
  }
  if (text::FirstInvalidUtf8(s) != std::string::npos)
    return InvalidArgument(std::string(field) + " is not valid UTF-8");
  return Status::Ok();
}

Result<std::string> GetString(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) return InvalidArgument(std::string("missing field '") + key + "'");
  if (!it->is_string()) return InvalidArgument(std::string("field '") + key + "' must be a string");
  return it->get<std::string>();
}

Result<double> GetNumber(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) return InvalidArgument(std::string("missing field '") + key + "'");
  if (!it->is_number()) return InvalidArgument(std::string("field '") + key + "' must be a number");
  return it->get<double>();
}

Result<Perception> FromJsonUnchecked(const json& j) {
  if (!j.is_object()) return InvalidArgument("perception must be a JSON object");
  Perception p;
  LOCOMEM_ASSIGN_OR_RETURN(std::string mode_name, GetString(j, "locomotion_mode"));
  const auto mode = ModeFromName(mode_name);
  if (!mode) {
    std::string shown = mode_name.substr(0, 80);
    if (text::FirstInvalidUtf8(shown) != std::string::npos) shown = "<invalid UTF-8>";
    return InvalidArgument("locomotion_mode '" + shown + "' is not one of the 12 modes");
  }
  p.mode = *mode;
  LOCOMEM_ASSIGN_OR_RETURN(p.chain_of_thought, GetString(j, "chain_of_thought"));
  LOCOMEM_ASSIGN_OR_RETURN(p.scores.confidence, GetNumber(j, "confidence"));
  LOCOMEM_ASSIGN_OR_RETURN(p.scores.vagueness, GetNumber(j, "vagueness"));
  LOCOMEM_ASSIGN_OR_RETURN(p.scores.discrepancy, GetNumber(j, "discrepancy"));
  LOCOMEM_ASSIGN_OR_RETURN(p.scores.importance, GetNumber(j, "importance"));
  LOCOMEM_ASSIGN_OR_RETURN(p.environment, GetString(j, "environment"));
  LOCOMEM_ASSIGN_OR_RETURN(p.primary_object, GetString(j, "primary_object"));
  LOCOMEM_ASSIGN_OR_RETURN(p.spatial_relationship, GetString(j, "spatial_relationship"));
  LOCOMEM_ASSIGN_OR_RETURN(p.short_summary, GetString(j, "short_summary"));
  const auto sec = j.find("secondary_objects");
  if (sec == j.end()) return InvalidArgument("missing field 'secondary_objects'");
  if (!sec->is_array()) return InvalidArgument("field 'secondary_objects' must be an array of strings");
  if (sec->size() > kMaxSecondaryObjects) {
    return InvalidArgument("secondary_objects has " + std::to_string(sec->size()) + " entries, more than " +
                           std::to_string(kMaxSecondaryObjects));
  }
  for (const json& o : *sec) {
    if (!o.is_string()) return InvalidArgument("field 'secondary_objects' must be an array of strings");
    p.secondary_objects.push_back(o.get<std::string>());
  }
  if (const auto mp = j.find("mode_probabilities"); mp != j.end() && !mp->is_null()) {
    if (!mp->is_array()) return InvalidArgument("field 'mode_probabilities' must be an array of 12 numbers");
    for (const json& v : *mp) {
      if (!v.is_number()) return InvalidArgument("field 'mode_probabilities' must be an array of 12 numbers");
      p.mode_probabilities.push_back(v.get<double>());
    }
  }
  LOCOMEM_RETURN_IF_ERROR(ValidatePerception(p));
  return p;
}

}  // namespace

Status ValidatePerception(const Perception& p) {
  const int idx = ModeIndex(p.mode);
  if (idx < 0 || idx >= kModeCount) {
    return InvalidArgument("locomotion_mode " + std::to_string(static_cast<int>(p.mode)) +
                           " is not one of the 12 modes");
  }
  LOCOMEM_RETURN_IF_ERROR(CheckScore("confidence", p.scores.confidence));
  LOCOMEM_RETURN_IF_ERROR(CheckScore("vagueness", p.scores.vagueness));
  LOCOMEM_RETURN_IF_ERROR(CheckScore("discrepancy", p.scores.discrepancy));
  LOCOMEM_RETURN_IF_ERROR(CheckScore("importance", p.scores.importance));
  LOCOMEM_RETURN_IF_ERROR(CheckText("chain_of_thought", p.chain_of_thought));
  LOCOMEM_RETURN_IF_ERROR(CheckText("environment", p.environment));
  LOCOMEM_RETURN_IF_ERROR(CheckText("primary_object", p.primary_object));
  LOCOMEM_RETURN_IF_ERROR(CheckText("spatial_relationship", p.spatial_relationship));
  LOCOMEM_RETURN_IF_ERROR(CheckText("short_summary", p.short_summary));
  if (p.secondary_objects.size() > kMaxSecondaryObjects) {
    return InvalidArgument("secondary_objects has " + std::to_string(p.secondary_objects.size()) +
                           " entries, more than " + std::to_string(kMaxSecondaryObjects));
  }
  for (const std::string& o : p.secondary_objects) LOCOMEM_RETURN_IF_ERROR(CheckText("secondary_objects", o));
  if (!p.mode_probabilities.empty()) {
    if (p.mode_probabilities.size() != static_cast<std::size_t>(kModeCount)) {
      return InvalidArgument("mode_probabilities has " + std::to_string(p.mode_probabilities.size()) +
                             " entries, expected " + std::to_string(kModeCount));
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < p.mode_probabilities.size(); ++i) {
      const double v = p.mode_probabilities[i];
      if (!std::isfinite(v) || v < 0.0 || v > 1.0) {
        return InvalidArgument("mode_probabilities[" + std::to_string(i) + "] is outside [0,1]");
      }
      sum += v;
    }
    if (std::abs(sum - 1.0) > 1e-3) {
      return InvalidArgument("mode_probabilities sum to " + text::FormatNumber(sum, 4) + ", expected 1");
    }
  }
  return Status::Ok();
}

Result<Perception> PerceptionFromJson(const json& j) {
  try {
    return FromJsonUnchecked(j);
  } catch (const std::exception& e) {
    return InvalidArgument(std::string("perception JSON is malformed: ") + e.what());
  }
}

Result<Perception> ParsePerceptionJson(std::string_view textv) {
  try {
    const json j = json::parse(textv.begin(), textv.end(), nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return InvalidArgument("perception is not valid JSON");
    return FromJsonUnchecked(j);
  } catch (const std::exception& e) {
    return InvalidArgument(std::string("perception JSON is malformed: ") + e.what());
  }
}

json PerceptionToJson(const Perception& p) {
  json j = json::object();
  j["chain_of_thought"] = p.chain_of_thought;
  j["locomotion_mode"] = std::string(ModeName(p.mode));
  j["confidence"] = p.scores.confidence;
  j["vagueness"] = p.scores.vagueness;
  j["discrepancy"] = p.scores.discrepancy;
  j["importance"] = p.scores.importance;
  j["environment"] = p.environment;
  j["primary_object"] = p.primary_object;
  j["secondary_objects"] = p.secondary_objects;
  j["spatial_relationship"] = p.spatial_relationship;
  j["short_summary"] = p.short_summary;
  if (!p.mode_probabilities.empty()) j["mode_probabilities"] = p.mode_probabilities;
  return j;
}

std::string SerializePerception(const Perception& p) {
  return PerceptionToJson(p).dump(-1, ' ', false, json::error_handler_t::replace);
}

json PerceptionJsonSchema() {
  json modes = json::array();
  for (Mode m : kAllModes) modes.push_back(std::string(ModeName(m)));
  auto str = [](const char* desc) { return json{{"type", "string"}, {"description", desc}}; };
  auto score = [](const char* desc) { return json{{"type", "number"}, {"description", desc}}; };
  json props = {
      {"chain_of_thought",
       str("Step-by-step reasoning: frame analysis, command interpretation, discrepancy, transition safety")},
      {"locomotion_mode",
       {{"type", "string"}, {"enum", modes}, {"description", "Exactly one of the 12 modes"}}},
      {"confidence", score("Confidence in locomotion_mode, 0 to 1")},
      {"vagueness", score("How vague the command is, 0 (precise) to 1 (vague)")},
      {"discrepancy", score("Disagreement between command and frames, 0 to 1")},
      {"importance", score("Safety criticality of this event, 0 to 1")},
      {"environment", str("e.g. indoor, industrial, construction")},
      {"primary_object", str("The main object the worker interacts with")},
      {"secondary_objects", {{"type", "array"}, {"items", {{"type", "string"}}}}},
      {"spatial_relationship", str("Where the worker is relative to the primary object")},
      {"short_summary", str("One sentence: the command and the key visual details")},
  };
  json required = json::array();
  for (const auto& [k, v] : props.items()) required.push_back(k);
  return json{
      {"type", "object"}, {"properties", props}, {"required", required}, {"additionalProperties", false}};
}

}  // namespace locomem::agent
