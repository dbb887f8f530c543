#include "synthetic_frames.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace locomem::agent::testing {

cv::Mat SyntheticFrame(int i, int width, int height, int seed) {
  cv::Mat m(
      height, width, CV_8UC3,
      cv::Scalar((40 + 20 * i + 37 * seed) % 256, (90 + 11 * i + 53 * seed) % 256, (160 + 7 * seed) % 256));
  const int y = (height / 10) * (1 + i % 8);
  cv::rectangle(m, cv::Rect(width / 8, y, width * 3 / 4, std::max(2, height / 12)), cv::Scalar(250, 250, 250),
                cv::FILLED);
  cv::circle(m, cv::Point(width / 2, height / 2), std::max(3, width / 6),
             cv::Scalar(10, 10 + 20 * seed % 200, 10), 3);
  return m;
}

cv::Mat SyntheticGrid(int frame_side, int seed, int extra) {
  const int side = frame_side * 3 + extra;
  cv::Mat grid(side, side, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      SyntheticFrame(r * 3 + c, frame_side, frame_side, seed)
          .copyTo(grid(cv::Rect(c * frame_side + (c * extra) / 3, r * frame_side + (r * extra) / 3,
                                frame_side, frame_side)));
    }
  }
  return grid;
}

std::string Encode(const cv::Mat& img, const std::string& ext) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(ext, img, buf));
  return std::string(buf.begin(), buf.end());
}

std::vector<std::string> SyntheticFrameBytes(int side, const std::string& ext, int seed) {
  std::vector<std::string> out;
  for (int i = 0; i < 9; ++i) out.push_back(Encode(SyntheticFrame(i, side, side, seed), ext));
  return out;
}

Frames SyntheticFrames(int seed) {
  auto f = DecodeGrid(Encode(SyntheticGrid(96, seed)));
  EXPECT_TRUE(f.ok()) << f.status().ToString();
  return f.ok() ? std::move(f).value() : Frames{};
}

}  // namespace locomem::agent::testing
