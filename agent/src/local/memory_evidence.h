// Internal: evidence from memory.
//   - STM: a transition prior from the worker's most recent mode (physical
//     continuity: after climbing up a ladder comes its descent; after walking
//     a ladder descent is unlikely).
//   - LTM: a vote of the retrieved similar events, weighted by their
//     composite score, confirmed (labelled) events counting more.
//   - Place memory: a vote of the remembered events whose frames look most
//     like these (place recall, every STM+LTM event), whatever was said
//     there: visual evidence learned from the site.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "locomem/agent/local/local_backend_config.h"
#include "locomem/types.h"
#include "mode_dist.h"

namespace locomem::agent::local {

struct StmEvidence {
  ModeDist probabilities{};  ///< uniform when there is no STM
  bool available = false;
  std::optional<Mode> last_mode;
  std::vector<std::string> reasons;
};

/// `rules` switches transition rules off (ablation); the default has them all on.
StmEvidence StmPrior(const StmContext& stm, const LocalRules& rules = {});

struct LtmEvidence {
  ModeDist probabilities{};  ///< uniform when nothing voted
  double mass = 0.0;         ///< total vote weight (0 = no usable memory)
  int voters = 0;
  int labelled_voters = 0;
  std::vector<std::string> reasons;
};

/// How much memory trusts a stored event's mode, by where it came from.
struct MemoryTrust {
  double labelled = 1.0;       ///< confirmed mode (calibration, feedback)
  double self_labelled = 0.6;  ///< own answer to a clear, consistent command
  double prediction = 0.4;     ///< any other own answer
  /// A guard override is never trusted (0): it is what was assisted, not
  /// what the worker did.
  [[nodiscard]] double Of(const LtmEvent& e) const;
};

struct LtmVoteConfig {
  MemoryTrust trust;
  double min_similarity = 0.0;
  double text_floor = 0.55;   ///< text similarity carrying no information
  double image_floor = 0.65;  ///< image similarity carrying no information
  double discrepancy = 0.0;   ///< current event's discrepancy (text vs image blend)
};

LtmEvidence LtmVote(const std::vector<LtmHit>& hits, const LtmVoteConfig& cfg);

/// One remembered event that voted in the place memory.
struct PlaceVoter {
  Mode mode = Mode::kLevelGround;
  double similarity = 0.0;  ///< set similarity of the frames
  double weight = 0.0;      ///< its share of the vote before normalising
  std::string source;       ///< "labelled", "self-labelled", "unconfirmed"
  std::string command;      ///< what was said there (truncated)
};

struct PlaceEvidence {
  ModeDist probabilities{};  ///< uniform when nothing voted
  double mass = 0.0;         ///< trust-weighted vote mass
  /// How close the best match is: 0 at the similarity floor (a scene of the
  /// site like any other), 1 at floor + span (the same spot), up to
  /// max_strength for a near-duplicate view.
  double strength = 0.0;
  std::vector<PlaceVoter> voters;  ///< best first
  /// E.g. "three earlier events at this spot were Stepping over Box".
  std::string headline;
};

struct PlaceVoteConfig {
  MemoryTrust trust;
  double floor = 0.55;  ///< set similarity that carries no information
  double span = 0.2;    ///< similarity above the floor that means "the same spot"
  double max_strength = 2.0;
  double kernel = 0.05;  ///< a voter's weight falls by e per this much below the best
  int max_voters = 5;
};

/// Votes of `hits` (best first by image_similarity, as place recall returns
/// them). Deterministic.
PlaceEvidence PlaceVote(const std::vector<LtmHit>& hits, const PlaceVoteConfig& cfg);

/// The trust, floors and voters of the backend's config.
MemoryTrust MemoryTrustOf(const LocalBackendConfig& cfg);
PlaceVoteConfig PlaceVoteConfigOf(const LocalBackendConfig& cfg);
/// `discrepancy`: the event's, blending text and image like retrieval does.
LtmVoteConfig LtmVoteConfigOf(const LocalBackendConfig& cfg, double discrepancy);

}  // namespace locomem::agent::local
