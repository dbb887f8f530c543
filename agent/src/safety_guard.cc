// The safety guard's checks and replacement choice.
#include "locomem/agent/safety_guard.h"

#include <algorithm>
#include <cmath>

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

SafetyGuard::SafetyGuard(GuardPolicy policy) : policy_(std::move(policy)) {
  for (auto& e : policy_.explanation) {
    if (e.empty()) e = "the configured transition table forbids it";
  }
}

bool SafetyGuard::Allowed(Mode from, Mode to) const {
  if (!Valid(from) || !Valid(to)) return false;
  return policy_.allowed[Idx(from)][Idx(to)];
}

GuardVerdict SafetyGuard::Check(std::optional<Mode> previous, Mode proposed,
                                const std::vector<double>& probabilities) const {
  GuardVerdict v;
  v.previous_mode = previous;
  v.original_mode = proposed;
  v.final_mode = proposed;
  if (!previous || !Valid(*previous) || Allowed(*previous, proposed)) return v;

  const std::size_t from = Idx(*previous);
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
  const bool use_probs = probabilities.size() == static_cast<std::size_t>(kModeCount);
  std::optional<Mode> best;
  for (Mode m : kAllModes) {
    if (!policy_.allowed[from][Idx(m)]) continue;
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
    best = *previous;
    how = "no transition is allowed from it, so the previous mode is kept";
  } else if (use_probs && probabilities[Idx(*best)] > 0.0) {
    how = "the most probable allowed mode (p=" + text::FormatNumber(probabilities[Idx(*best)], 3) + ")";
  } else {
    how = "the safest allowed mode";
  }
  v.final_mode = *best;
  v.reason = std::string(ModeName(proposed)) + " is not allowed after " + std::string(ModeName(*previous)) +
             " (" + policy_.explanation[from] + "); replaced by " + std::string(ModeName(*best)) + ", " + how;
  return v;
}

}  // namespace locomem::agent
