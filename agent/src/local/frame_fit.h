// Internal: fitting the frame classifier (fusion_model.h, FrameClassifier)
// out of fold, and the fit's figures of the frames alone.
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "fusion.h"
#include "locomem/agent/local/fusion_model.h"

namespace locomem::agent::local {

/// The classifier of each block fitted on the other blocks: per event, its
/// cosine to each mode's out-of-fold centroid, and the scale of least
/// out-of-fold log-loss.
struct FrameFold {
  /// cos[i][m]; NaN where the other blocks have no event of mode m.
  std::vector<std::array<double, kModeCount>> cos;
  double scale = 10.0;

  [[nodiscard]] bool empty() const { return cos.empty(); }
  /// Out-of-fold distribution of event i (uniform when empty).
  [[nodiscard]] ModeDist Classify(std::size_t i) const;
};

/// `block_of[i]`: the block of event i. The scale is chosen on a geometric
/// grid 1..300 (31 points) by out-of-fold log-loss.
FrameFold FitFrameFolds(const std::vector<std::vector<float>>& pooled, const std::vector<int>& labels,
                        const std::vector<int>& block_of);

/// The classifier on every event, with `scale`.
FrameClassifier FitFrameClassifier(const std::vector<std::vector<float>>& pooled,
                                   const std::vector<int>& labels, double scale);

/// Fills the report's frames-alone accuracy (overall and per mode) from the
/// out-of-fold frame sources of each event (cues and classifier, weight 1
/// each; `model` gives the source floor).
void FrameFigures(std::size_t n, const std::vector<int>& labels,
                  const std::function<SourceOutputs(std::size_t)>& frame_sources, const FusionModel& model,
                  FusionFitReport& report);

/// Adds one event's firing cues to the report's counts.
void CountCues(const VisualEvidence& vis, Mode truth, FusionFitReport& report);

}  // namespace locomem::agent::local
