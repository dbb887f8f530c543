// Private drawing helpers of the synthetic renderer (not installed).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "locomem/modes.h"

namespace locomem::synth::internal {

inline constexpr int kFrameSide = 233;
inline constexpr int kGridSide = 700;

/// Per-event visual variety drawn once from the event seed.
struct Look {
  cv::Scalar floor;
  cv::Scalar wall;
  cv::Scalar accent;  ///< ladder / obstacle colour
  cv::Scalar ceiling;
  double jitter_x = 0.0;  ///< small lateral camera offset, pixels
  double speed = 1.0;     ///< how far the camera moves over the nine frames
  double noise = 6.0;     ///< sensor noise sigma
};

Look MakeLook(std::mt19937_64& rng);
cv::Scalar Shade(const cv::Scalar& c, double factor);
/// Adds Gaussian sensor noise and a slight blur (so JPEG stays realistic).
void Finish(cv::Mat& frame, std::mt19937_64& rng, double sigma);

/// Floor with converging tile lines; `advance` moves the camera forward
/// (horizontal lines flow toward the viewer), `horizon` is the horizon row.
void DrawFloor(cv::Mat& img, const Look& look, double advance, double horizon, double center_x);
/// Side walls meeting the floor at the horizon.
void DrawWalls(cv::Mat& img, const Look& look, double horizon, double center_x);

// Scenes: frame k of 9, t = k / 8 in [0, 1].
void DrawLevelGround(cv::Mat& img, const Look& look, double t);
void DrawVerticalLadder(cv::Mat& img, const Look& look, double t, bool up);
void DrawConstructionLadder(cv::Mat& img, const Look& look, double t, bool up);
void DrawStairs(cv::Mat& img, const Look& look, double t, bool up);
void DrawLowSpace(cv::Mat& img, const Look& look, double t);
void DrawSitStand(cv::Mat& img, const Look& look, double t, bool sitting_down);
void DrawObstacle(cv::Mat& img, const Look& look, double t, bool pipe);

}  // namespace locomem::synth::internal
