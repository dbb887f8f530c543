#include "visual_features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "image_ops.h"

namespace locomem::agent::local {
namespace {

constexpr int kFlowPoints = 25;
constexpr int kFlowWindow = 9;
constexpr int kFlowLevels = 2;
constexpr int kFlowIterations = 10;

struct PairMotion {
  bool ok = false;
  double dy = 0.0;  ///< vertical shift of the scene, pixels
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

PairMotion EstimateMotion(const cv::Mat& a, const cv::Mat& b) {
  PairMotion m;
  const int side = a.cols;
  std::vector<cv::Point2f> pts;
  // Only the global (median) motion is used, so a few dozen well-spread
  // corners and a short LK search suffice; this is the dominant cost of the
  // whole local backend, hence the modest settings.
  cv::goodFeaturesToTrack(a, pts, kFlowPoints, 0.01, std::max(3.0, side / 12.0));
  if (pts.size() >= 8) {
    std::vector<cv::Point2f> next;
    std::vector<unsigned char> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(
        a, b, pts, next, status, err, cv::Size(kFlowWindow, kFlowWindow), kFlowLevels,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, kFlowIterations, 0.05));
    // Robust translation by the median (no RANSAC dependency).
    std::vector<double> dys;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (status[i]) dys.push_back(next[i].y - pts[i].y);
    }
    if (dys.size() >= 6) {
      m.dy = Median(std::move(dys));
      m.ok = true;
      return m;
    }
  }
  // Texture-poor frames: global translation by phase correlation.
  cv::Mat fa, fb;
  a.convertTo(fa, CV_32F);
  b.convertTo(fb, CV_32F);
  double response = 0.0;
  const cv::Point2d shift = cv::phaseCorrelate(fa, fb, cv::noArray(), &response);
  if (response > 0.05) {
    m.dy = shift.y;
    m.ok = true;
  }
  return m;
}

constexpr double kMinObstacleArea = 0.006;  ///< share of the frame
/// Larger than this (a fifth of the frame) is a surface, not an obstacle.
constexpr double kMaxObstacleArea = 0.2;
/// Saturation (of 255) from which a brown/tan pixel is cardboard.
constexpr int kCardboardMinSaturation = 50;
/// Saturation from which any pixel is clearly coloured (not grey floor).
constexpr int kColouredSaturation = 60;

/// Morphological opening of a 0/1 mask by a 2x2 square: keeps the pixels
/// covered by some 2x2 block of ones. Written out because OpenCV's filter
/// set-up costs more than the whole 64x64 operation.
cv::Mat Open2x2(const cv::Mat& mask) {
  const int rows = mask.rows, cols = mask.cols;
  cv::Mat eroded = cv::Mat::zeros(rows, cols, CV_8U), opened = cv::Mat::zeros(rows, cols, CV_8U);
  for (int r = 0; r + 1 < rows; ++r) {
    const unsigned char* a = mask.ptr<unsigned char>(r);
    const unsigned char* b = mask.ptr<unsigned char>(r + 1);
    unsigned char* e = eroded.ptr<unsigned char>(r);
    for (int c = 0; c + 1 < cols; ++c) e[c] = a[c] & a[c + 1] & b[c] & b[c + 1];
  }
  for (int r = 0; r < rows; ++r) {
    const unsigned char* e0 = eroded.ptr<unsigned char>(r);
    const unsigned char* e1 = r > 0 ? eroded.ptr<unsigned char>(r - 1) : e0;
    unsigned char* o = opened.ptr<unsigned char>(r);
    for (int c = 0; c < cols; ++c) {
      const int cl = c > 0 ? c - 1 : c;
      o[c] = e0[c] | e0[cl] | e1[c] | e1[cl];
    }
  }
  return opened;
}

/// Where a box in the path can lie: the lower 70 % of the frame, minus a
/// sixth on each side. It holds every box of plausible size centred in the
/// path (middle third, lower 55 %), and labelling only it halves the work.
cv::Rect PathBand(int side) {
  return {side / 6, side * 3 / 10, side - 2 * (side / 6), side - side * 3 / 10};
}

struct PathObstacle {
  double area = 0.0;            ///< share of the frame; 0 = none
  bool at_bottom_edge = false;  ///< reaches the frame's bottom row
};

/// A box-like object in the walking path of one frame: the largest compact,
/// solid blob of cardboard colour, wholly inside the lower field, centred in
/// its middle third, standing on a plain floor (area 0 when there is none).
///
/// Why these tests: boxes left on walkways are cardboard (a brown/tan of
/// moderate saturation); seen from standing height they are solid, roughly
/// rectangular blobs of bounded size; only what is ahead in the central lower
/// field is in the way of the next steps; and a walking surface (grating,
/// concrete) is grey, so an obstacle stands out from an unsaturated
/// surround, whereas a brown patch among other colours is clutter and a tan
/// region running out of the field is a surface, not a thing in the way.
/// Ladder rails share the hue but are thin or off to the side; hazard
/// stripes are elongated and overhead.
PathObstacle FindPathObstacle(const cv::Mat& cardboard_mask, const cv::Mat& hsv) {
  const int side = cardboard_mask.cols;
  const double frame_area = static_cast<double>(side) * side;
  const cv::Rect band = PathBand(side);
  cv::Mat labels, stats, centroids;
  // Drop isolated pixels (grating glints, JPEG noise) before labelling.
  const cv::Mat opened = Open2x2(cardboard_mask(band));
  const int n = cv::connectedComponentsWithStats(opened, labels, stats, centroids, 8, CV_32S);
  PathObstacle best;
  for (int j = 1; j < n; ++j) {
    const cv::Rect bbox(band.x + stats.at<int>(j, cv::CC_STAT_LEFT),
                        band.y + stats.at<int>(j, cv::CC_STAT_TOP), stats.at<int>(j, cv::CC_STAT_WIDTH),
                        stats.at<int>(j, cv::CC_STAT_HEIGHT));
    const int pixels = stats.at<int>(j, cv::CC_STAT_AREA);
    const double area = pixels / frame_area;
    const double fill = pixels / static_cast<double>(bbox.area());
    const double aspect = bbox.width / static_cast<double>(bbox.height);
    const double cx = (band.x + centroids.at<double>(j, 0)) / side;
    const double cy = (band.y + centroids.at<double>(j, 1)) / side;
    const bool compact = area >= kMinObstacleArea && area <= kMaxObstacleArea && fill >= 0.45 &&
                         aspect >= 0.4 && aspect <= 2.5;
    const bool in_path = cx >= 0.33 && cx <= 0.67 && cy >= 0.45;
    // A region cut by the band's top or sides is larger than the band (a
    // tan floor, a plank across the view): clipping would make it look like
    // a neat rectangle, so it is not an object in the path.
    const bool cut = bbox.x == band.x || bbox.y == band.y || bbox.br().x == band.br().x;
    if (!compact || !in_path || cut || area <= best.area) continue;
    // The surround: the box grown by half its size on each side, minus the box.
    const cv::Rect grown =
        cv::Rect(bbox.x - bbox.width / 2, bbox.y - bbox.height / 2, bbox.width * 2, bbox.height * 2) &
        cv::Rect(0, 0, side, side);
    // A plain floor is grey: few of its pixels are clearly coloured or of the
    // object's own colour (which would make the object part of a surface).
    // One pixel next to the box is its blurred edge, not floor.
    const cv::Rect edge(bbox.x - 1, bbox.y - 1, bbox.width + 2, bbox.height + 2);
    int ring = 0, coloured = 0;
    for (int r = grown.y; r < grown.y + grown.height; ++r) {
      const cv::Vec3b* row = hsv.ptr<cv::Vec3b>(r);
      const unsigned char* card = cardboard_mask.ptr<unsigned char>(r);
      for (int c = grown.x; c < grown.x + grown.width; ++c) {
        if (edge.contains({c, r})) continue;
        ++ring;
        if (row[c][1] >= kColouredSaturation || card[c] != 0) ++coloured;
      }
    }
    if (ring > 0 && coloured < 0.3 * ring) best = {area, bbox.br().y == side};
  }
  return best;
}

}  // namespace

VisualFeatures AnalyseFrames(const Frames& frames, int side) {
  VisualFeatures f;
  std::array<cv::Mat, kFrameCount> gray, small_bgr;
  for (int i = 0; i < kFrameCount; ++i) {
    const cv::Mat& src = frames.frames[static_cast<std::size_t>(i)];
    if (src.empty() || src.channels() != 3) return f;
    Downscale(src, small_bgr[i], side);
    cv::cvtColor(small_bgr[i], gray[i], cv::COLOR_BGR2GRAY);
  }

  // ---- Camera motion ----
  int ok_pairs = 0;
  for (int i = 0; i + 1 < kFrameCount; ++i) {
    const PairMotion m = EstimateMotion(gray[i], gray[i + 1]);
    if (!m.ok) continue;
    ++ok_pairs;
    f.vertical_motion += m.dy / side;
  }
  f.tracked_fraction = ok_pairs / static_cast<double>(kFrameCount - 1);

  // ---- Darkness above, colour, obstacles ----
  const int third = side / 3;
  std::array<PathObstacle, kFrameCount> obstacles{};
  const cv::Rect band = PathBand(side);
  for (int i = 0; i < kFrameCount; ++i) {
    const cv::Rect upper(0, 0, side, third);
    cv::Mat dark;
    cv::compare(gray[i](upper), 50, dark, cv::CMP_LT);
    f.upper_dark_share += cv::countNonZero(dark) / static_cast<double>(upper.area());

    // Colour: hazard yellow and warm saturated colours.
    cv::Mat hsv;
    cv::cvtColor(small_bgr[i], hsv, cv::COLOR_BGR2HSV);
    int yellow_up = 0, yellow = 0, warm = 0, cardboard_pixels = 0;
    cv::Mat cardboard(side, side, CV_8U);
    for (int r = 0; r < side; ++r) {
      const cv::Vec3b* row = hsv.ptr<cv::Vec3b>(r);
      unsigned char* card = cardboard.ptr<unsigned char>(r);
      for (int c = 0; c < side; ++c) {
        const int h = row[c][0], s = row[c][1], v = row[c][2];
        // Brown/tan (OpenCV hue 6-24 of 180), moderately saturated, not dark.
        card[c] = (h >= 6 && h <= 24 && s >= kCardboardMinSaturation && v >= 60) ? 1 : 0;
        if (band.contains({c, r})) cardboard_pixels += card[c];  // where FindPathObstacle looks
        const bool is_yellow = h >= 15 && h <= 35 && s >= 110 && v >= 80;
        if (is_yellow) {
          ++yellow;
          if (r < side / 2) ++yellow_up;
        }
        if ((h <= 8 || h >= 165) && s >= 120 && v >= 60) ++warm;
      }
    }
    const double n = static_cast<double>(side) * side;
    f.hazard_upper += yellow_up / (n / 2.0);
    f.hazard_any += yellow / n;
    f.warm_saturated += warm / n;
    // Most frames hold too little cardboard colour around the path for any
    // box: skip the blob analysis there.
    if (cardboard_pixels >= kMinObstacleArea * n) {
      obstacles[static_cast<std::size_t>(i)] = FindPathObstacle(cardboard, hsv);
    }
  }
  const double k = 1.0 / kFrameCount;
  f.upper_dark_share *= k;
  f.hazard_upper *= k;
  f.hazard_any *= k;
  f.warm_saturated *= k;

  // Something on the bottom edge in most frames it is seen in moves with the
  // worker (boots, knees, a carried load); an obstacle ahead is first seen
  // clear of the bottom edge and reaches it only when close.
  double obstacle_total = 0.0;
  int clear_of_bottom = 0;
  for (const PathObstacle& o : obstacles) {
    if (o.area <= 0.0) continue;
    ++f.path_obstacle_frames;
    obstacle_total += o.area;
    if (!o.at_bottom_edge) ++clear_of_bottom;
  }
  if (2 * clear_of_bottom < f.path_obstacle_frames) f.path_obstacle_frames = 0;
  if (f.path_obstacle_frames > 0) f.path_obstacle_area = obstacle_total / f.path_obstacle_frames;

  f.valid = true;
  return f;
}

}  // namespace locomem::agent::local
