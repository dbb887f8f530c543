#include "locomem/modes.h"

#include <string>

#include "locomem/text.h"

namespace locomem {
namespace {

using locomem::text::Trim;

struct ModeInfo {
  std::string_view name;
  std::string_view abbreviation;
};

constexpr std::array<ModeInfo, kModeCount> kInfo = {{
    {"Construction Ladder Down Climbing", "CDwn"},
    {"Construction Ladder Up Climbing", "CUp"},
    {"Vertical Ladder Down Climbing", "VDwn"},
    {"Vertical Ladder Up Climbing", "VUp"},
    {"Level-Ground Navigation", "LGN"},
    {"Low Space Navigation", "LSN"},
    {"Sitting Down", "SD"},
    {"Standing Up", "SU"},
    {"Stair Ascension", "SAsc"},
    {"Stair Descension", "SDsc"},
    {"Stepping over Box", "SoB"},
    {"Stepping over Pipe", "SoP"},
}};

}  // namespace

std::string_view ModeName(Mode m) {
  const int i = ModeIndex(m);
  return (i >= 0 && i < kModeCount) ? kInfo[static_cast<std::size_t>(i)].name : std::string_view("Unknown");
}

std::string_view ModeAbbreviation(Mode m) {
  const int i = ModeIndex(m);
  return (i >= 0 && i < kModeCount) ? kInfo[static_cast<std::size_t>(i)].abbreviation : std::string_view("?");
}

std::optional<Mode> ModeFromName(std::string_view name) {
  name = Trim(name);
  for (int i = 0; i < kModeCount; ++i) {
    if (kInfo[static_cast<std::size_t>(i)].name == name) return ModeAt(i);
  }
  return std::nullopt;
}

bool IsSafetyCritical(Mode m) {
  return m == Mode::kConstructionLadderDown || m == Mode::kVerticalLadderDown ||
         m == Mode::kStairDescension || m == Mode::kLowSpace;
}

}  // namespace locomem
