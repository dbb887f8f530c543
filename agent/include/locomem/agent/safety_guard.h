// Deterministic safety guard (beyond the paper): a table of allowed
// transitions between modes. When the model's final mode is not allowed after
// the worker's last mode, the guard substitutes the most probable allowed
// mode, or, when even that one is improbable, the conservative mode and asks
// for confirmation. A clear, confident command is kept against an uncertain
// previous mode. Which previous mode counts (only one inside the STM window)
// is the pipeline's business (pipeline.h, step 6).
//
// The default table, the thresholds and the replacement rules are documented
// in docs/SAFETY.md. A table can be loaded from YAML or JSON (LoadGuardPolicy*).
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

/// The worker's last mode as the guard judges against it.
struct PreviousMode {
  Mode mode = Mode::kLevelGround;
  /// That event's final confidence (after its own guard step).
  double confidence = 1.0;
  /// Its capture time, seconds (the pipeline ignores a previous mode older
  /// than its window; the guard itself does not look at time).
  double timestamp = 0.0;
};

/// Judgement thresholds (agent.guard.* keys; defaults in docs/SAFETY.md).
struct GuardThresholds {
  /// A previous event whose final confidence is below this is uncertain. A
  /// conservative answer (needs_confirmation) has a confidence below
  /// `replacement_floor`, so it is always uncertain as a previous mode while
  /// replacement_floor <= uncertain_previous_below (ValidateGuardThresholds).
  double uncertain_previous_below = 0.5;
  /// A clear, confident command: vagueness <= clear_max_vagueness,
  /// discrepancy <= clear_max_discrepancy and confidence >= clear_min_confidence.
  double clear_max_vagueness = 0.35;
  double clear_max_discrepancy = 0.5;
  double clear_min_confidence = 0.8;
  /// When the most probable allowed replacement has a probability below
  /// this, the conservative mode is answered with needs_confirmation.
  double replacement_floor = 0.15;
};

/// Every value in [0, 1] and replacement_floor <= uncertain_previous_below
/// (INVALID_ARGUMENT naming the key otherwise).
Status ValidateGuardThresholds(const GuardThresholds& t);

struct GuardVerdict {
  /// The guard judged a transition (it was on and had a previous mode).
  bool checked = false;
  /// The final mode is not the model's (replaced or conservative).
  bool overridden = false;
  /// The final mode is the conservative mode chosen because no allowed
  /// replacement was probable enough: the exoskeleton should ask the worker.
  bool needs_confirmation = false;
  /// The model's mode is not allowed after the previous mode but was kept:
  /// the previous mode was uncertain and the command clear and confident.
  bool kept = false;
  std::optional<Mode> previous_mode;
  Mode original_mode = Mode::kLevelGround;
  Mode final_mode = Mode::kLevelGround;
  /// Why it replaced or kept the mode; empty when the transition is allowed.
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
  /// `thresholds` must satisfy ValidateGuardThresholds.
  explicit SafetyGuard(GuardPolicy policy, GuardThresholds thresholds = {});

  [[nodiscard]] bool Allowed(Mode from, Mode to) const;
  /// Judges `proposal` (mode, scores, optional 12 mode_probabilities) after
  /// `previous`. With no previous mode, or an allowed transition, nothing
  /// changes. Otherwise, in this order:
  ///  1. previous confidence < uncertain_previous_below and the proposal is a
  ///     clear, confident command: kept (`kept`, reason says why);
  ///  2. with probabilities: the most probable allowed mode; when its
  ///     probability is below replacement_floor, the conservative mode
  ///     (Level-Ground Navigation if allowed, else the first allowed mode of
  ///     the from-mode's preferred list, then SafetyOrder()) with
  ///     needs_confirmation;
  ///  3. without probabilities: the first allowed mode of the preferred list,
  ///     then SafetyOrder().
  [[nodiscard]] GuardVerdict Check(const std::optional<PreviousMode>& previous,
                                   const Perception& proposal) const;
  /// The same for a previous mode taken as certain and a proposal with no
  /// scores: `probabilities` (optional, 12 entries) ranks the replacements.
  [[nodiscard]] GuardVerdict Check(std::optional<Mode> previous, Mode proposed,
                                   const std::vector<double>& probabilities = {}) const;
  [[nodiscard]] const TransitionTable& table() const { return policy_.allowed; }
  [[nodiscard]] const GuardPolicy& policy() const { return policy_; }
  [[nodiscard]] const GuardThresholds& thresholds() const { return thresholds_; }

 private:
  GuardPolicy policy_;
  GuardThresholds thresholds_;
};

}  // namespace locomem::agent
