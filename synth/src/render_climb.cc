// Ladder scenes: vertical (fixed) ladders and construction A-frame ladders.
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "render_internal.h"

namespace locomem::synth::internal {
namespace {
int I(double v) {
  return static_cast<int>(std::lround(v));
}
}  // namespace

void DrawVerticalLadder(cv::Mat& img, const Look& look, double t, bool up) {
  // Facing a wall-mounted ladder: repeated horizontal rungs between two
  // rails. Climbing up moves the camera up, so the rungs shift DOWN across
  // the nine frames; climbing down shifts them up.
  const double cx = img.cols / 2.0 + look.jitter_x;
  img.setTo(look.wall);
  const double spacing = 34.0;
  const double shift = (up ? 1.0 : -1.0) * t * look.speed * 80.0;
  // Wall panel joints move with the rungs (the whole view shifts).
  for (double y = std::fmod(shift, 58.0) - 58.0; y < img.rows; y += 58.0) {
    cv::line(img, cv::Point(0, I(y)), cv::Point(img.cols, I(y)), Shade(look.wall, 0.85), 1);
  }
  const cv::Scalar steel = Shade(look.accent, 0.9);
  cv::rectangle(img, cv::Point(I(cx - 52), 0), cv::Point(I(cx - 42), img.rows), steel, cv::FILLED);
  cv::rectangle(img, cv::Point(I(cx + 42), 0), cv::Point(I(cx + 52), img.rows), steel, cv::FILLED);
  const double first = std::fmod(shift, spacing) - spacing;
  for (double y = first; y < img.rows + spacing; y += spacing) {
    cv::rectangle(img, cv::Point(I(cx - 42), I(y)), cv::Point(I(cx + 42), I(y + 5)), Shade(steel, 1.2),
                  cv::FILLED);
    cv::line(img, cv::Point(I(cx - 42), I(y + 6)), cv::Point(I(cx + 42), I(y + 6)), Shade(look.wall, 0.5), 1);
  }
}

void DrawConstructionLadder(cv::Mat& img, const Look& look, double t, bool up) {
  // A-frame step ladder: rails converge toward the top, flat treads. Going
  // up, the treads shift down and the ground falls out of the lower field;
  // going down, the camera looks down at the treads and the floor rises in.
  const double cx = img.cols / 2.0 + look.jitter_x;
  img.setTo(look.wall);
  const double motion = t * look.speed * 70.0;
  const double ground = up ? img.rows * 0.82 + motion : img.rows * 1.05 - motion;
  cv::rectangle(img, cv::Point(0, I(ground)), cv::Point(img.cols, img.rows), look.floor, cv::FILLED);
  const cv::Scalar rail = look.accent;
  const double top_y = -40.0 + (up ? motion : -motion);
  const double bottom_y = img.rows + 60.0 + (up ? motion : -motion);
  auto rail_x = [&](double y, double side) {
    const double frac = (y - top_y) / (bottom_y - top_y);
    return cx + side * (28.0 + 62.0 * frac);
  };
  for (double side : {-1.0, 1.0}) {
    cv::line(img, cv::Point(I(rail_x(top_y, side)), I(top_y)),
             cv::Point(I(rail_x(bottom_y, side)), I(bottom_y)), rail, 9, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(I(cx - 34), I(top_y)), cv::Point(I(cx + 34), I(top_y + 16)), Shade(rail, 0.7),
                cv::FILLED);  // top cap
  for (double y = top_y + 40.0; y < bottom_y; y += 42.0) {
    const double l = rail_x(y, -1.0);
    const double r = rail_x(y, 1.0);
    cv::rectangle(img, cv::Point(I(l), I(y)), cv::Point(I(r), I(y + 9)), Shade(rail, 0.8), cv::FILLED);
    cv::line(img, cv::Point(I(l), I(y)), cv::Point(I(r), I(y)), Shade(rail, 1.3), 2, cv::LINE_AA);
  }
}

}  // namespace locomem::synth::internal
