// Internal: evidence from memory.
//   - STM: a transition prior from the worker's recent modes (physical
//     continuity: after climbing up a ladder the next ladder event is its
//     descent, the ladder type persists, after sitting down comes standing up).
//   - LTM: a vote of the retrieved similar events, weighted by their
//     composite score, confirmed (labelled) events counting more.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "locomem/types.h"
#include "mode_dist.h"

namespace locomem::agent::local {

struct StmEvidence {
  ModeDist probabilities{};  ///< uniform when there is no STM
  bool available = false;
  std::optional<Mode> last_mode;
  /// Ladder climbed up and not yet down within the window (type persists).
  std::optional<Mode> on_ladder;
  bool seated = false;  ///< sat down and not yet stood up
  std::vector<std::string> reasons;
};

StmEvidence StmPrior(const StmContext& stm);

struct LtmEvidence {
  ModeDist probabilities{};  ///< uniform when nothing voted
  double mass = 0.0;         ///< total vote weight (0 = no usable memory)
  int voters = 0;
  int labelled_voters = 0;
  std::vector<std::string> reasons;
  /// Place memory: the modes of past events whose frames look like these
  /// (image similarity only, whatever was said). Visual evidence learned
  /// from the site: it joins the frames' side of the fusion.
  ModeDist place_probabilities{};
  double place_mass = 0.0;
  int place_voters = 0;
  std::vector<std::string> place_reasons;
};

struct LtmVoteConfig {
  double labelled_vote = 1.0;
  double unlabelled_vote = 0.4;
  double min_similarity = 0.0;
  double text_floor = 0.55;   ///< text similarity carrying no information
  double image_floor = 0.65;  ///< image similarity carrying no information
  double discrepancy = 0.0;   ///< current event's discrepancy (text vs image blend)
};

LtmEvidence LtmVote(const std::vector<LtmHit>& hits, const LtmVoteConfig& cfg);

}  // namespace locomem::agent::local
