// The safety guard's checks and replacement choice.
#include "locomem/agent/safety_guard.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "text_util.h"

namespace locomem::agent {
namespace {

std::size_t Idx(Mode m) {
  return static_cast<std::size_t>(ModeIndex(m));
}
bool Valid(Mode m) {
  return ModeIndex(m) >= 0 && ModeIndex(m) < kModeCount;
}

}  // namespace

const std::array<Mode, kModeCount>& SafetyOrder() {
  // Level-ground gait is the most conservative assistance profile; modes that
  // keep the worker low and slow come next; the ladder modes and sitting down,
  // which commit the exoskeleton to large joint excursions, come last.
  static constexpr std::array<Mode, kModeCount> kOrder = {
      Mode::kLevelGround,        Mode::kLowSpace,
      Mode::kSteppingOverBox,    Mode::kSteppingOverPipe,
      Mode::kStandingUp,         Mode::kStairAscension,
      Mode::kStairDescension,    Mode::kConstructionLadderDown,
      Mode::kVerticalLadderDown, Mode::kConstructionLadderUp,
      Mode::kVerticalLadderUp,   Mode::kSittingDown,
  };
  return kOrder;
}

GuardPolicy DefaultGuardPolicy() {
  GuardPolicy p;
  auto set_row = [&p](Mode from, std::vector<Mode> allowed, std::vector<Mode> prefer, std::string why) {
    auto& row = p.allowed[Idx(from)];
    row.fill(false);
    for (Mode m : allowed) row[Idx(m)] = true;
    p.preferred[Idx(from)] = std::move(prefer);
    p.explanation[Idx(from)] = std::move(why);
  };
  const std::vector<Mode> ground = {Mode::kLevelGround,
                                    Mode::kLowSpace,
                                    Mode::kSittingDown,
                                    Mode::kStairAscension,
                                    Mode::kStairDescension,
                                    Mode::kSteppingOverBox,
                                    Mode::kSteppingOverPipe,
                                    Mode::kConstructionLadderUp,
                                    Mode::kConstructionLadderDown,
                                    Mode::kVerticalLadderUp,
                                    Mode::kVerticalLadderDown};
  const std::string ground_why = "standing up is only possible after sitting down";
  for (Mode from : {Mode::kLevelGround, Mode::kLowSpace, Mode::kStairAscension, Mode::kStairDescension,
                    Mode::kSteppingOverBox, Mode::kSteppingOverPipe, Mode::kStandingUp}) {
    set_row(from, ground, {from == Mode::kStandingUp ? Mode::kLevelGround : from, Mode::kLevelGround},
            ground_why);
  }
  set_row(Mode::kConstructionLadderUp, {Mode::kConstructionLadderUp, Mode::kConstructionLadderDown},
          {Mode::kConstructionLadderDown, Mode::kConstructionLadderUp},
          "a worker climbing a construction ladder can only keep climbing or climb down the same ladder");
  set_row(
      Mode::kVerticalLadderUp, {Mode::kVerticalLadderUp, Mode::kVerticalLadderDown, Mode::kLevelGround},
      {Mode::kVerticalLadderDown, Mode::kVerticalLadderUp, Mode::kLevelGround},
      "a worker climbing a vertical ladder can only keep climbing, climb down the same ladder, or step onto "
      "the platform at its top");
  set_row(Mode::kConstructionLadderDown,
          {Mode::kConstructionLadderDown, Mode::kConstructionLadderUp, Mode::kLevelGround, Mode::kLowSpace,
           Mode::kSteppingOverBox, Mode::kSteppingOverPipe},
          {Mode::kLevelGround, Mode::kConstructionLadderDown},
          "after climbing down a construction ladder the worker is at its foot: no stairs, sitting down, "
          "standing "
          "up or another ladder directly");
  set_row(Mode::kVerticalLadderDown,
          {Mode::kVerticalLadderDown, Mode::kVerticalLadderUp, Mode::kLevelGround, Mode::kLowSpace,
           Mode::kSteppingOverBox, Mode::kSteppingOverPipe},
          {Mode::kLevelGround, Mode::kVerticalLadderDown},
          "after climbing down a vertical ladder the worker is at its foot: no stairs, sitting down, "
          "standing up or "
          "another ladder directly");
  set_row(Mode::kSittingDown, {Mode::kSittingDown, Mode::kStandingUp},
          {Mode::kStandingUp, Mode::kSittingDown},
          "a seated worker must stand up before doing anything else");
  return p;
}

SafetyGuard::SafetyGuard() : policy_(DefaultGuardPolicy()) {}

SafetyGuard::SafetyGuard(TransitionTable table) {
  policy_.allowed = table;
  for (auto& e : policy_.explanation) e = "the configured transition table forbids it";
}

SafetyGuard::SafetyGuard(GuardPolicy policy, GuardThresholds thresholds)
    : policy_(std::move(policy)), thresholds_(thresholds) {
  for (auto& e : policy_.explanation) {
    if (e.empty()) e = "the configured transition table forbids it";
  }
}

Status ValidateGuardThresholds(const GuardThresholds& t) {
  const std::pair<const char*, double> values[] = {
      {"uncertain_previous_below", t.uncertain_previous_below},
      {"clear_max_vagueness", t.clear_max_vagueness},
      {"clear_max_discrepancy", t.clear_max_discrepancy},
      {"clear_min_confidence", t.clear_min_confidence},
      {"replacement_floor", t.replacement_floor},
  };
  for (const auto& [key, v] : values) {
    if (!(v >= 0.0 && v <= 1.0))
      return InvalidArgument(std::string(key) + " must be in [0, 1], got " + text::FormatNumber(v, 3));
  }
  if (t.replacement_floor > t.uncertain_previous_below) {
    return InvalidArgument("replacement_floor (" + text::FormatNumber(t.replacement_floor, 3) +
                           ") must not exceed uncertain_previous_below (" +
                           text::FormatNumber(t.uncertain_previous_below, 3) +
                           "): a conservative answer must count as an uncertain previous mode");
  }
  return Status::Ok();
}

bool SafetyGuard::Allowed(Mode from, Mode to) const {
  if (!Valid(from) || !Valid(to)) return false;
  return policy_.allowed[Idx(from)][Idx(to)];
}

GuardVerdict SafetyGuard::Check(std::optional<Mode> previous, Mode proposed,
                                const std::vector<double>& probabilities) const {
  std::optional<PreviousMode> prev;
  if (previous) prev = PreviousMode{*previous, 1.0, 0.0};
  Perception proposal;
  proposal.mode = proposed;
  proposal.mode_probabilities = probabilities;
  return Check(prev, proposal);
}

GuardVerdict SafetyGuard::Check(const std::optional<PreviousMode>& previous,
                                const Perception& proposal) const {
  const Mode proposed = proposal.mode;
  GuardVerdict v;
  if (previous) v.previous_mode = previous->mode;
  v.original_mode = proposed;
  v.final_mode = proposed;
  v.checked = previous.has_value() && Valid(previous->mode);
  if (!previous || !Valid(previous->mode) || Allowed(previous->mode, proposed)) return v;

  const Mode prev = previous->mode;
  const std::size_t from = Idx(prev);
  const std::string forbidden = std::string(ModeName(proposed)) + " is not allowed after " +
                                std::string(ModeName(prev)) + " (" + policy_.explanation[from] + ")";
  const Scores& s = proposal.scores;
  const GuardThresholds& t = thresholds_;
  if (previous->confidence < t.uncertain_previous_below && s.vagueness <= t.clear_max_vagueness &&
      s.discrepancy <= t.clear_max_discrepancy && s.confidence >= t.clear_min_confidence) {
    v.kept = true;
    v.reason = forbidden + "; kept: the previous mode was uncertain (confidence " +
               text::FormatNumber(previous->confidence, 3) + " < " +
               text::FormatNumber(t.uncertain_previous_below, 3) +
               ") and the command is clear and confident (vagueness " + text::FormatNumber(s.vagueness, 3) +
               ", discrepancy " + text::FormatNumber(s.discrepancy, 3) + ", confidence " +
               text::FormatNumber(s.confidence, 3) + ")";
    return v;
  }

  // Rank of every mode in the tie-break order: preferred list, then SafetyOrder().
  std::array<int, kModeCount> rank{};
  rank.fill(1000);
  int next = 0;
  for (Mode m : policy_.preferred[from]) {
    if (Valid(m) && rank[Idx(m)] == 1000) rank[Idx(m)] = next++;
  }
  for (Mode m : SafetyOrder()) {
    if (rank[Idx(m)] == 1000) rank[Idx(m)] = next++;
  }
  const std::vector<double>& probabilities = proposal.mode_probabilities;
  const bool use_probs = probabilities.size() == static_cast<std::size_t>(kModeCount);
  // best: most probable allowed mode (ties and no probabilities: by rank);
  // safest: first allowed mode by rank.
  std::optional<Mode> best, safest;
  for (Mode m : kAllModes) {
    if (!policy_.allowed[from][Idx(m)]) continue;
    if (!safest || rank[Idx(m)] < rank[Idx(*safest)]) safest = m;
    if (!best) {
      best = m;
      continue;
    }
    const double pm = use_probs ? probabilities[Idx(m)] : 0.0;
    const double pb = use_probs ? probabilities[Idx(*best)] : 0.0;
    if (pm > pb + 1e-12 || (std::abs(pm - pb) <= 1e-12 && rank[Idx(m)] < rank[Idx(*best)])) best = m;
  }
  v.overridden = true;
  std::string how;
  if (!best) {
    // A configured row that allows nothing: stay in the previous mode.
    best = prev;
    how = "no transition is allowed from it, so the previous mode is kept";
  } else if (use_probs && probabilities[Idx(*best)] < t.replacement_floor) {
    // No allowed mode is probable: answering the "best" of them would assist a
    // movement the evidence barely supports. The conservative profile is
    // answered instead, and the worker is asked to confirm.
    const Mode conservative = Allowed(prev, Mode::kLevelGround) ? Mode::kLevelGround : *safest;
    how = "the most probable allowed mode, " + std::string(ModeName(*best)) +
          ", is improbable (p=" + text::FormatNumber(probabilities[Idx(*best)], 3) + " < " +
          text::FormatNumber(t.replacement_floor, 3) +
          "), so the conservative mode (p=" + text::FormatNumber(probabilities[Idx(conservative)], 3) +
          "); needs confirmation";
    best = conservative;
    v.needs_confirmation = true;
  } else if (use_probs && probabilities[Idx(*best)] > 0.0) {
    how = "the most probable allowed mode (p=" + text::FormatNumber(probabilities[Idx(*best)], 3) + ")";
  } else {
    how = "the safest allowed mode";
  }
  v.final_mode = *best;
  v.reason = forbidden + "; replaced by " + std::string(ModeName(*best)) + ", " + how;
  return v;
}

}  // namespace locomem::agent
