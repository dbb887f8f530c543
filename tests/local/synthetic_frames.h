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

/// Nine frames of walking forward: a square window centred at (cx, cy + i*dy)
/// shrinking by `shrink` pixels per frame (the scene grows: expansion),
/// resized to side x side. dy > 0 moves the view down the scene (tilt down).
agent::Frames ForwardSequence(const cv::Mat& scene, int cx, int cy, int w0, int shrink, int dy, int side);
/// Nine identical frames of a ladder/stair-like pattern: regularly repeated
/// horizontal bars on a mid-grey background.
agent::Frames HorizontalRungs(int side, int period);

/// Nine frames of a low ceiling: dark upper field with a yellow/black striped
/// beam across it, lit textured floor below.
agent::Frames LowCeiling(int side);

/// Nine frames of a grey floor grating with a cardboard-brown box ahead: the
/// box is centred at `centre_x` (share of the width) and drawn in the first
/// `frames_with_box` frames, growing and sliding down the image as the
/// worker approaches. `box_w_over_h` < 1 draws a tall thin shape (a rail).
agent::Frames BoxAhead(int side, double centre_x, int frames_with_box, double box_w_over_h = 1.2);

/// Encodes nine frames as one 3x3 JPEG grid.
std::string EncodeGridJpeg(const agent::Frames& frames);

}  // namespace locomem::local_test
