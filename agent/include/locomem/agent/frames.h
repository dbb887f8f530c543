// Decoding and validation of an event's nine field-of-view frames.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "locomem/status.h"

namespace locomem::agent {

inline constexpr int kFrameCount = 9;

/// Limits applied before and after decoding. Defaults accept the dataset's
/// 700x700 grids and nine PNG frames, and reject absurd inputs.
struct FrameLimits {
  std::size_t max_encoded_bytes = 8u << 20;   ///< per image
  int min_side = 32;                           ///< per frame, pixels
  int max_side = 4096;                         ///< per decoded image, pixels
  std::int64_t max_pixels = 16'000'000;        ///< per decoded image (PNG bombs)
};

/// Nine decoded BGR frames, chronological (row-major order of the grid).
/// `encoded` keeps the caller's original bytes (one grid, or nine frames) so
/// that an LLM backend can send them without re-encoding.
struct Frames {
  std::array<cv::Mat, kFrameCount> frames;
  std::vector<std::string> encoded;  ///< 1 grid or 9 frames, as received
  bool from_grid = true;
  [[nodiscard]] int frame_width() const { return frames[0].cols; }
  [[nodiscard]] int frame_height() const { return frames[0].rows; }
};

/// Decodes one 3x3 grid (JPEG or PNG) and splits it into nine frames.
Result<Frames> DecodeGrid(std::string_view bytes, const FrameLimits& limits = {});
/// Decodes nine separate frames (JPEG or PNG). Any other count is rejected.
Result<Frames> DecodeFrames(const std::vector<std::string>& frames, const FrameLimits& limits = {});
/// Tiles nine frames back into one 3x3 grid (for LLM backends and storage).
cv::Mat ComposeGrid(const Frames& frames);

}  // namespace locomem::agent
