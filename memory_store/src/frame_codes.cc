#include "locomem/memory/frame_codes.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "locomem/frame_set.h"

namespace locomem::memory {

FrameCodes::FrameCodes(std::span<const float> frame_set) {
  if (frame_set.empty() || frame_set.size() % kFrameSetFrames != 0) return;
  frame_length_ = frame_set.size() / kFrameSetFrames;
  // Each frame padded with zeros to whole blocks of kBlock codes, so that the
  // dot product is a loop of fixed-size blocks the compiler vectorises.
  stride_ = (frame_length_ + kBlock - 1) / kBlock * kBlock;
  codes_.assign(kFrameSetFrames * stride_, 0);
  scales_.resize(kFrameSetFrames);
  for (std::size_t f = 0; f < kFrameSetFrames; ++f) {
    const float* in = frame_set.data() + f * frame_length_;
    float peak = 0.0f;
    for (std::size_t k = 0; k < frame_length_; ++k) peak = std::max(peak, std::fabs(in[k]));
    const float scale = peak > 0.0f ? peak / 127.0f : 1.0f;
    scales_[f] = scale;
    for (std::size_t k = 0; k < frame_length_; ++k) {
      codes_[f * stride_ + k] = static_cast<std::int8_t>(std::lround(in[k] / scale));
    }
  }
}

double FrameCodes::SimilarityTo(const FrameCodes& other) const {
  if (empty() || other.frame_length_ != frame_length_) return 0.0;
  return BestMatchSimilarity([&](std::size_t i, std::size_t j) {
    const std::int8_t* mine = codes_.data() + i * stride_;
    const std::int8_t* theirs = other.codes_.data() + j * stride_;
    std::int32_t dot = 0;
    for (std::size_t b = 0; b < stride_; b += kBlock) {
      std::int32_t block = 0;
      for (std::size_t k = 0; k < kBlock; ++k)
        block += static_cast<std::int32_t>(mine[b + k]) * theirs[b + k];
      dot += block;
    }
    return static_cast<double>(dot) * scales_[i] * other.scales_[j];
  });
}

}  // namespace locomem::memory
