// Shared drawing primitives and the per-event frame sequence.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "locomem/synth/synth.h"
#include "render_internal.h"

namespace locomem::synth {
namespace internal {

namespace {
double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
cv::Scalar RandomColour(std::mt19937_64& rng, double lo, double hi) {
  return {Uniform(rng, lo, hi), Uniform(rng, lo, hi), Uniform(rng, lo, hi)};
}
}  // namespace

Look MakeLook(std::mt19937_64& rng) {
  Look look;
  // Concrete-grey floors and walls with a tint; saturated safety colours for
  // ladders and obstacles, as on a real site.
  const double grey = Uniform(rng, 90, 150);
  look.floor = cv::Scalar(grey, grey, grey) + RandomColour(rng, -15, 15);
  const double wall = Uniform(rng, 140, 200);
  look.wall = cv::Scalar(wall, wall, wall) + RandomColour(rng, -20, 20);
  static constexpr double kAccents[][3] = {{0, 200, 255}, {0, 120, 240}, {40, 40, 200}, {200, 160, 40}};
  const auto& a = kAccents[std::uniform_int_distribution<int>(0, 3)(rng)];
  look.accent = cv::Scalar(a[0], a[1], a[2]) + RandomColour(rng, -25, 25);
  const double ceil = Uniform(rng, 60, 110);
  look.ceiling = cv::Scalar(ceil, ceil, ceil);
  look.jitter_x = Uniform(rng, -12, 12);
  look.speed = Uniform(rng, 0.8, 1.25);
  look.noise = Uniform(rng, 2, 5);
  return look;
}

cv::Scalar Shade(const cv::Scalar& c, double factor) {
  return {std::clamp(c[0] * factor, 0.0, 255.0), std::clamp(c[1] * factor, 0.0, 255.0),
          std::clamp(c[2] * factor, 0.0, 255.0)};
}

void Finish(cv::Mat& frame, std::mt19937_64& rng, double sigma) {
  cv::GaussianBlur(frame, frame, cv::Size(3, 3), 0.8);
  cv::Mat noise(frame.size(), CV_16SC3);
  // cv::randn uses OpenCV's global RNG; seed a local one for determinism.
  cv::RNG local(rng());
  local.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
  cv::Mat wide;
  frame.convertTo(wide, CV_16SC3);
  wide += noise;
  wide.convertTo(frame, CV_8UC3);
}

void DrawFloor(cv::Mat& img, const Look& look, double advance, double horizon, double center_x) {
  const int w = img.cols;
  const int h = img.rows;
  const int top = std::clamp(static_cast<int>(horizon), 0, h);
  cv::rectangle(img, cv::Point(0, top), cv::Point(w, h), look.floor, cv::FILLED);
  if (top >= h) return;
  const cv::Scalar line = Shade(look.floor, 0.65);
  // Longitudinal joints converge on the vanishing point.
  for (int i = -6; i <= 6; ++i) {
    const cv::Point vp(static_cast<int>(center_x), top);
    const cv::Point bottom(static_cast<int>(center_x + i * w * 0.28), h + h / 2);
    cv::line(img, vp, bottom, line, 1, cv::LINE_AA);
  }
  // Transverse joints at depths z = 1..; y = horizon + f / (z - advance):
  // moving forward (advance grows) makes them flow down and spread apart.
  const double f = (h - top) * 1.2;
  for (int k = 1; k < 40; ++k) {
    const double z = k * 0.7 - std::fmod(advance, 0.7) + 0.35;
    if (z <= 0.05) continue;
    const double y = top + f / z * 0.5;
    if (y > h + 2) continue;
    if (y < top + 1) break;
    cv::line(img, cv::Point(0, static_cast<int>(y)), cv::Point(w, static_cast<int>(y)), line, 1, cv::LINE_AA);
  }
}

void DrawWalls(cv::Mat& img, const Look& look, double horizon, double center_x) {
  const int w = img.cols;
  const int top = static_cast<int>(horizon);
  cv::rectangle(img, cv::Point(0, 0), cv::Point(w, std::max(top, 0)), look.wall, cv::FILLED);
  // A column and a door frame give the scene some texture to track.
  const cv::Scalar edge = Shade(look.wall, 0.7);
  cv::rectangle(img, cv::Point(static_cast<int>(center_x - 70), top - 60),
                cv::Point(static_cast<int>(center_x - 45), top), edge, cv::FILLED);
  cv::rectangle(img, cv::Point(static_cast<int>(center_x + 30), top - 80),
                cv::Point(static_cast<int>(center_x + 75), top), Shade(look.wall, 0.8), 2);
}

}  // namespace internal

std::vector<cv::Mat> RenderFrames(Mode mode, std::uint64_t seed) {
  using namespace internal;
  std::mt19937_64 rng(seed);
  const Look look = MakeLook(rng);
  std::vector<cv::Mat> frames;
  frames.reserve(9);
  for (int k = 0; k < 9; ++k) {
    const double t = k / 8.0;
    cv::Mat img(kFrameSide, kFrameSide, CV_8UC3, look.wall);
    switch (mode) {
      case Mode::kLevelGround:
        DrawLevelGround(img, look, t);
        break;
      case Mode::kVerticalLadderUp:
        DrawVerticalLadder(img, look, t, true);
        break;
      case Mode::kVerticalLadderDown:
        DrawVerticalLadder(img, look, t, false);
        break;
      case Mode::kConstructionLadderUp:
        DrawConstructionLadder(img, look, t, true);
        break;
      case Mode::kConstructionLadderDown:
        DrawConstructionLadder(img, look, t, false);
        break;
      case Mode::kStairAscension:
        DrawStairs(img, look, t, true);
        break;
      case Mode::kStairDescension:
        DrawStairs(img, look, t, false);
        break;
      case Mode::kLowSpace:
        DrawLowSpace(img, look, t);
        break;
      case Mode::kSittingDown:
        DrawSitStand(img, look, t, true);
        break;
      case Mode::kStandingUp:
        DrawSitStand(img, look, t, false);
        break;
      case Mode::kSteppingOverBox:
        DrawObstacle(img, look, t, false);
        break;
      case Mode::kSteppingOverPipe:
        DrawObstacle(img, look, t, true);
        break;
    }
    Finish(img, rng, look.noise);
    frames.push_back(std::move(img));
  }
  return frames;
}

cv::Mat TileGrid(const std::vector<cv::Mat>& frames) {
  using namespace internal;
  cv::Mat grid(kGridSide, kGridSide, CV_8UC3, cv::Scalar::all(0));
  for (std::size_t i = 0; i < frames.size() && i < 9; ++i) {
    const int r = static_cast<int>(i) / 3;
    const int c = static_cast<int>(i) % 3;
    frames[i].copyTo(grid(cv::Rect(c * kFrameSide, r * kFrameSide, kFrameSide, kFrameSide)));
  }
  return grid;
}

}  // namespace locomem::synth
