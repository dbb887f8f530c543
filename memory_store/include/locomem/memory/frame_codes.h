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

  /// Set similarity (locomem::FrameSetSimilarity) against a float frame set;
  /// 0 when either is empty or the lengths differ. Quantisation changes the
  /// result by well under 0.01.
  [[nodiscard]] double SimilarityTo(std::span<const float> frame_set) const;

 private:
  std::vector<std::int8_t> codes_;
  std::vector<float> scales_;  // per frame: value = code * scale
  std::size_t frame_length_ = 0;
};

}  // namespace locomem::memory
