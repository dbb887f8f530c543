// Deterministic safety guard (beyond the paper): a table of allowed
// transitions between modes. When the model's final mode is not allowed after
// the worker's last mode, the guard substitutes the safest allowed mode.
//
// The default table and the replacement rules are documented in
// docs/SAFETY.md. A table can be loaded from YAML or JSON (LoadGuardPolicy*).
// Thread safety: a SafetyGuard is immutable after construction; Check() may be
// called concurrently.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/modes.h"
#include "locomem/status.h"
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

/// The full policy: the table, plus for each `from` mode an ordered list of
/// preferred replacements (the natural safe continuation, e.g. the same
/// ladder's descent after an ascent) and a human explanation used in verdicts.
struct GuardPolicy {
  TransitionTable allowed{};
  std::array<std::vector<Mode>, kModeCount> preferred;
  std::array<std::string, kModeCount> explanation;
};

/// The default policy of docs/SAFETY.md.
GuardPolicy DefaultGuardPolicy();
/// The fixed safety order used after a from-mode's preferred list is exhausted.
const std::array<Mode, kModeCount>& SafetyOrder();

/// Parses a policy from YAML or JSON text (JSON is valid YAML):
///   transitions:
///     "Construction Ladder Up Climbing":        # or the abbreviation "CUp"
///       allowed: ["Construction Ladder Up Climbing", "CDwn"]
///       prefer: ["CDwn"]                        # optional
///       reason: "a worker ..."                  # optional
///   base: default | permissive                  # optional; unlisted from-modes keep the base's rows
/// Unknown keys and unknown mode names are INVALID_ARGUMENT.
Result<GuardPolicy> ParseGuardPolicy(std::string_view yaml_or_json);
/// Reads a file and parses it (NOT_FOUND when missing).
Result<GuardPolicy> LoadGuardPolicyFile(const std::string& path);

class SafetyGuard {
 public:
  /// The default table (documented in docs/SAFETY.md).
  SafetyGuard();
  /// A bare table: no preferred replacements, generic explanations.
  explicit SafetyGuard(TransitionTable table);
  explicit SafetyGuard(GuardPolicy policy);

  [[nodiscard]] bool Allowed(Mode from, Mode to) const;
  /// `probabilities` (optional, 12 entries) ranks the allowed replacements;
  /// otherwise the from-mode's preferred list, then SafetyOrder(), is used.
  /// With no previous mode everything is allowed.
  [[nodiscard]] GuardVerdict Check(std::optional<Mode> previous, Mode proposed,
                                   const std::vector<double>& probabilities = {}) const;
  [[nodiscard]] const TransitionTable& table() const { return policy_.allowed; }
  [[nodiscard]] const GuardPolicy& policy() const { return policy_; }

 private:
  GuardPolicy policy_;
};

}  // namespace locomem::agent
