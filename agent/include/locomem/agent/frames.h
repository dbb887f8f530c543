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

/// Limits applied before and after decoding, and the working resolution.
/// Defaults accept the dataset's 700x700 grids and nine PNG frames, and
/// reject absurd inputs. The limits apply to the image as received.
struct FrameLimits {
  std::size_t max_encoded_bytes = 8u << 20;  ///< per image
  int min_side = 32;                         ///< per frame, pixels
  int max_side = 4096;                       ///< per decoded image, pixels
  std::int64_t max_pixels = 16'000'000;      ///< per decoded image (PNG bombs)
  /// Smallest frame side the local analysis needs. A JPEG is decoded at the
  /// coarsest libjpeg DCT scale (1/2, 1/4, 1/8) that keeps every frame at
  /// least this many pixels on its shorter side, which is several times
  /// cheaper than a full decode (the local backend works at 64 px per frame,
  /// the image descriptor at 48). 0 decodes at full resolution. PNGs are
  /// always decoded at full resolution. An LLM backend always receives the
  /// original bytes (see Frames::encoded).
  int working_side = 96;
};

/// Nine decoded BGR frames, chronological (row-major order of the grid).
/// `encoded` keeps the caller's original bytes (one grid, or nine frames) so
/// that an LLM backend can send them without re-encoding.
struct Frames {
  std::array<cv::Mat, kFrameCount> frames;
  std::vector<std::string> encoded;  ///< 1 grid or 9 frames, as received
  bool from_grid = true;
  /// Size of one frame as received; frames[] may be smaller when the image
  /// was decoded at a reduced scale (FrameLimits::working_side).
  int source_frame_width = 0;
  int source_frame_height = 0;
  [[nodiscard]] int frame_width() const { return frames[0].cols; }
  [[nodiscard]] int frame_height() const { return frames[0].rows; }
  /// True when frames[] were decoded below the received resolution.
  [[nodiscard]] bool reduced() const { return frame_width() < source_frame_width; }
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

/// The per-image byte limit: PayloadTooLarge (RESOURCE_EXHAUSTED; REST 413)
/// when `bytes` exceed limits.max_encoded_bytes, naming the image (`what`:
/// "grid", "frame 4 of 9") and the limit. The decoders below check it first;
/// a service may check it before queueing the work.
Status CheckEncodedSize(std::string_view bytes, const FrameLimits& limits, const std::string& what);

/// Decodes one 3x3 grid (JPEG or PNG) and splits it into nine frames.
/// A side that is not a multiple of 3 is split robustly: tile i starts at
/// round(i * side / 3) and every tile is floor(side / 3) pixels, so all nine
/// frames have the same size (a 700x700 dataset grid gives 233x233 frames).
/// Errors: CheckEncodedSize's when the bytes exceed max_encoded_bytes,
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
