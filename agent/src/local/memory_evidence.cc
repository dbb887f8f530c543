#include "memory_evidence.h"

#include <algorithm>
#include <cstdio>

namespace locomem::agent::local {
namespace {

/// Row of the transition prior P(next | last), from how the modes chain
/// physically. Unnormalised; normalised by the caller.
ModeDist TransitionRow(Mode last) {
  ModeDist d{};
  d.fill(0.03);
  switch (last) {
    case Mode::kLevelGround:
      // Commands mark changes of activity: after walking comes almost anything.
      d = {0.02, 0.07, 0.02, 0.07, 0.12, 0.17, 0.07, 0.01, 0.08, 0.07, 0.09, 0.09};
      break;
    case Mode::kConstructionLadderUp:
      // An A-frame ladder leads nowhere: the worker comes back down it.
      d = {0.80, 0.02, 0.01, 0.01, 0.08, 0.02, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
      break;
    case Mode::kVerticalLadderUp:
      // A fixed ladder leads to a landing: down again, or walk on the landing.
      d = {0.01, 0.01, 0.62, 0.02, 0.24, 0.04, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
      break;
    case Mode::kConstructionLadderDown:
    case Mode::kVerticalLadderDown:
      d = {0.01, 0.04, 0.01, 0.04, 0.60, 0.07, 0.04, 0.01, 0.04, 0.04, 0.05, 0.05};
      break;
    case Mode::kLowSpace:
      d = {0.01, 0.02, 0.01, 0.02, 0.62, 0.08, 0.04, 0.04, 0.03, 0.03, 0.05, 0.05};
      break;
    case Mode::kSittingDown:
      d = {0.01, 0.01, 0.01, 0.01, 0.05, 0.03, 0.02, 0.82, 0.01, 0.01, 0.01, 0.01};
      break;
    case Mode::kStandingUp:
      d = {0.01, 0.03, 0.01, 0.03, 0.62, 0.08, 0.03, 0.01, 0.04, 0.04, 0.05, 0.05};
      break;
    case Mode::kStairAscension:
      d = {0.02, 0.04, 0.02, 0.04, 0.50, 0.07, 0.04, 0.01, 0.03, 0.10, 0.06, 0.06};
      break;
    case Mode::kStairDescension:
      d = {0.02, 0.04, 0.02, 0.04, 0.55, 0.07, 0.04, 0.01, 0.06, 0.03, 0.06, 0.06};
      break;
    case Mode::kSteppingOverBox:
    case Mode::kSteppingOverPipe:
      d = {0.01, 0.03, 0.01, 0.03, 0.58, 0.08, 0.03, 0.01, 0.04, 0.04, 0.07, 0.07};
      break;
  }
  return d;
}

}  // namespace

StmEvidence StmPrior(const StmContext& stm) {
  StmEvidence ev;
  ev.probabilities = Uniform();
  if (stm.entries.empty()) return ev;
  ev.available = true;
  const StmEntry& last = stm.entries.front();  // newest first
  ev.last_mode = last.mode;
  ModeDist d = TransitionRow(last.mode);
  ev.reasons.push_back("most recent activity: " + std::string(ModeName(last.mode)));

  // State carried by older entries: which ladder the worker is on, whether
  // they are seated. Walk from newest to oldest; the first ladder/posture
  // event decides.
  for (const StmEntry& e : stm.entries) {
    if (e.mode == Mode::kConstructionLadderDown || e.mode == Mode::kVerticalLadderDown) break;
    if (e.mode == Mode::kConstructionLadderUp || e.mode == Mode::kVerticalLadderUp) {
      ev.on_ladder = e.mode;
      break;
    }
  }
  for (const StmEntry& e : stm.entries) {
    if (e.mode == Mode::kStandingUp) break;
    if (e.mode == Mode::kSittingDown) {
      ev.seated = true;
      break;
    }
  }
  if (ev.on_ladder && *ev.on_ladder != last.mode) {
    // Still up there (e.g. walked on the landing): the way down is that ladder.
    const int down = *ev.on_ladder == Mode::kConstructionLadderUp ? kCDwn : kVDwn;
    d[down] += 0.3;
    ev.reasons.push_back(
        "climbed the " +
        std::string(*ev.on_ladder == Mode::kConstructionLadderUp ? "construction" : "vertical") +
        " ladder earlier and has not come down: its descent is expected");
  } else if (ev.on_ladder) {
    ev.reasons.push_back(
        "at the top of the " +
        std::string(*ev.on_ladder == Mode::kConstructionLadderUp ? "construction" : "vertical") +
        " ladder just climbed: the next ladder move is down the same ladder");
  }
  if (ev.seated && last.mode != Mode::kSittingDown) {
    d[kSU] += 0.4;
    ev.reasons.emplace_back("still seated: standing up is expected");
  }
  if (!ev.seated) {
    // Standing up needs a prior sit (or crouch).
    d[kSU] *= last.mode == Mode::kLowSpace ? 0.8 : 0.4;
  }
  Normalise(d);
  ev.probabilities = d;
  return ev;
}

LtmEvidence LtmVote(const std::vector<LtmHit>& hits, const LtmVoteConfig& cfg) {
  LtmEvidence ev;
  ModeDist votes{};
  votes.fill(0.0);
  for (const LtmHit& h : hits) {
    if (h.similarity < cfg.min_similarity) continue;
    const bool labelled = h.event.confirmed_mode.has_value();
    // Composite already blends similarity, importance, confidence and the
    // stored event's vagueness/discrepancy; emphasise similarity further so
    // that a near-duplicate counts much more than a loosely related event.
    const double sim = std::clamp(h.similarity, 0.0, 1.0);
    double w = std::max(0.0, h.composite) * (0.25 + 0.75 * sim * sim);
    w *= labelled ? cfg.labelled_vote : cfg.unlabelled_vote;
    if (w <= 0.0) continue;
    const Mode m = h.event.effective_mode();
    votes[ModeIndex(m)] += w;
    ev.mass += w;
    ++ev.voters;
    if (labelled) ++ev.labelled_voters;
    char buf[240];
    std::snprintf(buf, sizeof buf, "%s past event '%s' (%s, similarity %.2f, composite %.2f)",
                  labelled ? "labelled" : "unconfirmed", h.event.command.substr(0, 60).c_str(),
                  std::string(ModeAbbreviation(m)).c_str(), h.similarity, h.composite);
    ev.reasons.emplace_back(buf);
  }
  if (ev.mass <= 0.0) {
    ev.probabilities = Uniform();
    return ev;
  }
  // Dirichlet-style smoothing: a single weak vote moves little.
  const double alpha = 0.15;
  for (int i = 0; i < kModeCount; ++i) votes[i] += alpha / kModeCount;
  Normalise(votes);
  ev.probabilities = votes;
  return ev;
}

}  // namespace locomem::agent::local
