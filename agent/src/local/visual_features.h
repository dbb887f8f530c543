// Internal: cheap, explainable visual measurements of the nine frames.
//
// All measurements run on small grayscale/colour copies of the frames
// (analysis_side pixels), so that the whole analysis costs a few ms:
//   - global camera motion between consecutive frames (sparse Lucas-Kanade
//     flow + a robust similarity fit): vertical and horizontal translation,
//     expansion (forward motion) and rotation (tilt);
//   - structure: repeated horizontal edges (ladder rungs, stair nosings),
//     the share of horizontal vs vertical edges, clutter in the lower field,
//     brightness of the upper vs lower field (low ceiling, looking down);
//   - colour: hazard marking (saturated yellow in the upper field), warm
//     saturated colours (fibreglass ladders);
//   - an obstacle in the path: a compact, solid, cardboard-coloured object in
//     the central lower field (where the next steps go), frame by frame.
// Similarity between events uses the image embedder's place descriptor
// (locomem/agent/place_descriptor.h), not these measurements.
#pragma once

#include <vector>

#include "locomem/agent/frames.h"

namespace locomem::agent::local {

struct VisualFeatures {
  bool valid = false;  ///< false when the frames could not be analysed
  // Camera motion, accumulated over the eight frame pairs, in units of the
  // frame height (translation) or log-scale (expansion).
  /// > 0: the scene moves down in the image = the camera moves/tilts up.
  double vertical_motion = 0.0;
  double horizontal_motion = 0.0;  ///< absolute, summed
  double expansion = 0.0;          ///< > 0: scene grows = moving forward
  double rotation = 0.0;           ///< absolute roll, radians summed
  double motion_energy = 0.0;      ///< mean per-pair |translation| (0 = static camera)
  double frame_change = 0.0;       ///< mean abs grey difference between consecutive frames, [0,1]
  double tracked_fraction = 0.0;   ///< share of pairs with a reliable motion fit
  // Structure (means over the frames).
  double rung_periodicity = 0.0;       ///< [0,1] strength of regularly repeated horizontal edges
  double horizontal_edge_share = 0.0;  ///< horizontal / (horizontal + vertical) edge energy
  double lower_clutter = 0.0;          ///< edge density of the lower third, [0,1]
  double upper_brightness = 0.0;       ///< [0,1]
  double lower_brightness = 0.0;       ///< [0,1]
  double mean_brightness = 0.0;        ///< [0,1]
  double upper_dark_share = 0.0;       ///< share of dark pixels in the upper third
  // Colour.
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
