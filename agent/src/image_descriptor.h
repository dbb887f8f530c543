// Internal: the place descriptor of nine frames used for LTM image similarity.
//
// Two blocks, each L2-normalised, concatenated with fixed weights:
//   - layout of edges: per frame, a 3x3 grid of gradient-orientation
//     histograms (8 orientations, magnitude-weighted) on a 48x48 grey copy,
//     each cell normalised then square-rooted (Hellinger), and the whole
//     block mean-centred. Centring matters: raw histograms of any two scenes
//     share a large positive component, which would make every cosine high;
//     centred, only the arrangement of rails, rungs, steps and openings counts.
//   - chromatic content by height: hue histograms (12 hues) of the upper,
//     middle and lower band of all frames, weighted by saturation x value so
//     grey metal contributes nothing and safety colours (hazard yellow, red
//     bars, blue pipes, brown boxes, orange ladders) dominate; plus one
//     constant "achromatic" component so two grey scenes still compare as
//     similar in colour.
// The result is deterministic and cheap (~0.3 ms for nine 233x233 frames).
#pragma once

#include <vector>

#include "locomem/agent/frames.h"

namespace locomem::agent {

/// Length of the native descriptor (before folding into an embedding size).
int PlaceDescriptorLength();

/// The descriptor of the nine frames, unit length. Frames must be non-empty
/// BGR images (the caller validates).
std::vector<float> PlaceDescriptor(const Frames& frames);

}  // namespace locomem::agent
