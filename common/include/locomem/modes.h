// The 12 locomotion modes of docs/METHOD.md, their exact display strings and
// abbreviations, and the safety-critical set used by LTM categories.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace locomem {

/// Numbering matches proto/locomem/v1/types.proto (LocomotionMode); 0 is unset.
enum class Mode : int {
  kConstructionLadderDown = 1,
  kConstructionLadderUp = 2,
  kVerticalLadderDown = 3,
  kVerticalLadderUp = 4,
  kLevelGround = 5,
  kLowSpace = 6,
  kSittingDown = 7,
  kStandingUp = 8,
  kStairAscension = 9,
  kStairDescension = 10,
  kSteppingOverBox = 11,
  kSteppingOverPipe = 12,
};

inline constexpr int kModeCount = 12;

/// All modes in enum order; index i holds Mode(i + 1).
inline constexpr std::array<Mode, kModeCount> kAllModes = {
    Mode::kConstructionLadderDown, Mode::kConstructionLadderUp, Mode::kVerticalLadderDown,
    Mode::kVerticalLadderUp,       Mode::kLevelGround,          Mode::kLowSpace,
    Mode::kSittingDown,            Mode::kStandingUp,           Mode::kStairAscension,
    Mode::kStairDescension,        Mode::kSteppingOverBox,      Mode::kSteppingOverPipe,
};

/// 0-based index of a mode (for probability vectors and confusion matrices).
constexpr int ModeIndex(Mode m) { return static_cast<int>(m) - 1; }
constexpr Mode ModeAt(int index) { return kAllModes[static_cast<std::size_t>(index)]; }

/// Exact display string, e.g. "Construction Ladder Down Climbing".
std::string_view ModeName(Mode m);
/// Dataset abbreviation, e.g. "CDwn".
std::string_view ModeAbbreviation(Mode m);
/// Parses the exact display string (case-sensitive, surrounding spaces ignored).
std::optional<Mode> ModeFromName(std::string_view name);
/// Safety-critical modes per docs/METHOD.md: CDwn, VDwn, SDsc, LSN.
bool IsSafetyCritical(Mode m);

}  // namespace locomem
