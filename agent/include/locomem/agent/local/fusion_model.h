// The local backend's evidence-fusion model: how much each evidence source
// counts, fitted on labelled data rather than set by hand.
//
// Each source gives a distribution over the 12 modes: the command model, the
// hand-written frame cues, the site's frame classifier, the transition prior
// from short-term memory, place memory (the remembered events whose frames
// look like these) and, in refinement, the retrieved memories' vote. The
// model is a multinomial logistic model over the sources' log-probabilities:
//
//   z(m) = sum_t weight[t] * x_t(m),   p(m) = softmax(z / T(d))
//
// with one term x_t per source (the command split by its vagueness v and by
// the discrepancy d between it and the scene into (1 - v)(1 - d) log p_cmd,
// (1 - v) d log p_cmd and v log p_cmd; place memory split by the best
// match's set similarity a into (1 - a) log p_place and a log p_place), and a
// temperature that grows with the command-vs-scene discrepancy d:
// T(d) = temperature * (1 + conflict_slope * d). Weights are non-negative
// (a source can be ignored, never inverted).
//
// The weights come out of FitFusionModel (locomem/agent/local/fusion_fit.h)
// on a labelled walk, from out-of-fold source outputs; the temperature from
// a second, nested out-of-fold pass. The cold default, used where no site
// model is stored, was fitted the same way on the development recording
// (docs/LOCAL_BACKEND.md, "Fitted fusion").
//
// The decision is not the most probable mode but the one of least expected
// cost under an explicit cost matrix: answering a routine mode (level
// walking, sitting down, standing up) when a hazardous one is true costs
// `hazard_cost` times as much as the reverse (docs/SAFETY.md).
//
// Namespace: locomem::agent::local. Value type; thread-compatible.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/modes.h"
#include "locomem/status.h"

namespace locomem::agent::local {

/// The terms of the fusion model, one weight each.
enum class FusionTerm : int {
  kClearCommand = 0,  ///< (1 - vagueness) * (1 - discrepancy) * log p_command
  kContestedCommand,  ///< (1 - vagueness) * discrepancy * log p_command
  kVagueCommand,      ///< vagueness * log p_command
  kFrameCues,         ///< log p of the hand-written frame cues
  kFrameModel,        ///< log p of the site's frame classifier (absent: uniform)
  kStmPrior,          ///< log p of the transition prior from the last STM mode
  kWeakPlace,         ///< (1 - a) * log p_place, a = best place-match similarity in [0,1]
  kStrongPlace,       ///< a * log p_place
  kRetrieved,         ///< log p of the retrieved memories' vote (refinement only)
};
inline constexpr int kFusionTermCount = 9;

/// "clear_command", "contested_command", "vague_command", "frame_cues", "frame_model", "stm_prior",
/// "weak_place", "strong_place", "retrieved" (the JSON keys).
std::string_view FusionTermName(FusionTerm term);
std::optional<FusionTerm> FusionTermFromName(std::string_view name);

/// A nearest-centroid classifier of the frames: the mean place descriptor
/// (pooled frame set, locomem/agent/place_descriptor.h) of each mode's
/// events on the walk. p(m) is proportional to exp(scale * cos(x, c_m)) over
/// the modes the walk has; modes it lacks share the mass of the least
/// likely present mode. Fitted on the site's walk only (no default).
struct FrameClassifier {
  /// Unit-length centroid per mode (index ModeIndex); empty = mode absent.
  std::array<std::vector<float>, kModeCount> centroids;
  double scale = 10.0;  ///< fitted (out of fold) sharpness

  [[nodiscard]] bool empty() const;
  /// Distribution over the modes for a pooled descriptor (uniform when the
  /// classifier is empty or the length does not match).
  [[nodiscard]] std::array<double, kModeCount> Classify(const std::vector<float>& pooled) const;
};

/// p(m) proportional to exp(scale * cosines[m]); a NaN cosine (mode absent)
/// takes the probability of the least likely present mode; all NaN: uniform.
std::array<double, kModeCount> FrameDistribution(const std::array<double, kModeCount>& cosines, double scale);

/// What the fit measured out of fold (for the import report and the record).
struct FusionFitReport {
  int events = 0;
  int folds = 0;
  double l2 = 0.0;
  /// Out-of-fold figures of the fitted model (nested: neither the weights nor
  /// the memory that scored an event had seen it).
  double oof_accuracy = 0.0;
  double oof_log_loss = 0.0;
  double oof_ece = 0.0;
  double oof_brier = 0.0;
  /// Out-of-fold accuracy of the frames alone (cues x classifier), per mode
  /// (NaN where the walk has no event of the mode), and overall.
  std::array<double, kModeCount> frames_accuracy_per_mode{};
  double frames_accuracy = 0.0;
  /// How often each hand-written frame cue fired on the walk, and how often
  /// the mode it supports most was the true one when it did.
  struct CueCount {
    std::string cue;
    int fired = 0;
    int supported_true = 0;
  };
  std::vector<CueCount> cues;
};

struct FusionModel {
  /// "cold-default-<n>" for the built-in model; the store's id
  /// ("fusion-v<version>-<hash>") for a site model.
  std::string id;
  std::array<double, kFusionTermCount> weights{};
  double temperature = 1.0;     ///< T at zero discrepancy
  double conflict_slope = 0.0;  ///< T(d) = temperature * (1 + conflict_slope * d)
  /// Cost of answering a routine mode when a hazardous one is true, relative
  /// to any other wrong answer (1). Fixed, not fitted (docs/SAFETY.md).
  double hazard_cost = 2.0;
  /// Floor mixed into every source distribution ((1-e) p + e/12) so that no
  /// source vetoes a mode outright.
  double source_floor = 0.02;
  /// Fitted on the site's walk; absent in the cold default.
  FrameClassifier frames;
  /// What the fit measured; absent in a model built by hand (tests).
  std::optional<FusionFitReport> report;
  /// Free text: what it was fitted on.
  std::string description;

  [[nodiscard]] double weight(FusionTerm t) const { return weights[static_cast<std::size_t>(t)]; }
  double& weight(FusionTerm t) { return weights[static_cast<std::size_t>(t)]; }

  /// JSON document (the body stored in LTM, `locomem memory fit --out`).
  [[nodiscard]] std::string ToJson() const;
  /// Parses ToJson's document. INVALID_ARGUMENT naming the field when a
  /// weight is missing, negative or not finite, the temperature is not
  /// positive, or a centroid has the wrong length.
  static Result<FusionModel> FromJson(std::string_view text);
  /// One line: "id: clear_command 1.20, vague_command 0.40, ...; T 0.80 (+0.5 d)".
  [[nodiscard]] std::string Describe() const;
};

/// The built-in model for a site without a stored one (docs/LOCAL_BACKEND.md,
/// "Fitted fusion": the command that fitted it).
const FusionModel& ColdDefaultFusionModel();

/// Whether answering `mode` when a hazard is true is the costly mistake:
/// level walking, sitting down and standing up are routine; ladders, stairs,
/// stepping over and low space are hazardous.
bool IsHazardous(Mode mode);

}  // namespace locomem::agent::local
