// Decoding of 3x3 grids and of nine frames, and rejection of bad images.
#include "locomem/agent/frames.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "locomem/agent/image_threads.h"
#include "support/recording.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using testing::Encode;
using testing::SyntheticFrame;
using testing::SyntheticFrameBytes;
using testing::SyntheticGrid;

FrameLimits FullResolution() {
  FrameLimits l;
  l.working_side = 0;
  return l;
}

TEST(FramesTest, DecodesA700x700JpegGridInto233PixelFrames) {
  // 700 = 3 * 233 + 1: the dataset's grids.
  const cv::Mat grid = SyntheticGrid(233, 1, 1);
  ASSERT_EQ(grid.cols, 700);
  auto f = DecodeGrid(Encode(grid, ".jpg"), FullResolution());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_TRUE(f->from_grid);
  EXPECT_FALSE(f->reduced());
  ASSERT_EQ(f->encoded.size(), 1u);
  for (const cv::Mat& m : f->frames) {
    EXPECT_EQ(m.cols, 233);
    EXPECT_EQ(m.rows, 233);
    EXPECT_EQ(m.type(), CV_8UC3);
  }
}

TEST(FramesTest, JpegGridIsDecodedAtTheCoarsestScaleThatKeepsTheWorkingSide) {
  const cv::Mat grid = SyntheticGrid(233, 1, 1);
  const std::string bytes = Encode(grid, ".jpg");
  auto full = DecodeGrid(bytes, FullResolution());
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  // Default working side 96: 233 / 2 = 116 >= 96 but 233 / 4 < 96.
  auto half = DecodeGrid(bytes);
  ASSERT_TRUE(half.ok()) << half.status().ToString();
  EXPECT_TRUE(half->reduced());
  EXPECT_EQ(half->frame_width(), 116);
  EXPECT_EQ(half->frame_height(), 116);
  EXPECT_EQ(half->source_frame_width, 233);
  EXPECT_EQ(half->source_frame_height, 233);
  ASSERT_EQ(half->encoded.size(), 1u);
  EXPECT_EQ(half->encoded[0], bytes);  // the original bytes are kept for an LLM
  // The reduced frames are the full frames, smaller: same content, not a crop.
  for (int i = 0; i < 9; ++i) {
    cv::Mat shrunk;
    cv::resize(full->frames[static_cast<std::size_t>(i)], shrunk, cv::Size(116, 116), 0, 0, cv::INTER_AREA);
    EXPECT_LT(cv::norm(shrunk, half->frames[static_cast<std::size_t>(i)], cv::NORM_L1) / (116.0 * 116 * 3),
              6.0)
        << "frame " << i;
  }
  FrameLimits small;
  small.working_side = 48;  // 233 / 4 = 58 >= 48
  auto quarter = DecodeGrid(bytes, small);
  ASSERT_TRUE(quarter.ok());
  EXPECT_EQ(quarter->frame_width(), 58);
}

TEST(FramesTest, PngFramesAreNotReducedAndAMixOfPngAndJpegFramesSharesOneSize) {
  auto png = DecodeFrames(SyntheticFrameBytes(240, ".png", 3));
  ASSERT_TRUE(png.ok()) << png.status().ToString();
  EXPECT_EQ(png->frame_width(), 240);
  EXPECT_FALSE(png->reduced());
  std::vector<std::string> mixed = SyntheticFrameBytes(240, ".jpg", 3);
  mixed[4] = SyntheticFrameBytes(240, ".png", 3)[4];
  auto m = DecodeFrames(mixed);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->frame_width(), 120);
  for (const cv::Mat& f : m->frames) EXPECT_EQ(f.size(), m->frames[0].size());
  EXPECT_EQ(m->source_frame_width, 240);
}

TEST(FramesTest, SizeLimitsApplyToTheImageAsReceivedNotTheReducedCopy) {
  FrameLimits l;
  l.min_side = 100;
  // 3 * 120 px: tiles of 120 px pass min_side 100 although they decode to 60 px.
  auto ok = DecodeGrid(Encode(SyntheticGrid(120, 1, 0), ".jpg"), l);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->source_frame_width, 120);
  l.min_side = 130;
  auto refused = DecodeGrid(Encode(SyntheticGrid(120, 1, 0), ".jpg"), l);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("120x120"), std::string::npos) << refused.status().message();
}

TEST(FramesTest, GridTilesAreInRowMajorOrder) {
  const cv::Mat grid = SyntheticGrid(64, 2);
  auto f = DecodeGrid(Encode(grid, ".png"));  // lossless: exact pixels
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  for (int i = 0; i < 9; ++i) {
    const cv::Mat expected = SyntheticFrame(i, 64, 64, 2);
    EXPECT_EQ(cv::norm(f->frames[static_cast<std::size_t>(i)], expected, cv::NORM_INF), 0.0) << "frame " << i;
  }
}

TEST(FramesTest, DecodesNinePngFramesAndComposesThemIntoAGrid) {
  auto f = DecodeFrames(SyntheticFrameBytes(80, ".png", 3));
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_FALSE(f->from_grid);
  EXPECT_EQ(f->encoded.size(), 9u);
  EXPECT_EQ(f->frame_width(), 80);
  const cv::Mat grid = ComposeGrid(*f);
  ASSERT_EQ(grid.cols, 240);
  ASSERT_EQ(grid.rows, 240);
  auto again = DecodeGrid(Encode(grid, ".png"));
  ASSERT_TRUE(again.ok());
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(cv::norm(again->frames[static_cast<std::size_t>(i)], f->frames[static_cast<std::size_t>(i)],
                       cv::NORM_INF),
              0.0);
  }
}

TEST(FramesTest, NineJpegFramesDecode) {
  auto f = DecodeFrames(SyntheticFrameBytes(64, ".jpg"));
  ASSERT_TRUE(f.ok()) << f.status().ToString();
}

TEST(FramesTest, RejectsWrongFrameCounts) {
  auto frames = SyntheticFrameBytes(48);
  frames.push_back(frames[0]);
  auto r = DecodeFrames(frames);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message(), "expected 9 frames, got 10");
  frames.resize(8);
  EXPECT_EQ(DecodeFrames(frames).status().message(), "expected 9 frames, got 8");
  EXPECT_EQ(DecodeFrames({}).status().message(), "expected 9 frames, got 0");
}

TEST(FramesTest, NamesTheUndecodableFrame) {
  auto frames = SyntheticFrameBytes(48);
  frames[3] = "this is not an image at all";
  auto r = DecodeFrames(frames);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("frame 4 of 9 is not a decodable JPEG/PNG image"), std::string::npos)
      << r.status().message();
}

TEST(FramesTest, RejectsTruncatedImages) {
  std::string jpg = Encode(SyntheticGrid(64), ".jpg");
  auto r = DecodeGrid(std::string_view(jpg).substr(0, 20));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("grid is not a decodable JPEG/PNG image"), std::string::npos);
  std::string png = Encode(SyntheticGrid(64), ".png");
  r = DecodeGrid(std::string_view(png).substr(0, png.size() / 2));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST(FramesTest, RejectsEmptyAndOversizedBytes) {
  EXPECT_EQ(DecodeGrid("").status().message(), "grid is empty");
  FrameLimits limits;
  limits.max_encoded_bytes = 1000;
  auto r = DecodeGrid(Encode(SyntheticGrid(64), ".png"), limits);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(r.status().message().find("more than the per-image limit of 1000 bytes"), std::string::npos);
  EXPECT_EQ(r.status().reason(), StatusReason::kPayloadTooLarge) << "REST answers 413, not a retryable 429";
}

TEST(FramesTest, RefusesPngBombFromTheHeaderBeforeDecoding) {
  // A small valid PNG whose IHDR is patched to claim 60000x60000 pixels: the
  // header check refuses it without ever allocating the pixels.
  std::string png = Encode(SyntheticGrid(40), ".png");
  auto put32 = [&](std::size_t pos, std::uint32_t v) {
    for (int k = 0; k < 4; ++k)
      png[pos + static_cast<std::size_t>(k)] = static_cast<char>((v >> (24 - 8 * k)) & 0xff);
  };
  put32(16, 60000);
  put32(20, 60000);
  auto r = DecodeGrid(png);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("60000x60000"), std::string::npos) << r.status().message();

  FrameLimits limits;
  limits.max_pixels = 100 * 100;
  r = DecodeGrid(Encode(SyntheticGrid(40), ".png"), limits);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("pixels, more than the limit"), std::string::npos)
      << r.status().message();
}

TEST(FramesTest, ProbeReadsJpegAndPngHeaders) {
  auto j = ProbeImage(Encode(SyntheticGrid(50, 0, 2), ".jpg"));
  ASSERT_TRUE(j.ok()) << j.status().ToString();
  EXPECT_EQ(j->format, "jpeg");
  EXPECT_EQ(j->width, 152);
  EXPECT_EQ(j->height, 152);
  auto p = ProbeImage(Encode(SyntheticFrame(0, 70, 40), ".png"));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->format, "png");
  EXPECT_EQ(p->width, 70);
  EXPECT_EQ(p->height, 40);
  EXPECT_FALSE(ProbeImage("GIF89a....").ok());
}

TEST(FramesTest, RejectsTinyGridsAndFrames) {
  auto r = DecodeGrid(Encode(SyntheticGrid(20), ".png"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("smaller than the minimum frame side of 32"), std::string::npos)
      << r.status().message();
  auto frames = SyntheticFrameBytes(48);
  frames[6] = Encode(SyntheticFrame(6, 16, 16), ".png");
  auto f = DecodeFrames(frames);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("frame 7 of 9"), std::string::npos);
}

TEST(FramesTest, RejectsOverlongSides) {
  FrameLimits limits;
  limits.max_side = 100;
  auto r = DecodeGrid(Encode(SyntheticGrid(40), ".png"), limits);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("largest side allowed is 100"), std::string::npos);
}

TEST(FramesTest, RejectsFramesOfUnequalSize) {
  auto frames = SyntheticFrameBytes(48);
  frames[4] = Encode(SyntheticFrame(4, 64, 48), ".png");
  auto r = DecodeFrames(frames);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("frame 5 of 9 is 64x48 but frame 1 is 48x48"), std::string::npos)
      << r.status().message();
}

TEST(FramesTest, ComposeGridOfMissingFramesIsEmpty) {
  Frames f;
  EXPECT_TRUE(ComposeGrid(f).empty());
}

TEST(FramesTest, DecodesARealDatasetGridWhenPresent) {
  const auto dataset = locomem::testing::RecordingDir();
  if (!dataset) GTEST_SKIP() << locomem::testing::NoRecordingReason();
  const std::filesystem::path root = *dataset;
  std::ifstream in(root / "data.json");
  const auto data = nlohmann::json::parse(in);
  const std::string id = data.at(0).at("id").get<std::string>();
  std::ifstream img(root / "images" / (id + ".jpg"), std::ios::binary);
  std::stringstream ss;
  ss << img.rdbuf();
  auto f = DecodeGrid(ss.str());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->source_frame_width, 233);
  EXPECT_EQ(f->source_frame_height, 233);
  EXPECT_EQ(f->frame_width(), 116);  // working copy at 1/2 scale
}

TEST(ImageThreadsTest, SetsTheProcessWideCountAndRefusesNonsense) {
  const int before = ImageLibraryThreads();
  ASSERT_TRUE(SetImageLibraryThreads(1).ok());
  EXPECT_EQ(ImageLibraryThreads(), 1);
  ASSERT_TRUE(SetImageLibraryThreads(2).ok());
  if (ImageLibraryThreads() == 1) GTEST_SKIP() << "this OpenCV build has no thread pool";
  EXPECT_EQ(ImageLibraryThreads(), 2);
  for (int bad : {0, -1, 257}) {
    const Status s = SetImageLibraryThreads(bad);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(s.message().find(std::to_string(bad)), std::string::npos) << s.ToString();
  }
  EXPECT_EQ(ImageLibraryThreads(), 2);  // a refused value changes nothing
  ASSERT_TRUE(SetImageLibraryThreads(std::max(1, before)).ok());
}

}  // namespace
}  // namespace locomem::agent
