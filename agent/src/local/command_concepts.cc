#include "command_concepts.h"

#include <array>

namespace locomem::agent::local {
namespace {

// Indexed by Concept; the names sites use in their phrase files.
constexpr std::array<std::string_view, kConceptCount> kNames = {
    "climb",
    "ascend",
    "descend",
    "walk",
    "move",
    "step",
    "leap",
    "bend",
    "sit",
    "stand",
    "lower",
    "get_down",
    "upright",
    "ladder",
    "vertical_ladder",
    "construction_ladder",
    "stairs",
    "pipe",
    "box",
    "overhead",
    "ground",
    "seat",
    "thing",
    "things",
    "up",
    "down",
    "forward",
    "back",
    "off",
    "over",
    "under",
    "again",
    "future_cue",
    "future_marker",
    "negator",
    "scope_break",
    "destination",
    "determiner",
};

}  // namespace

std::string_view ConceptName(Concept c) {
  const auto i = static_cast<std::size_t>(c);
  return i < kNames.size() ? kNames[i] : std::string_view("?");
}

std::optional<Concept> ConceptFromName(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<Concept>(i);
  }
  return std::nullopt;
}

}  // namespace locomem::agent::local
