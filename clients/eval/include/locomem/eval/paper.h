// The published figures of Ahmadi & Wang (arXiv 2504.15263; gpt-4o, all 226
// events of the full session), as restated in docs/METHOD.md. Shown beside the
// measured figures in reports; never used to compute anything.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace locomem::eval {

struct PaperRow {
  std::string_view condition;  ///< "nomem", "stm", "stm+ltm"
  double precision, recall, f1, brier, ece;
  double f1_clear, f1_vague, f1_safety_critical;
};

inline constexpr std::array<PaperRow, 3> kPaperRows = {{
    {"nomem", 0.81, 0.70, 0.73, 0.244, 0.222, 0.79, 0.69, 0.38},
    {"stm", 0.86, 0.81, 0.81, 0.169, 0.133, 0.84, 0.83, 0.63},
    {"stm+ltm", 0.92, 0.90, 0.90, 0.090, 0.044, 0.94, 0.86, 0.72},
}};

/// Of the 48 events refined in STM+LTM, 39 ended correct (17 under NoMem).
inline constexpr int kPaperRefined = 48;
inline constexpr int kPaperRefinedCorrect = 39;
inline constexpr int kPaperRefinedCorrectNoMem = 17;

inline std::optional<PaperRow> PaperRowFor(std::string_view condition) {
  for (const auto& r : kPaperRows)
    if (r.condition == condition) return r;
  return std::nullopt;
}

/// Display name of a condition: "NoMem", "STMOnly", "STM+LTM".
inline std::string_view ConditionDisplayName(std::string_view condition) {
  if (condition == "nomem") return "NoMem";
  if (condition == "stm") return "STMOnly";
  if (condition == "stm+ltm") return "STM+LTM";
  return condition;
}

}  // namespace locomem::eval
