// Internal: the fitted fusion of the evidence sources (fusion_model.h) into
// probabilities, the decision of least expected cost, the conflict between
// the words and the scene, and the four perception scores.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "command_model.h"
#include "locomem/agent/local/fusion_model.h"
#include "locomem/agent/local/local_backend_config.h"
#include "locomem/memory/decision.h"
#include "memory_evidence.h"
#include "visual_model.h"

namespace locomem::agent::local {

/// What each evidence source said about one event (uniform where a source
/// had nothing to say). The fitter builds these out of fold; the backend
/// builds them from the live evidence.
struct SourceOutputs {
  ModeDist command{};
  double vagueness = 1.0;
  ModeDist frame_cues{};
  ModeDist frame_model{};
  ModeDist stm{};
  ModeDist place{};
  double place_similarity = 0.0;  ///< best place match's set similarity, in [0,1]
  ModeDist retrieved{};
  /// Command vs scene (FusionResult::scores.discrepancy); Fuse sets it from
  /// the scene terms before it weighs the command.
  double discrepancy = 0.0;
};

/// An all-uniform SourceOutputs.
SourceOutputs UniformSources();

/// x_t(m) of every term (fusion_model.h), with the model's source floor.
using TermMatrix = std::array<ModeDist, kFusionTermCount>;
TermMatrix Terms(const SourceOutputs& s, double source_floor);
/// Recomputes only the three command terms (from s.vagueness and s.discrepancy).
void SetCommandTerms(TermMatrix& x, const SourceOutputs& s, double source_floor);

/// z(m) = sum_t w_t x_t(m), optionally leaving out the command terms (and
/// the retrieved vote, which leans on the words): what the scene says.
ModeDist Logits(const TermMatrix& x, const std::array<double, kFusionTermCount>& w, bool scene_only = false);

/// The logits of the frames' own terms alone (the cues and the site's frame
/// classifier) with the given weights: what the frames say.
ModeDist FramesLogits(const ModeDist& cues, const ModeDist& classifier, double cue_weight,
                      double classifier_weight, double source_floor);

/// softmax(z / t).
ModeDist SoftmaxAt(const ModeDist& z, double t);

struct FusionResult {
  ModeDist probabilities{};
  Mode mode = Mode::kLevelGround;           ///< the decision (least expected cost)
  Mode most_probable = Mode::kLevelGround;  ///< the mode of highest probability
  Scores scores;
  /// Frames + STM + place memory combined (without the command).
  ModeDist context{};
  Mode context_mode = Mode::kLevelGround;
  /// Effective weight place memory got on this event (the chain of thought's).
  double place_influence = 0.0;
  bool needs_confirmation = false;
  std::string confirmation_reason;  ///< why, when needs_confirmation
  std::optional<ModeConflict> conflict;
};

/// Discrepancy at or above which a command and the scene are in conflict,
/// and the highest probability the answer may then carry.
inline constexpr double kConflictDiscrepancy = 0.5;
inline constexpr double kConflictMaxProbability = 0.85;
/// Below this probability the answer is more likely wrong than right: it
/// asks for confirmation.
inline constexpr double kConfirmBelowProbability = 0.5;

/// The discrepancy between the command and the scene terms of `x` under
/// `model`'s weights (frames, STM prior, place memory; they do not depend on
/// the discrepancy); the scene's distribution in `context`.
double SceneDiscrepancy(const TermMatrix& x, const ModeDist& command, const FusionModel& model,
                        ModeDist* context = nullptr);

/// Fuses the sources with `model` (sources.discrepancy is recomputed). Deterministic.
FusionResult Fuse(const SourceOutputs& s, const FusionModel& model);

/// The mode of least expected cost under the model's cost matrix.
Mode LeastCostMode(const ModeDist& p, double hazard_cost);

/// The source outputs of the live evidence (`ltm` null outside refinement).
SourceOutputs CollectSources(const CommandEvidence& cmd, const VisualEvidence& vis,
                             const ModeDist& frame_model, const StmEvidence& stm, const PlaceEvidence& place,
                             const LtmEvidence* ltm);

/// The decision record's evidence (PerceptionOutput::evidence): each
/// source's distribution (`refined`: with the retrieved vote) and the fused one.
std::vector<memory::SourceDistribution> EvidenceOf(const SourceOutputs& s, const FusionResult& fused,
                                                   bool refined);

}  // namespace locomem::agent::local
