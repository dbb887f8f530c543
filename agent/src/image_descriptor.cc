#include "image_descriptor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "image_ops.h"

namespace locomem::agent {
namespace {

constexpr int kSide = 48;       // analysis size of each frame (edges and colour)
constexpr int kCells = 3;       // 3x3 spatial cells per frame
constexpr int kOrientBins = 8;  // orientations modulo pi
constexpr int kBands = 3;       // upper / middle / lower band for colour
constexpr int kHues = 12;
constexpr int kEdgeLength = kFrameCount * kCells * kCells * kOrientBins;
constexpr int kColourLength = kBands * kHues + 1;
constexpr float kColourWeight = 0.8f;  // relative to the edge block (both unit length)
/// Saturation x value below this is treated as grey (JPEG noise on metal).
constexpr double kChromaFloor = 0.08;
/// The constant achromatic component of the colour block (see header).
constexpr float kAchromatic = 3.0f;

/// `small_bgr` is the frame at kSide x kSide.
void EdgeLayout(const cv::Mat& small_bgr, float* out) {
  cv::Mat grey, g32, gx, gy;
  cv::cvtColor(small_bgr, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(g32, CV_32F);
  cv::Sobel(g32, gx, CV_32F, 1, 0);
  cv::Sobel(g32, gy, CV_32F, 0, 1);
  // Vectorised polar conversion (OpenCV's fast atan, ~0.3 degree accuracy,
  // far finer than the 22.5 degree bins) instead of atan2 per pixel.
  cv::Mat mag, ang;
  cv::cartToPolar(gx, gy, mag, ang, /*angleInDegrees=*/false);
  constexpr int cell = kSide / kCells;
  for (int cy = 0; cy < kCells; ++cy) {
    for (int cx = 0; cx < kCells; ++cx) {
      std::array<double, kOrientBins> h{};
      for (int y = cy * cell; y < (cy + 1) * cell; ++y) {
        const float* rm = mag.ptr<float>(y);
        const float* ra = ang.ptr<float>(y);
        for (int x = cx * cell; x < (cx + 1) * cell; ++x) {
          double a = ra[x];
          if (a >= CV_PI) a -= CV_PI;  // an edge and its opposite are the same edge
          const int b = std::clamp(static_cast<int>(a / CV_PI * kOrientBins), 0, kOrientBins - 1);
          h[static_cast<std::size_t>(b)] += rm[x];
        }
      }
      double total = 0.0;
      for (double v : h) total += v;
      for (int b = 0; b < kOrientBins; ++b) {
        *out++ = static_cast<float>(std::sqrt(h[static_cast<std::size_t>(b)] / (total + 1e-6)));
      }
    }
  }
}

/// `small_bgr` is the frame at kSide x kSide.
void AddColour(const cv::Mat& small_bgr, float* hist) {
  cv::Mat hsv;
  cv::cvtColor(small_bgr, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < kSide; ++y) {
    const cv::Vec3b* row = hsv.ptr<cv::Vec3b>(y);
    const int band = y * kBands / kSide;
    for (int x = 0; x < kSide; ++x) {
      const double chroma = (row[x][1] / 255.0) * (row[x][2] / 255.0) - kChromaFloor;
      if (chroma <= 0.0) continue;
      const int hue = std::min(kHues - 1, row[x][0] * kHues / 180);
      hist[band * kHues + hue] += static_cast<float>(chroma);
    }
  }
}

void Normalise(float* v, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += static_cast<double>(v[i]) * v[i];
  if (s <= 0.0) return;
  const auto inv = static_cast<float>(1.0 / std::sqrt(s));
  for (int i = 0; i < n; ++i) v[i] *= inv;
}

}  // namespace

int PlaceDescriptorLength() {
  return kEdgeLength + kColourLength;
}

std::vector<float> PlaceDescriptor(const Frames& frames) {
  std::vector<float> d(static_cast<std::size_t>(PlaceDescriptorLength()), 0.0f);
  float* edges = d.data();
  float* colour = d.data() + kEdgeLength;
  for (int i = 0; i < kFrameCount; ++i) {
    cv::Mat small;
    Downscale(frames.frames[static_cast<std::size_t>(i)], small, kSide);
    EdgeLayout(small, edges + i * kCells * kCells * kOrientBins);
    AddColour(small, colour);
  }
  double mean = 0.0;
  for (int i = 0; i < kEdgeLength; ++i) mean += edges[i];
  mean /= kEdgeLength;
  for (int i = 0; i < kEdgeLength; ++i) edges[i] -= static_cast<float>(mean);
  Normalise(edges, kEdgeLength);
  for (int i = 0; i < kColourLength - 1; ++i) colour[i] = std::sqrt(colour[i]);
  colour[kColourLength - 1] = kAchromatic;
  Normalise(colour, kColourLength);
  for (int i = 0; i < kColourLength; ++i) colour[i] *= kColourWeight;
  Normalise(d.data(), PlaceDescriptorLength());
  return d;
}

}  // namespace locomem::agent
