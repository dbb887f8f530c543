// JSON form of the perception record (the LLM's reply format, and what the
// CLI and tools print), and the strict JSON schema sent to LLM servers.
//
// Wire format (flat, snake_case, the keys of the paper's reference code):
//   {"chain_of_thought": str, "locomotion_mode": one of the 12 exact strings,
//    "confidence": num, "vagueness": num, "discrepancy": num, "importance": num,
//    "environment": str, "primary_object": str, "secondary_objects": [str],
//    "spatial_relationship": str, "short_summary": str,
//    "mode_probabilities": [12 nums]  (optional; omitted when empty)}
//
// The parser is total: it never throws and never crashes on any input (it is
// a fuzz target); every rejection is INVALID_ARGUMENT naming the field.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "locomem/status.h"
#include "locomem/types.h"

namespace locomem::agent {

/// Largest accepted string field (bytes) and secondary_objects entry count.
inline constexpr std::size_t kMaxPerceptionFieldBytes = 16 * 1024;
inline constexpr std::size_t kMaxSecondaryObjects = 32;

/// Parses JSON text into a validated Perception (ValidatePerception applied).
/// Unknown keys are ignored; every documented key except mode_probabilities
/// is required.
Result<Perception> ParsePerceptionJson(std::string_view text);
/// Same for an already-parsed JSON value.
Result<Perception> PerceptionFromJson(const nlohmann::json& j);

/// The wire format above (mode_probabilities only when present).
nlohmann::json PerceptionToJson(const Perception& p);
/// PerceptionToJson(p).dump() with invalid UTF-8 replaced (never throws).
std::string SerializePerception(const Perception& p);

/// JSON schema of the wire format for `response_format: json_schema` with
/// strict=true: additionalProperties false, every property required,
/// locomotion_mode an enum of the 12 strings. mode_probabilities is not part
/// of it (LLMs name one mode).
nlohmann::json PerceptionJsonSchema();

}  // namespace locomem::agent
