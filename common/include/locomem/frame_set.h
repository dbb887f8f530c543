// The nine-frame set of an event as a visual memory key, and the set
// similarity that compares two of them.
//
// An event's frames are described one by one (agent/place_descriptor.h builds
// the descriptors); the set is stored flat, frame after frame, each frame a
// unit vector of the same length. Two sets are compared by matching every
// frame to its best counterpart in the other set, in both directions: the
// same place seen a few steps earlier or later (frames shifted in time, a
// glance to the side) still matches, which a frame-by-frame (aligned)
// comparison misses.
#pragma once

#include <algorithm>
#include <array>
#include <span>
#include <string>

#include "locomem/status.h"

namespace locomem {

/// Frames in one event's set.
inline constexpr int kFrameSetFrames = 9;
/// Largest accepted length of one frame's descriptor.
inline constexpr int kMaxFrameDescriptor = 1024;

/// OK when `set` is empty (no frame set) or holds kFrameSetFrames frames of
/// equal length (1..kMaxFrameDescriptor each) with finite values, each frame
/// of unit length (within 1e-3) or all zero.
/// INVALID_ARGUMENT naming `field` otherwise.
Status ValidateFrameSet(std::span<const float> set, const std::string& field);

/// The set similarity's reduction, shared by every representation of a frame
/// set: `cosine(i, j)` is the cosine of frame i of one set and frame j of the
/// other; every frame is matched to its best counterpart, both ways, and the
/// mean of both directions is returned, clamped to [-1, 1].
template <class Cosine>
double BestMatchSimilarity(Cosine cosine) {
  std::array<double, kFrameSetFrames> best_a{}, best_b{};
  best_a.fill(-1.0);
  best_b.fill(-1.0);
  for (std::size_t i = 0; i < kFrameSetFrames; ++i) {
    for (std::size_t j = 0; j < kFrameSetFrames; ++j) {
      const double c = cosine(i, j);
      best_a[i] = std::max(best_a[i], c);
      best_b[j] = std::max(best_b[j], c);
    }
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < kFrameSetFrames; ++i) sum += best_a[i] + best_b[i];
  return std::clamp(sum / (2.0 * kFrameSetFrames), -1.0, 1.0);
}

/// Symmetric best-match similarity of two frame sets of equal length:
/// 0.5 * (mean over a's frames of the best cosine in b + the same from b).
/// Frames are assumed unit length (ValidateFrameSet does not check it; the
/// descriptor makes them so). Returns 0 when either is empty or the lengths
/// differ.
double FrameSetSimilarity(std::span<const float> a, std::span<const float> b);

}  // namespace locomem
