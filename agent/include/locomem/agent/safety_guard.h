// Deterministic safety guard (beyond the paper): a table of allowed
// transitions between modes. When the model's final mode is not allowed after
// the worker's last mode, the guard substitutes the safest allowed mode.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "locomem/modes.h"
#include "locomem/types.h"

namespace locomem::agent {

struct GuardVerdict {
  bool overridden = false;
  std::optional<Mode> previous_mode;
  Mode original_mode = Mode::kLevelGround;
  Mode final_mode = Mode::kLevelGround;
  std::string reason;
};

/// allowed[from][to]; indices are ModeIndex().
using TransitionTable = std::array<std::array<bool, kModeCount>, kModeCount>;

class SafetyGuard {
 public:
  /// The default table (documented in docs/SAFETY.md).
  SafetyGuard();
  explicit SafetyGuard(TransitionTable table);

  [[nodiscard]] bool Allowed(Mode from, Mode to) const;
  /// `probabilities` (optional, 12 entries) ranks the allowed replacements;
  /// otherwise a fixed safety order is used.
  [[nodiscard]] GuardVerdict Check(std::optional<Mode> previous, Mode proposed,
                                   const std::vector<double>& probabilities = {}) const;
  [[nodiscard]] const TransitionTable& table() const { return table_; }

 private:
  TransitionTable table_;
};

}  // namespace locomem::agent
