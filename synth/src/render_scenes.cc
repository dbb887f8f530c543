// Ground-level scenes: walking, low spaces, sitting/standing, obstacles, stairs.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "render_internal.h"

namespace locomem::synth::internal {
namespace {

double Smooth(double t) {
  return t * t * (3.0 - 2.0 * t);
}
int I(double v) {
  return static_cast<int>(std::lround(v));
}

}  // namespace

void DrawLevelGround(cv::Mat& img, const Look& look, double t) {
  const double cx = img.cols / 2.0 + look.jitter_x;
  const double horizon = img.rows * 0.42;
  DrawWalls(img, look, horizon, cx);
  DrawFloor(img, look, t * look.speed * 1.4, horizon, cx);
}

void DrawLowSpace(cv::Mat& img, const Look& look, double t) {
  // Camera pitches down while ducking: the whole scene slides up in the image
  // and the beam in the upper field grows as the worker moves under it.
  const double cx = img.cols / 2.0 + look.jitter_x;
  const double pitch = 55.0 * Smooth(t) * look.speed;
  const double horizon = img.rows * 0.50 - pitch;
  DrawWalls(img, look, horizon, cx);
  DrawFloor(img, look, t * 0.6, horizon, cx);
  const double beam_bottom = img.rows * 0.34 + 25.0 * t - pitch;
  cv::rectangle(img, cv::Point(0, 0), cv::Point(img.cols, std::max(I(beam_bottom), 0)), look.ceiling,
                cv::FILLED);
  const cv::Scalar steel = Shade(look.accent, 0.55);
  const double flange = 10.0 + 8.0 * t;
  cv::rectangle(img, cv::Point(0, I(beam_bottom - flange)), cv::Point(img.cols, I(beam_bottom)), steel,
                cv::FILLED);
  // Service pipes hanging from the low ceiling.
  for (int p = 0; p < 3; ++p) {
    const int y = I(beam_bottom - flange - 14.0 - p * 16.0);
    if (y > 2)
      cv::line(img, cv::Point(0, y), cv::Point(img.cols, y), Shade(look.ceiling, 1.5), 4, cv::LINE_AA);
  }
}

void DrawSitStand(cv::Mat& img, const Look& look, double t, bool sitting_down) {
  // Sitting: the camera drops, so the scene moves up in the image; standing
  // up is the reverse. A bench in the lower field makes the motion visible.
  const double cx = img.cols / 2.0 + look.jitter_x;
  const double drop = 75.0 * Smooth(sitting_down ? t : 1.0 - t) * look.speed;
  const double horizon = img.rows * 0.45 - drop;
  DrawWalls(img, look, horizon, cx);
  DrawFloor(img, look, 0.1 * t, horizon, cx);
  const double top = img.rows * 0.80 - drop * 1.3;
  const cv::Scalar wood = Shade(look.accent, 0.8);
  cv::rectangle(img, cv::Point(I(cx - 80), I(top)), cv::Point(I(cx + 80), I(top + 14)), wood, cv::FILLED);
  cv::rectangle(img, cv::Point(I(cx - 80), I(top + 14)), cv::Point(I(cx + 80), I(top + 22)), Shade(wood, 0.6),
                cv::FILLED);
  cv::rectangle(img, cv::Point(I(cx - 70), I(top + 22)), cv::Point(I(cx - 60), I(top + 80)), Shade(wood, 0.5),
                cv::FILLED);
  cv::rectangle(img, cv::Point(I(cx + 60), I(top + 22)), cv::Point(I(cx + 70), I(top + 80)), Shade(wood, 0.5),
                cv::FILLED);
}

void DrawObstacle(cv::Mat& img, const Look& look, double t, bool pipe) {
  // Approaching an obstacle in the lower field: it grows and slides down
  // until the worker steps over it.
  const double cx = img.cols / 2.0 + look.jitter_x;
  const double horizon = img.rows * 0.40;
  DrawWalls(img, look, horizon, cx);
  DrawFloor(img, look, t * look.speed, horizon, cx);
  const double scale = 1.0 + 1.4 * t * look.speed;
  const double y = img.rows * 0.62 + 60.0 * t * look.speed;
  if (pipe) {
    const double r = 7.0 * scale;
    cv::rectangle(img, cv::Point(0, I(y - r)), cv::Point(img.cols, I(y + r)), look.accent, cv::FILLED);
    cv::line(img, cv::Point(0, I(y - r * 0.4)), cv::Point(img.cols, I(y - r * 0.4)), Shade(look.accent, 1.6),
             std::max(1, I(r * 0.3)), cv::LINE_AA);
    cv::line(img, cv::Point(0, I(y + r)), cv::Point(img.cols, I(y + r)), Shade(look.floor, 0.4), 2,
             cv::LINE_AA);
  } else {
    const double hw = 32.0 * scale;
    const double hh = 22.0 * scale;
    const double depth = 10.0 * scale;
    const cv::Scalar card = Shade(look.accent, 0.9);
    cv::Point top_face[4] = {cv::Point(I(cx - hw), I(y - hh)), cv::Point(I(cx + hw), I(y - hh)),
                             cv::Point(I(cx + hw * 0.8), I(y - hh - depth)),
                             cv::Point(I(cx - hw * 0.8), I(y - hh - depth))};
    cv::fillConvexPoly(img, top_face, 4, Shade(card, 1.3), cv::LINE_AA);
    cv::rectangle(img, cv::Point(I(cx - hw), I(y - hh)), cv::Point(I(cx + hw), I(y + hh)), card, cv::FILLED);
    cv::line(img, cv::Point(I(cx - hw), I(y)), cv::Point(I(cx + hw), I(y)), Shade(card, 0.6), 2, cv::LINE_AA);
  }
}

void DrawStairs(cv::Mat& img, const Look& look, double t, bool up) {
  const double cx = img.cols / 2.0 + look.jitter_x;
  const int w = img.cols;
  const int h = img.rows;
  img.setTo(look.wall);
  const cv::Scalar tread = look.floor;
  const cv::Scalar riser = Shade(look.floor, 0.75);
  const cv::Scalar nosing = Shade(look.floor, 0.45);
  // Step edges: spacing shrinks with distance. Ascending, the flight rises
  // in front (edges above mid-frame) and flows down as the camera climbs;
  // descending, the camera looks down the flight and edges flow up.
  const double phase = std::fmod(t * look.speed * 1.2, 1.0);
  for (int k = -1; k < 14; ++k) {
    const double d = k + (up ? phase : -phase) + 1.0;
    if (d <= 0.2) continue;
    const double spacing = 70.0 / d;
    double y0;
    if (up) {
      y0 = h - 30.0 * d - 8.0 * d * d + 90.0 * phase;
    } else {
      y0 = h * 0.35 + 120.0 / (d + 0.5) + 18.0 * d - 60.0 * phase;
    }
    const double half = (w * 0.55) / std::sqrt(d);
    const cv::Point a(static_cast<int>(cx - half), static_cast<int>(y0));
    const cv::Point b(static_cast<int>(cx + half), static_cast<int>(y0 + spacing * 0.45));
    cv::rectangle(img, a, b, up ? riser : tread, cv::FILLED);
    cv::rectangle(img, cv::Point(a.x, b.y), cv::Point(b.x, static_cast<int>(y0 + spacing)),
                  up ? tread : riser, cv::FILLED);
    cv::line(img, a, cv::Point(b.x, a.y), nosing, 2, cv::LINE_AA);
  }
  // Handrail: rising to the right when ascending, falling when descending.
  const cv::Point r0(static_cast<int>(cx + 85), up ? h : static_cast<int>(h * 0.2));
  const cv::Point r1(static_cast<int>(cx + 40), up ? static_cast<int>(h * 0.15) : h);
  cv::line(img, r0, r1, look.accent, 5, cv::LINE_AA);
}

}  // namespace locomem::synth::internal
