// An event's frame set kept in memory as 8-bit codes (one scale per frame),
// a quarter of the float size, so that set similarity can re-rank retrieval
// candidates without a database read.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace locomem::memory {

class FrameCodes {
 public:
  FrameCodes() = default;
  /// Quantises a validated frame set (locomem/frame_set.h); empty stays empty.
  explicit FrameCodes(std::span<const float> frame_set);

  [[nodiscard]] bool empty() const { return codes_.empty(); }
  /// Float values per frame (0 when empty).
  [[nodiscard]] std::size_t frame_length() const { return frame_length_; }

  /// Set similarity (locomem::FrameSetSimilarity) against another coded
  /// frame set (a query is coded once and compared with every candidate);
  /// 0 when either is empty or the lengths differ. Quantisation changes the
  /// result by well under 0.01. Integer dot products, so the SIMD kernel
  /// chosen at run time gives exactly the scalar result (a float sum would
  /// have to keep its order).
  [[nodiscard]] double SimilarityTo(const FrameCodes& other) const;

 private:
  /// Frames are padded to whole blocks of this many codes (the SIMD kernel's width).
  static constexpr std::size_t kBlock = 32;
  std::vector<std::int8_t> codes_;  // kFrameSetFrames frames of stride_ codes (zero padded)
  std::vector<float> scales_;       // per frame: value = code * scale
  std::size_t frame_length_ = 0;
  std::size_t stride_ = 0;
};

}  // namespace locomem::memory
