// Internal: cheap, explainable visual measurements of the nine frames.
//
// All measurements run on small grayscale/colour copies of the frames
// (analysis_side pixels), so that the whole analysis costs a few ms:
//   - global vertical camera motion between consecutive frames (sparse
//     Lucas-Kanade flow, median of the point shifts);
//   - darkness of the upper field (low ceiling, enclosed space);
//   - colour: hazard marking (saturated yellow in the upper field), warm
//     saturated colours (fibreglass ladders);
//   - an obstacle in the path: a compact, solid, cardboard-coloured object in
//     the central lower field (where the next steps go), frame by frame.
// These are the measurements the cues of visual_model.cc read; the ones no
// cue earned its place with are not computed (docs/LOCAL_BACKEND.md,
// "Ablation"). Similarity between events uses the image embedder's place
// descriptor (locomem/agent/place_descriptor.h), not these measurements.
#pragma once

#include <vector>

#include "locomem/agent/frames.h"

namespace locomem::agent::local {

struct VisualFeatures {
  bool valid = false;  ///< false when the frames could not be analysed
  /// Camera motion, accumulated over the eight frame pairs, in frame
  /// heights; > 0: the scene moves down in the image = the camera moves/tilts up.
  double vertical_motion = 0.0;
  double tracked_fraction = 0.0;  ///< share of pairs with a reliable motion fit
  double upper_dark_share = 0.0;  ///< share of dark pixels in the upper third (mean over the frames)
  // Colour (means over the frames).
  double hazard_upper = 0.0;    ///< share of saturated yellow pixels in the upper half
  double hazard_any = 0.0;      ///< share of saturated yellow pixels anywhere
  double warm_saturated = 0.0;  ///< share of saturated red/orange pixels
  // Obstacle in the path.
  int path_obstacle_frames = 0;     ///< frames with a box-like object in the central lower field
  double path_obstacle_area = 0.0;  ///< its mean area over those frames, share of the frame
};

/// Analyses the frames at `side` x `side` pixels. Frames that are empty
/// give valid == false (the caller then ignores vision). Deterministic.
VisualFeatures AnalyseFrames(const Frames& frames, int side);

}  // namespace locomem::agent::local
