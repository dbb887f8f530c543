// Decoding and validation of an event's nine field-of-view frames.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/status.h"

namespace locomem::agent {

inline constexpr int kFrameCount = 9;

/// Limits applied before and after decoding. Defaults accept the dataset's
/// 700x700 grids and nine PNG frames, and reject absurd inputs.
struct FrameLimits {
  std::size_t max_encoded_bytes = 8u << 20;  ///< per image
  int min_side = 32;                         ///< per frame, pixels
  int max_side = 4096;                       ///< per decoded image, pixels
  std::int64_t max_pixels = 16'000'000;      ///< per decoded image (PNG bombs)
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

/// Format and dimensions read from an encoded image's header, without decoding
/// the pixels (used to refuse decompression bombs before cv::imdecode runs).
struct ImageInfo {
  std::string format;  ///< "jpeg" or "png"
  int width = 0;
  int height = 0;
};

/// Reads the PNG IHDR chunk or the JPEG SOFn marker. INVALID_ARGUMENT when the
/// bytes are neither a PNG nor a JPEG or the header is truncated/corrupt.
Result<ImageInfo> ProbeImage(std::string_view bytes);

/// Decodes one 3x3 grid (JPEG or PNG) and splits it into nine frames.
/// A side that is not a multiple of 3 is split robustly: tile i starts at
/// round(i * side / 3) and every tile is floor(side / 3) pixels, so all nine
/// frames have the same size (a 700x700 dataset grid gives 233x233 frames).
/// Errors: RESOURCE_EXHAUSTED when the bytes exceed max_encoded_bytes,
/// INVALID_ARGUMENT (naming the problem) for anything else.
Result<Frames> DecodeGrid(std::string_view bytes, const FrameLimits& limits = {});
/// Decodes nine separate frames (JPEG or PNG). Any other count is rejected;
/// all frames must have the same size. Messages name the frame ("frame 4 of 9
/// is not a decodable JPEG/PNG image").
Result<Frames> DecodeFrames(const std::vector<std::string>& frames, const FrameLimits& limits = {});
/// Tiles nine frames back into one 3x3 grid (for LLM backends and storage).
/// Returns an empty Mat when the frames are missing or of unequal size.
cv::Mat ComposeGrid(const Frames& frames);

}  // namespace locomem::agent
