// Internal: from visual measurements to a distribution over the modes.
//
// Each cue multiplies the likelihood of the modes it supports or argues
// against by a bounded factor; the product is normalised. The factors are
// deliberately moderate: single hand-made cues are noisy, and the fusion
// weighs vision against the command and memory.
#pragma once

#include <string>
#include <vector>

#include "locomem/agent/local/local_backend_config.h"
#include "mode_dist.h"
#include "visual_features.h"

namespace locomem::agent::local {

struct VisualEvidence {
  ModeDist probabilities{};
  /// In [0,1]: how far the visual distribution is from uniform.
  double strength = 0.0;
  /// Cues that fired, in words, e.g. "camera moves down across the frames (-0.42)".
  std::vector<std::string> cues;
  // Scene description for the record.
  std::string environment;
  std::vector<std::string> scene_objects;  ///< objects suggested by the cues
  bool hazard_overhead = false;
  bool moving_down = false;
  bool enclosed_above = false;
  bool obstacle_ahead = false;  ///< a box-like object in the walking path
};

/// `rules` switches cues off (ablation); the default has them all on.
VisualEvidence InterpretVisual(const VisualFeatures& f, const LocalRules& rules = {});

}  // namespace locomem::agent::local
