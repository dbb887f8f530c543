#include "locomem/memory/frame_codes.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "locomem/frame_set.h"
#include "simd_dot.h"

namespace locomem::memory {

FrameCodes::FrameCodes(std::span<const float> frame_set) {
  if (frame_set.empty() || frame_set.size() % kFrameSetFrames != 0) return;
  frame_length_ = frame_set.size() / kFrameSetFrames;
  // Each frame padded with zeros to whole blocks of kBlock codes, so that the
  // SIMD dot product runs without a scalar tail.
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
  // The 81 frame-pair dot products first, each of this set's frames against
  // the other set's nine frames by the run-time chosen int8 kernel (AVX2
  // where the CPU has it): integer sums, so exactly the values of a scalar
  // loop, and the reduction below sees the same numbers in the same order.
  std::array<std::int32_t, kFrameSetFrames * kFrameSetFrames> dots{};
  for (std::size_t i = 0; i < kFrameSetFrames; ++i) {
    simd::DotI8Rows(other.codes_.data(), kFrameSetFrames, stride_, codes_.data() + i * stride_,
                    dots.data() + i * kFrameSetFrames);
  }
  return BestMatchSimilarity([&](std::size_t i, std::size_t j) {
    return static_cast<double>(dots[i * kFrameSetFrames + j]) * scales_[i] * other.scales_[j];
  });
}

}  // namespace locomem::memory
