// The frames' direct libjpeg decode gives cv::imdecode's pixels to the bit,
// at every scale, for the JPEG variants a camera or encoder writes; bytes
// libjpeg refuses are an INVALID_ARGUMENT naming libjpeg's reason.
#include "jpeg_decoder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "locomem/agent/frames.h"
#include "support/recording.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using testing::Encode;
using testing::SyntheticGrid;

int ImdecodeFlags(int reduction) {
  const int base = cv::IMREAD_IGNORE_ORIENTATION;
  switch (reduction) {
    case 2:
      return base | cv::IMREAD_REDUCED_COLOR_2;
    case 4:
      return base | cv::IMREAD_REDUCED_COLOR_4;
    case 8:
      return base | cv::IMREAD_REDUCED_COLOR_8;
    default:
      return base | cv::IMREAD_COLOR;
  }
}

/// The number of scales at which the direct decode differs from cv::imdecode.
int ScalesThatDiffer(const std::string& bytes, const std::string& what) {
  int differ = 0;
  for (int reduction : {1, 2, 4, 8}) {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    const cv::Mat reference = cv::imdecode(raw, ImdecodeFlags(reduction));
    auto direct = DecodeJpegBgr(bytes, reduction);
    if (!direct.ok() || !direct->has_value()) {
      ADD_FAILURE() << what << " 1/" << reduction << ": " << direct.status().ToString();
      ++differ;
      continue;
    }
    const cv::Mat& mine = **direct;
    if (mine.size() != reference.size() || mine.type() != reference.type() ||
        cv::norm(mine, reference, cv::NORM_INF) != 0.0) {
      ADD_FAILURE() << what << " 1/" << reduction << " differs from cv::imdecode";
      ++differ;
    }
  }
  return differ;
}

TEST(JpegDecoder, GivesImdecodesPixelsAtEveryScale) {
  for (int seed : {0, 1, 2}) {
    for (int side : {233, 100, 61}) {
      const cv::Mat grid = SyntheticGrid(side, seed, side % 3);
      for (int quality : {95, 75, 40}) {
        for (int progressive : {0, 1}) {
          std::vector<unsigned char> buf;
          ASSERT_TRUE(
              cv::imencode(".jpg", grid, buf,
                           {cv::IMWRITE_JPEG_QUALITY, quality, cv::IMWRITE_JPEG_PROGRESSIVE, progressive}));
          const std::string bytes(buf.begin(), buf.end());
          EXPECT_EQ(
              ScalesThatDiffer(bytes, "seed " + std::to_string(seed) + ", side " + std::to_string(side) +
                                          ", quality " + std::to_string(quality) +
                                          (progressive != 0 ? ", progressive" : "")),
              0);
        }
      }
    }
  }
}

TEST(JpegDecoder, AGreyJpegComesOutAsBgrLikeImdecodes) {
  cv::Mat grey;
  cv::cvtColor(SyntheticGrid(100, 4), grey, cv::COLOR_BGR2GRAY);
  const std::string bytes = Encode(grey, ".jpg");
  EXPECT_EQ(ScalesThatDiffer(bytes, "grey"), 0);
  auto direct = DecodeJpegBgr(bytes, 1);
  ASSERT_TRUE(direct.ok() && direct->has_value());
  EXPECT_EQ((*direct)->type(), CV_8UC3);
}

TEST(JpegDecoder, BytesLibjpegRefusesAreInvalidArgumentWithItsReason) {
  // Every quantisation table (DQT segment) cut out: the header still reads,
  // and libjpeg stops when the decode starts.
  const std::string good = Encode(SyntheticGrid(64, 1), ".jpg");
  std::string broken = good;
  for (std::size_t at = broken.find("\xFF\xDB"); at != std::string::npos; at = broken.find("\xFF\xDB")) {
    const std::size_t length = (static_cast<std::size_t>(static_cast<unsigned char>(broken[at + 2])) << 8) |
                               static_cast<unsigned char>(broken[at + 3]);
    broken.erase(at, length + 2);
  }
  auto r = DecodeJpegBgr(broken, 2);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("libjpeg: "), std::string::npos) << r.status().ToString();
  EXPECT_NE(r.status().message().find("Quantization table"), std::string::npos) << r.status().ToString();
  // Through the frames: the grid is named and nothing crashes.
  auto frames = DecodeGrid(broken);
  ASSERT_FALSE(frames.ok());
  EXPECT_NE(frames.status().message().find("grid is not a decodable JPEG/PNG image (libjpeg: "),
            std::string::npos)
      << frames.status().ToString();
  EXPECT_FALSE(DecodeJpegBgr(good, 3).ok());  // libjpeg scales by 1/1, 1/2, 1/4, 1/8 only here
}

TEST(JpegDecoder, GivesImdecodesPixelsOnTheRecordingsGridsWhenPresent) {
  const auto dataset = locomem::testing::RecordingDir();
  if (!dataset) GTEST_SKIP() << locomem::testing::NoRecordingReason();
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(*dataset / "images")) {
    if (entry.path().extension() != ".jpg" || checked == 40) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ScalesThatDiffer(ss.str(), entry.path().filename().string()), 0);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace locomem::agent
