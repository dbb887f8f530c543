#include "memory_evidence.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace locomem::agent::local {
namespace {

/// Row of the transition prior P(next | last), from how the modes chain
/// physically. Unnormalised; normalised by the caller.
ModeDist TransitionRow(Mode last, const LocalRules& rules) {
  // Only physical constraints are strong; otherwise the row is close to flat
  // with a mild preference for resuming level walking (the command, not the
  // habit, should decide what comes next).
  ModeDist d{};
  d.fill(0.07);
  d[kLGN] = 0.16;
  if (rules.after_level_walk && last == Mode::kLevelGround) {
    d[kLGN] = 0.10;              // a new command usually marks a change of activity
    d[kCDwn] = d[kVDwn] = 0.04;  // descending a ladder needs being on one
  } else if (rules.after_ladder_up && last == Mode::kConstructionLadderUp) {
    // An A-frame ladder leads nowhere: the worker comes back down it.
    d.fill(0.01);
    d[kCDwn] = 0.80;
    d[kLGN] = 0.06;
    d[kCUp] = 0.03;
  } else if (rules.after_ladder_up && last == Mode::kVerticalLadderUp) {
    // A fixed ladder leads to a landing: down again, or walk on the landing.
    d.fill(0.01);
    d[kVDwn] = 0.60;
    d[kLGN] = 0.26;
    d[kLSN] = 0.03;
  }
  return d;
}

}  // namespace

StmEvidence StmPrior(const StmContext& stm, const LocalRules& rules) {
  StmEvidence ev;
  ev.probabilities = Uniform();
  if (stm.entries.empty()) return ev;
  ev.available = true;
  const StmEntry& last = stm.entries.front();  // newest first
  ev.last_mode = last.mode;
  ModeDist d = TransitionRow(last.mode, rules);
  ev.reasons.push_back("most recent activity: " + std::string(ModeName(last.mode)));
  if (rules.after_ladder_up &&
      (last.mode == Mode::kConstructionLadderUp || last.mode == Mode::kVerticalLadderUp)) {
    ev.reasons.push_back("at the top of the " +
                         std::string(last.mode == Mode::kConstructionLadderUp ? "construction" : "vertical") +
                         " ladder just climbed: the next ladder move is down the same ladder");
  }
  Normalise(d);
  ev.probabilities = d;
  return ev;
}

double MemoryTrust::Of(const LtmEvent& e) const {
  if (e.confirmed_mode) return labelled;
  switch (e.label_source) {
    case LabelSource::kSelfLabelled:
      return self_labelled;
    case LabelSource::kGuardOverride:
      return 0.0;
    case LabelSource::kPrediction:
      break;
  }
  return prediction;
}

namespace {

/// Dirichlet-style smoothing: a single weak vote moves little.
ModeDist Smooth(ModeDist d, double mass) {
  constexpr double kAlpha = 0.15;
  if (mass <= 0.0) return Uniform();
  for (int i = 0; i < kModeCount; ++i) d[i] += kAlpha / kModeCount;
  Normalise(d);
  return d;
}

const char* SourceName(const LtmEvent& e) {
  if (e.confirmed_mode) return "labelled";
  return e.label_source == LabelSource::kSelfLabelled ? "self-labelled" : "unconfirmed";
}

std::string CountWord(int n) {
  static constexpr std::array<const char*, 11> kWords = {"no",  "one",   "two",   "three", "four", "five",
                                                         "six", "seven", "eight", "nine",  "ten"};
  return n >= 0 && n < static_cast<int>(kWords.size()) ? kWords[static_cast<std::size_t>(n)]
                                                       : std::to_string(n);
}

}  // namespace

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
    // Similarities of the default embedders have a floor (unrelated commands
    // share "I'm ..."; scenes of one site share a layout), so only the part
    // above it is informative. Blend like retrieval does: by the current
    // event's discrepancy d.
    const double t_info =
        std::pow(std::clamp((h.text_similarity - cfg.text_floor) / (1.0 - cfg.text_floor), 0.0, 1.0), 2.0);
    const double i_info =
        std::pow(std::clamp((h.image_similarity - cfg.image_floor) / (1.0 - cfg.image_floor), 0.0, 1.0), 2.0);
    const double info = (1.0 - cfg.discrepancy) * t_info + cfg.discrepancy * i_info;
    const double w = info * (0.5 + std::max(0.0, h.composite)) * cfg.trust.Of(h.event);
    if (w <= 0.0) continue;
    const Mode m = h.event.effective_mode();
    votes[ModeIndex(m)] += w;
    ev.mass += w;
    ++ev.voters;
    if (labelled) ++ev.labelled_voters;
    char buf[240];
    std::snprintf(buf, sizeof buf, "%s past event '%s' (%s, similarity %.2f, composite %.2f)",
                  SourceName(h.event), h.event.command.substr(0, 60).c_str(),
                  std::string(ModeAbbreviation(m)).c_str(), h.similarity, h.composite);
    ev.reasons.emplace_back(buf);
  }
  ev.probabilities = Smooth(votes, ev.mass);
  return ev;
}

PlaceEvidence PlaceVote(const std::vector<LtmHit>& hits, const PlaceVoteConfig& cfg) {
  PlaceEvidence ev;
  ev.probabilities = Uniform();
  if (hits.empty() || cfg.span <= 0.0 || cfg.kernel <= 0.0) return ev;
  double best = -1.0;
  // The best match the place memory trusts at all (a guard override is no
  // evidence of what happens here).
  for (const LtmHit& h : hits) {
    if (cfg.trust.Of(h.event) > 0.0) best = std::max(best, h.image_similarity);
  }
  if (best <= cfg.floor) return ev;
  ev.strength = std::clamp((best - cfg.floor) / cfg.span, 0.0, cfg.max_strength);
  ModeDist votes{};
  votes.fill(0.0);
  std::array<int, kModeCount> count{};
  for (const LtmHit& h : hits) {
    if (static_cast<int>(ev.voters.size()) >= cfg.max_voters) break;
    if (h.image_similarity <= cfg.floor) continue;
    // Neighbours vote by how close they come to the best match: the nearest
    // views of the same spot decide, a loosely similar scene adds little.
    const double w = cfg.trust.Of(h.event) * std::exp(-(best - h.image_similarity) / cfg.kernel);
    if (w <= 1e-6) continue;
    const Mode m = h.event.effective_mode();
    votes[ModeIndex(m)] += w;
    ev.mass += w;
    ++count[static_cast<std::size_t>(ModeIndex(m))];
    ev.voters.push_back({m, h.image_similarity, w, SourceName(h.event), h.event.command.substr(0, 60)});
  }
  if (ev.mass <= 0.0) {
    ev.strength = 0.0;
    return ev;
  }
  ev.probabilities = Smooth(votes, ev.mass);
  const int top = ArgMax(votes);
  const int n = count[static_cast<std::size_t>(top)];
  ev.headline = CountWord(n) + (n == 1 ? " earlier event" : " earlier events") + " at " +
                (ev.strength >= 1.0 ? "this spot" : "a place that looks like this") +
                (n == 1 ? " was " : " were ") + std::string(ModeName(ModeAt(top)));
  return ev;
}

MemoryTrust MemoryTrustOf(const LocalBackendConfig& cfg) {
  MemoryTrust t;
  t.labelled = cfg.ltm_labelled_vote;
  t.self_labelled = cfg.ltm_self_labelled_vote;
  t.prediction = cfg.ltm_unlabelled_vote;
  return t;
}

PlaceVoteConfig PlaceVoteConfigOf(const LocalBackendConfig& cfg) {
  PlaceVoteConfig c;
  c.trust = MemoryTrustOf(cfg);
  c.floor = cfg.place_floor;
  c.span = cfg.place_span;
  c.kernel = cfg.place_kernel;
  c.max_voters = cfg.place_voters;
  return c;
}

LtmVoteConfig LtmVoteConfigOf(const LocalBackendConfig& cfg, double discrepancy) {
  LtmVoteConfig v;
  v.trust = MemoryTrustOf(cfg);
  v.min_similarity = cfg.ltm_min_similarity;
  v.text_floor = cfg.ltm_text_floor;
  v.image_floor = cfg.ltm_image_floor;
  v.discrepancy = discrepancy;
  return v;
}

}  // namespace locomem::agent::local
