#include "locomem/frame_set.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace locomem {

Status ValidateFrameSet(std::span<const float> set, const std::string& field) {
  if (set.empty()) return Status::Ok();
  if (set.size() % kFrameSetFrames != 0) {
    return InvalidArgument(field + " has " + std::to_string(set.size()) + " values, not a multiple of the " +
                           std::to_string(kFrameSetFrames) + " frames");
  }
  const std::size_t per_frame = set.size() / kFrameSetFrames;
  if (per_frame > static_cast<std::size_t>(kMaxFrameDescriptor)) {
    return InvalidArgument(field + " has " + std::to_string(per_frame) + " values per frame, more than " +
                           std::to_string(kMaxFrameDescriptor));
  }
  for (std::size_t i = 0; i < set.size(); ++i) {
    if (!std::isfinite(set[i]))
      return InvalidArgument(field + " value " + std::to_string(i) + " is not finite");
  }
  // Every frame is a unit vector (or all zero: a uniform frame has no
  // layout). A scaled frame would outrank every honest one in retrieval.
  for (std::size_t f = 0; f < kFrameSetFrames; ++f) {
    double sq = 0.0;
    for (std::size_t k = 0; k < per_frame; ++k) {
      const double v = set[f * per_frame + k];
      sq += v * v;
    }
    if (sq != 0.0 && std::fabs(std::sqrt(sq) - 1.0) > 1e-3) {
      return InvalidArgument(field + " frame " + std::to_string(f + 1) + " has length " +
                             std::to_string(std::sqrt(sq)) +
                             "; each frame must be a unit vector (or all zero)");
    }
  }
  return Status::Ok();
}

double FrameSetSimilarity(std::span<const float> a, std::span<const float> b) {
  if (a.empty() || a.size() != b.size() || a.size() % kFrameSetFrames != 0) return 0.0;
  const std::size_t dim = a.size() / kFrameSetFrames;
  return BestMatchSimilarity([&](std::size_t i, std::size_t j) {
    const float* fa = a.data() + i * dim;
    const float* fb = b.data() + j * dim;
    double dot = 0.0;
    for (std::size_t k = 0; k < dim; ++k) dot += static_cast<double>(fa[k]) * fb[k];
    return dot;
  });
}

}  // namespace locomem
