#include "locomem/agent/place_descriptor.h"

#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "image_ops.h"

namespace locomem::agent {
namespace {

constexpr int kHogSide = 32;
constexpr int kHogLength = 324;  // 9 blocks x 4 cells x 9 orientations
constexpr int kLayoutSide = 4;
constexpr int kChromaLength = kLayoutSide * kLayoutSide * 2;
constexpr int kLumaLength = kLayoutSide * kLayoutSide;
static_assert(kHogLength + kChromaLength + kLumaLength == kPlaceFrameLength);
constexpr float kChromaWeight = 0.5f;
constexpr float kLumaWeight = 0.3f;

void Normalise(float* v, int n) {
  double sq = 0.0;
  for (int i = 0; i < n; ++i) sq += static_cast<double>(v[i]) * v[i];
  if (sq <= 1e-20) return;
  const auto inv = static_cast<float>(1.0 / std::sqrt(sq));
  for (int i = 0; i < n; ++i) v[i] *= inv;
}

/// Mean-centres and unit-normalises v in place (all zero stays all zero).
void CentreAndNormalise(float* v, int n) {
  const double mean = std::accumulate(v, v + n, 0.0) / n;
  for (int i = 0; i < n; ++i) v[i] = static_cast<float>(v[i] - mean);
  Normalise(v, n);
}

cv::Mat AsBgr(const cv::Mat& frame) {
  if (frame.channels() == 3) return frame;
  cv::Mat bgr;
  cv::cvtColor(frame, bgr, frame.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  return bgr;
}

void DescribeFrame(const cv::HOGDescriptor& hog, const cv::Mat& frame, float* out) {
  const cv::Mat bgr = AsBgr(frame);
  cv::Mat small, grey;
  Downscale(bgr, small, kHogSide);
  cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
  std::vector<float> h;
  hog.compute(grey, h);
  for (int i = 0; i < kHogLength; ++i) out[i] = std::sqrt(std::max(0.0f, h[static_cast<std::size_t>(i)]));
  CentreAndNormalise(out, kHogLength);

  cv::Mat cells, lab;
  cv::resize(bgr, cells, cv::Size(kLayoutSide, kLayoutSide), 0, 0, cv::INTER_AREA);
  cv::cvtColor(cells, lab, cv::COLOR_BGR2Lab);
  float* chroma = out + kHogLength;
  float* luma = chroma + kChromaLength;
  int c = 0, l = 0;
  for (int y = 0; y < kLayoutSide; ++y) {
    const auto* row = lab.ptr<cv::Vec3b>(y);
    for (int x = 0; x < kLayoutSide; ++x) {
      luma[l++] = row[x][0];
      chroma[c++] = row[x][1];
      chroma[c++] = row[x][2];
    }
  }
  CentreAndNormalise(chroma, kChromaLength);
  CentreAndNormalise(luma, kLumaLength);
  for (int i = 0; i < kChromaLength; ++i) chroma[i] *= kChromaWeight;
  for (int i = 0; i < kLumaLength; ++i) luma[i] *= kLumaWeight;
  Normalise(out, kPlaceFrameLength);
}

}  // namespace

std::vector<float> DescribeFrameSet(const Frames& frames) {
  const cv::HOGDescriptor hog(cv::Size(kHogSide, kHogSide), cv::Size(16, 16), cv::Size(8, 8), cv::Size(8, 8),
                              9);
  std::vector<float> set(static_cast<std::size_t>(kFrameCount * kPlaceFrameLength), 0.0f);
  for (int i = 0; i < kFrameCount; ++i) {
    DescribeFrame(hog, frames.frames[static_cast<std::size_t>(i)], set.data() + i * kPlaceFrameLength);
  }
  return set;
}

void WarmUpPlaceDescriptor() {
  Frames blank;
  for (cv::Mat& f : blank.frames) f = cv::Mat(48, 48, CV_8UC3, cv::Scalar(90, 100, 110));
  (void)DescribeFrameSet(blank);
}

std::vector<float> PoolFrameSet(std::span<const float> frame_set) {
  if (frame_set.empty() || frame_set.size() % kFrameCount != 0) return {};
  const std::size_t dim = frame_set.size() / kFrameCount;
  std::vector<float> pooled(dim, 0.0f);
  for (std::size_t f = 0; f < static_cast<std::size_t>(kFrameCount); ++f) {
    for (std::size_t k = 0; k < dim; ++k) pooled[k] += frame_set[f * dim + k];
  }
  Normalise(pooled.data(), static_cast<int>(dim));
  return pooled;
}

}  // namespace locomem::agent
