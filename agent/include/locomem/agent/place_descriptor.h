// The visual place memory's descriptors: what an event's nine frames look
// like, frame by frame, in a form that tells places and objects apart.
//
// Per frame (372 values, unit length):
//   - HOG (OpenCV's HOGDescriptor) of a 32x32 grey copy: 9 orientations in
//     8x8 cells, 2x2-cell blocks on a stride of one cell (324 values),
//     square-rooted, mean-centred and unit-normalised: the layout of rails,
//     rungs, steps, openings and edges of objects;
//   - a 4x4 colour layout: the CIE Lab chroma (a, b) of each cell, mean-
//     centred and unit-normalised, weight 0.5 (safety yellow overhead, a brown
//     box low in the view, an orange ladder to the side);
//   - a 4x4 luminance layout, mean-centred and unit-normalised, weight 0.3
//     (bright openings, dark enclosed spaces).
// Centring matters: raw histograms of any two scenes share a large positive
// component, which would make every cosine high; centred, only the
// arrangement counts.
//
// The nine frame descriptors form the event's frame set
// (locomem/frame_set.h), compared by set similarity. Their mean, unit-
// normalised, is the pooled vector the image index searches (the local
// image embedder returns it), which only proposes candidates.
//
// How well it tells places apart, measured: docs/MEMORY.md ("Visual place
// memory").
//
// Deterministic; about 0.1 ms for nine frames. Thread-safe (no state).
#pragma once

#include <span>
#include <vector>

#include "locomem/agent/frames.h"

namespace locomem::agent {

/// Values per frame in a frame set.
inline constexpr int kPlaceFrameLength = 372;

/// The frame set of nine decoded frames: kFrameCount * kPlaceFrameLength
/// values, frame after frame, each frame unit length. Frames must be non-empty
/// BGR (or grey) images; any size (they are resized).
std::vector<float> DescribeFrameSet(const Frames& frames);

/// Runs the descriptor once on blank frames. OpenCV's first image operations
/// of a process probe for OpenCL (about 150 ms here); the pipeline calls this
/// when it is built so that no event pays for it inside its deadline.
void WarmUpPlaceDescriptor();

/// The pooled vector of a frame set: the mean of its frames, unit length
/// (kPlaceFrameLength values). Empty input gives an empty vector.
std::vector<float> PoolFrameSet(std::span<const float> frame_set);

}  // namespace locomem::agent
