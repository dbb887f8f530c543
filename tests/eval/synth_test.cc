// The synthetic dataset generator: format, determinism and visual cues.
#include "locomem/synth/synth.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "locomem/eval/dataset.h"

namespace locomem::synth {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("locomem-synth-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Synth, WritesTheReferenceFormat) {
  const fs::path dir = TempDir("format");
  auto events = WriteDataset(dir, {.events = 30, .seed = 11});
  ASSERT_TRUE(events.ok()) << events.status().ToString();
  auto ds = eval::LoadDataset(dir);
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  ASSERT_EQ(ds->events.size(), 30u);
  for (std::size_t i = 1; i < ds->events.size(); ++i) EXPECT_GT(ds->events[i].start, ds->events[i - 1].start);
  const cv::Mat grid = cv::imread(ds->events[0].image_path.string());
  EXPECT_EQ(grid.cols, 700);
  EXPECT_EQ(grid.rows, 700);
  fs::remove_all(dir);
}

// A clone of the paper's reference repository keeps data.json in data/ and
// the frames beside it or at the top: both load as they are.
TEST(Synth, ReadsTheReferenceRepositoryLayout) {
  for (const bool images_at_top : {true, false}) {
    const fs::path repo = TempDir(images_at_top ? "repo-top" : "repo-data");
    ASSERT_TRUE(WriteDataset(repo / "data", {.events = 6, .seed = 3}).ok());
    if (images_at_top) fs::rename(repo / "data" / "images", repo / "images");
    auto ds = eval::LoadDataset(repo);
    ASSERT_TRUE(ds.ok()) << ds.status().ToString();
    EXPECT_EQ(ds->events.size(), 6u);
    EXPECT_EQ(ds->index, repo / "data" / "data.json");
    EXPECT_EQ(ds->events[0].image_path.parent_path(),
              images_at_top ? repo / "images" : repo / "data" / "images");
    EXPECT_TRUE(fs::exists(ds->events[0].image_path));
    fs::remove_all(repo);
  }
  const fs::path empty = TempDir("repo-empty");
  fs::create_directories(empty);
  auto none = eval::LoadDataset(empty);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find("reference repository"), std::string::npos)
      << none.status().message();
  fs::remove_all(empty);
}

TEST(Synth, IsDeterministicFromTheSeed) {
  const fs::path a = TempDir("a"), b = TempDir("b"), c = TempDir("c");
  ASSERT_TRUE(WriteDataset(a, {.events = 8, .seed = 5}).ok());
  ASSERT_TRUE(WriteDataset(b, {.events = 8, .seed = 5}).ok());
  ASSERT_TRUE(WriteDataset(c, {.events = 8, .seed = 6}).ok());
  EXPECT_EQ(Slurp(a / "data.json"), Slurp(b / "data.json"));
  EXPECT_NE(Slurp(a / "data.json"), Slurp(c / "data.json"));
  for (const auto& entry : fs::directory_iterator(a / "images")) {
    EXPECT_EQ(Slurp(entry.path()), Slurp(b / "images" / entry.path().filename()));
  }
  for (const auto& p : {a, b, c}) fs::remove_all(p);
}

TEST(Synth, LongWalkCoversEveryModeAndCommandType) {
  auto events = PlanWalk({.events = 400, .seed = 2});
  ASSERT_TRUE(events.ok());
  std::set<Mode> modes;
  std::set<CommandType> types;
  for (const auto& e : *events) {
    modes.insert(e.mode);
    types.insert(e.command_type);
    EXPECT_FALSE(e.command.empty());
  }
  EXPECT_EQ(modes.size(), static_cast<std::size_t>(kModeCount));
  EXPECT_EQ(types.size(), 3u);
  // Ladders are climbed up, then down.
  for (std::size_t i = 0; i + 1 < events->size(); ++i) {
    if ((*events)[i].mode == Mode::kVerticalLadderUp) {
      EXPECT_EQ((*events)[i + 1].mode, Mode::kVerticalLadderDown);
    }
  }
  EXPECT_FALSE(PlanWalk({.events = 0}).ok());
}

// Vertical shift of frame b relative to frame a (positive: content moved
// down), from the row-mean profiles: the shift with the smallest squared
// difference within +-15 px.
int VerticalShift(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat ga, gb, pa, pb;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
  cv::reduce(ga, pa, 1, cv::REDUCE_AVG, CV_64F);
  cv::reduce(gb, pb, 1, cv::REDUCE_AVG, CV_64F);
  int best = 0;
  double best_cost = 1e300;
  for (int d = -15; d <= 15; ++d) {
    double cost = 0.0;
    int n = 0;
    for (int y = 20; y < pa.rows - 20; ++y) {
      const double diff = pb.at<double>(y) - pa.at<double>(y - d);
      cost += diff * diff;
      ++n;
    }
    if (cost / n < best_cost) {
      best_cost = cost / n;
      best = d;
    }
  }
  return best;
}

TEST(Synth, LadderContentMovesAgainstTheClimb) {
  // Climbing up moves the camera up: rungs shift down across the frames.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto up = RenderFrames(Mode::kVerticalLadderUp, seed);
    const auto down = RenderFrames(Mode::kVerticalLadderDown, seed);
    ASSERT_EQ(up.size(), 9u);
    EXPECT_GT(VerticalShift(up[3], up[4]), 2) << "seed " << seed;
    EXPECT_LT(VerticalShift(down[3], down[4]), -2) << "seed " << seed;
  }
}

TEST(Synth, TimestampsFormatLikeTheDataset) {
  EXPECT_EQ(FormatTimestamp(80.5), "00:01:20.500");
  EXPECT_EQ(FormatTimestamp(3725.0421), "01:02:05.042");
  auto back = eval::ParseTimestamp(FormatTimestamp(987.654));
  ASSERT_TRUE(back.ok());
  EXPECT_NEAR(*back, 987.654, 1e-9);
  EXPECT_FALSE(eval::ParseTimestamp("12:xx:00.0").ok());
  EXPECT_FALSE(eval::ParseTimestamp("00:61:00.000").ok());
}

}  // namespace
}  // namespace locomem::synth
