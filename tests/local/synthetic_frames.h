// Synthetic nine-frame events rendered with OpenCV for the local backend's
// tests (no dataset needed).
#pragma once

#include <opencv2/core.hpp>

#include "locomem/agent/frames.h"

namespace locomem::local_test {

/// A deterministic textured scene (random rectangles and blobs).
cv::Mat TexturedScene(int width, int height, unsigned seed);

/// Nine frames cropped from `scene` at a window whose top-left moves by
/// (dx, dy) pixels per frame, starting at (x0, y0). side x side each.
agent::Frames CropSequence(const cv::Mat& scene, int x0, int y0, int dx, int dy, int side);

/// Nine identical frames of a ladder/stair-like pattern: regularly repeated
/// horizontal bars on a mid-grey background.
agent::Frames HorizontalRungs(int side, int period);

/// Nine frames of a low ceiling: dark upper field with a yellow/black striped
/// beam across it, lit textured floor below.
agent::Frames LowCeiling(int side);

/// How BoxAhead draws its scene.
struct BoxScene {
  double centre_x = 0.5;        ///< box centre, share of the width
  int frames_with_box = 9;      ///< the box is drawn in the first this many frames
  double w_over_h = 1.2;        ///< < 1: a tall thin shape (a rail)
  bool l_shape = false;         ///< an L of two bars instead of a solid box (not compact)
  bool at_bottom = false;       ///< the shape sits on the bottom edge in every frame (boots)
  bool coloured_floor = false;  ///< the floor is a patchwork of saturated colours
  bool tan_floor = false;       ///< the whole floor is cardboard-coloured (no grating)
  bool plank = false;  ///< instead of the box, a tan plank running ahead from the feet (a walkway board)
};

/// Nine frames of a grey floor grating with a cardboard-brown box ahead that
/// grows and slides down the image as the worker approaches it.
agent::Frames BoxAhead(int side, const BoxScene& scene = {});

/// Encodes nine frames as one 3x3 JPEG grid.
std::string EncodeGridJpeg(const agent::Frames& frames);

}  // namespace locomem::local_test
