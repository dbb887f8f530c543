// Synthetic frames for agent tests, rendered with OpenCV.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "locomem/agent/frames.h"

namespace locomem::agent::testing {

/// Frame i of a scene: a coloured background with a bar whose vertical
/// position moves with i (so frames differ), `seed` varies the colours.
cv::Mat SyntheticFrame(int i, int width, int height, int seed = 0);
/// The nine frames tiled into one grid image (side = 3 * frame side, plus
/// `extra` pixels to make sides not divisible by 3).
cv::Mat SyntheticGrid(int frame_side, int seed = 0, int extra = 0);
/// Encoded bytes (".jpg" or ".png").
std::string Encode(const cv::Mat& img, const std::string& ext = ".jpg");
/// Nine encoded frames.
std::vector<std::string> SyntheticFrameBytes(int side, const std::string& ext = ".png", int seed = 0);
/// Frames decoded from a synthetic grid (asserts success).
Frames SyntheticFrames(int seed = 0);

}  // namespace locomem::agent::testing
