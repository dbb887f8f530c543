#include "visual_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace locomem::agent::local {
namespace {

std::string Fmt(const char* text, double v) {
  char buf[160];
  std::snprintf(buf, sizeof buf, text, v);
  return buf;
}

/// Frames (of nine) that must show an object in the path before it counts as
/// an obstacle to step over rather than something passed by.
constexpr int kObstacleFrames = 4;
/// Likelihood factor of stepping over a box when an object is in the path in
/// all nine frames.
constexpr double kObstacleMaxFactor = 60;

void Scale(ModeDist& d, std::initializer_list<int> modes, double factor) {
  for (int m : modes) d[m] *= factor;
}

}  // namespace

VisualEvidence InterpretVisual(const VisualFeatures& f, const LocalRules& rules) {
  VisualEvidence ev;
  ev.probabilities = Uniform();
  if (!f.valid) {
    ev.cues.emplace_back("frames could not be analysed; vision not used");
    return ev;
  }
  ModeDist& d = ev.probabilities;

  // Hazard marking (saturated yellow, typically black/yellow stripes) in the
  // upper field marks low clearance: the worker has to duck under it.
  if (rules.hazard_overhead && f.hazard_upper > 0.01) {
    const double k = 1.0 + 5.0 * std::min(1.0, f.hazard_upper / 0.04);
    Scale(d, {kLSN}, k);
    ev.hazard_overhead = true;
    ev.cues.push_back(
        Fmt("yellow hazard marking in the upper field (%.0f%% of pixels): low overhead clearance",
            100.0 * f.hazard_upper));
    ev.scene_objects.emplace_back("hazard-striped overhead beam");
  }

  // Dark, enclosed upper field: under a structure (low space, or seated low);
  // ladders and stairs are climbed in open space.
  if (rules.enclosed_above && f.upper_dark_share > 0.5) {
    Scale(d, {kLSN}, 1.6);
    Scale(d, {kSD, kSU}, 1.2);
    Scale(d, {kCDwn, kCUp, kVDwn, kVUp}, 0.55);
    Scale(d, {kSAsc}, 0.7);
    ev.enclosed_above = true;
    ev.cues.push_back(
        Fmt("upper field mostly dark (%.0f%%): enclosed or low overhead", 100.0 * f.upper_dark_share));
  }

  // Camera motion across the nine frames. Negative vertical_motion means the
  // scene slides up the image: the head lowers or tilts down, as in a descent.
  // (The opposite reading, the view rising in an ascent, lowered the
  // cross-validated F1 and is not used: docs/LOCAL_BACKEND.md, "Ablation".)
  const double v = std::clamp(f.vertical_motion, -1.0, 1.0);
  if (rules.camera_down && f.tracked_fraction >= 0.5 && v < -0.2) {
    const double k = std::exp(0.9 * -v);
    Scale(d, {kCDwn, kVDwn, kSDsc}, k);
    Scale(d, {kLSN, kSD}, std::sqrt(k));
    Scale(d, {kCUp, kVUp, kSAsc, kSU}, 1.0 / k);
    ev.moving_down = true;
    ev.cues.push_back(Fmt("camera moves/tilts down across the frames (%.2f frame heights)", -v));
  }

  // A box-like object ahead in the walking path in most frames: the next
  // steps have to clear it, whatever the command says. Walking past a box
  // keeps it to the side or leaves it in only a few frames.
  if (rules.path_obstacle && f.path_obstacle_frames >= kObstacleFrames) {
    // The more frames show it, the surer: from a mild hint at kObstacleFrames
    // to strong evidence when it is there throughout.
    const double persistence = (f.path_obstacle_frames - kObstacleFrames + 1) /
                               static_cast<double>(kFrameCount - kObstacleFrames + 1);
    const double k = std::pow(kObstacleMaxFactor, persistence);
    Scale(d, {kSoB}, k);
    Scale(d, {kSoP}, std::sqrt(k));
    Scale(d, {kLGN}, 1.0 / std::sqrt(k));
    ev.obstacle_ahead = true;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "a box-like object in the path ahead in %d of the nine frames (%.1f%% of the view)",
                  f.path_obstacle_frames, 100.0 * f.path_obstacle_area);
    ev.cues.emplace_back(buf);
    ev.scene_objects.emplace_back("box in the path");
  }

  Normalise(d);
  ev.strength = std::clamp(1.0 - NormalisedEntropy(d), 0.0, 1.0);
  ev.environment =
      (f.hazard_any > 0.005 || f.upper_dark_share > 0.45) ? "industrial construction" : "construction";
  if (ev.cues.empty()) ev.cues.emplace_back("no distinctive visual cue (level view, moderate motion)");
  return ev;
}

}  // namespace locomem::agent::local
