// Visual cues on synthetic frames rendered here with OpenCV: camera motion
// up/down, a low ceiling with hazard marking, a box in the walking path.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../image_ops.h"
#include "synthetic_frames.h"
#include "visual_features.h"
#include "visual_model.h"

namespace locomem::agent::local {
namespace {

using local_test::CropSequence;
using local_test::TexturedScene;

double Sum(const ModeDist& d, std::initializer_list<int> modes) {
  double s = 0.0;
  for (int m : modes) s += d[static_cast<std::size_t>(m)];
  return s;
}

TEST(VisualCues, SceneMovingDownMeansCameraMovingUp) {
  const cv::Mat scene = TexturedScene(400, 700, 11);
  // Window moves up the scene (y decreasing): content slides down the image.
  const Frames f = CropSequence(scene, 80, 9 * 24 + 20, 0, -24, 233);
  const VisualFeatures feats = AnalyseFrames(f, 96);
  ASSERT_TRUE(feats.valid);
  EXPECT_GT(feats.vertical_motion, 0.3);
  // A rising view is no evidence of a descent.
  const VisualEvidence ev = InterpretVisual(feats);
  EXPECT_FALSE(ev.moving_down);
  EXPECT_GE(Sum(ev.probabilities, {kCUp, kVUp, kSAsc}), Sum(ev.probabilities, {kCDwn, kVDwn, kSDsc}));
}

TEST(VisualCues, SceneMovingUpMeansCameraMovingDown) {
  const cv::Mat scene = TexturedScene(400, 700, 12);
  const Frames f = CropSequence(scene, 80, 20, 0, 24, 233);
  const VisualFeatures feats = AnalyseFrames(f, 96);
  ASSERT_TRUE(feats.valid);
  EXPECT_LT(feats.vertical_motion, -0.3);
  const VisualEvidence ev = InterpretVisual(feats);
  EXPECT_TRUE(ev.moving_down);
  EXPECT_GT(Sum(ev.probabilities, {kCDwn, kVDwn, kSDsc}), Sum(ev.probabilities, {kCUp, kVUp, kSAsc}));
  bool named = false;
  for (const auto& c : ev.cues) named |= c.find("camera moves/tilts down") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(VisualCues, StaticSceneHasNoVerticalMotion) {
  const cv::Mat scene = TexturedScene(300, 300, 13);
  const VisualFeatures feats = AnalyseFrames(CropSequence(scene, 30, 30, 0, 0, 233), 96);
  EXPECT_NEAR(feats.vertical_motion, 0.0, 0.05);
  EXPECT_FALSE(InterpretVisual(feats).moving_down);
}

TEST(VisualCues, LowCeilingWithHazardMarkingPointsToLowSpace) {
  const VisualFeatures feats = AnalyseFrames(local_test::LowCeiling(233), 96);
  EXPECT_GT(feats.hazard_upper, 0.02);
  EXPECT_GT(feats.upper_dark_share, 0.5);
  const VisualEvidence ev = InterpretVisual(feats);
  EXPECT_TRUE(ev.hazard_overhead);
  EXPECT_TRUE(ev.enclosed_above);
  EXPECT_EQ(ArgMax(ev.probabilities), kLSN);
}

TEST(VisualCues, BoxInThePathPointsToSteppingOverIt) {
  const VisualFeatures feats = AnalyseFrames(local_test::BoxAhead(233), 64);
  EXPECT_EQ(feats.path_obstacle_frames, 9);
  EXPECT_GT(feats.path_obstacle_area, 0.01);
  const VisualEvidence ev = InterpretVisual(feats);
  EXPECT_TRUE(ev.obstacle_ahead);
  EXPECT_EQ(ArgMax(ev.probabilities), kSoB);
  EXPECT_GT(ev.probabilities[kSoB], 5.0 * ev.probabilities[kLGN]);
}

TEST(VisualCues, ASwitchedOffCueLeavesTheEvidenceAlone) {
  const VisualFeatures feats = AnalyseFrames(local_test::BoxAhead(233), 64);
  LocalRules rules;
  rules.path_obstacle = false;
  const VisualEvidence ev = InterpretVisual(feats, rules);
  EXPECT_FALSE(ev.obstacle_ahead);
  EXPECT_NEAR(ev.probabilities[kSoB], ev.probabilities[kLGN], 1e-9);
}

TEST(VisualCues, ObstacleEvidenceGrowsWithTheFramesThatShowIt) {
  const VisualEvidence some =
      InterpretVisual(AnalyseFrames(local_test::BoxAhead(233, {.frames_with_box = 5}), 64));
  const VisualEvidence all = InterpretVisual(AnalyseFrames(local_test::BoxAhead(233), 64));
  EXPECT_TRUE(some.obstacle_ahead);
  EXPECT_GT(all.probabilities[kSoB], some.probabilities[kSoB]);
}

TEST(VisualCues, BoxBesideThePathOrGlimpsedOrThinIsNoObstacle) {
  // Off to the side: walked past, not over.
  const VisualFeatures beside = AnalyseFrames(local_test::BoxAhead(233, {.centre_x = 0.15}), 64);
  EXPECT_EQ(beside.path_obstacle_frames, 0);
  EXPECT_FALSE(InterpretVisual(beside).obstacle_ahead);
  // In the path in only two frames: glimpsed while turning.
  const VisualFeatures glimpsed = AnalyseFrames(local_test::BoxAhead(233, {.frames_with_box = 2}), 64);
  EXPECT_EQ(glimpsed.path_obstacle_frames, 2);
  EXPECT_FALSE(InterpretVisual(glimpsed).obstacle_ahead);
  // A tall thin brown shape (a ladder rail) is not a box.
  const VisualFeatures rail = AnalyseFrames(local_test::BoxAhead(233, {.w_over_h = 0.2}), 64);
  EXPECT_EQ(rail.path_obstacle_frames, 0);
  // A bare grating has nothing in the way.
  EXPECT_EQ(AnalyseFrames(local_test::BoxAhead(233, {.frames_with_box = 0}), 64).path_obstacle_frames, 0);
}

TEST(VisualCues, OnlyASolidObjectOnAPlainFloorIsAnObstacle) {
  // An L of two bars is not a solid object.
  EXPECT_EQ(AnalyseFrames(local_test::BoxAhead(233, {.l_shape = true}), 64).path_obstacle_frames, 0);
  // A brown patch in a patchwork of colours is clutter.
  EXPECT_EQ(AnalyseFrames(local_test::BoxAhead(233, {.coloured_floor = true}), 64).path_obstacle_frames, 0);
  // A floor that is cardboard-coloured all over is a surface, not a box.
  EXPECT_EQ(AnalyseFrames(local_test::BoxAhead(233, {.frames_with_box = 0, .tan_floor = true}), 64)
                .path_obstacle_frames,
            0);
  // A tan board running ahead along the walkway is walked on, not over.
  EXPECT_EQ(AnalyseFrames(local_test::BoxAhead(233, {.plank = true}), 64).path_obstacle_frames, 0);
  // Something on the bottom edge in every frame moves with the worker (boots).
  EXPECT_EQ(AnalyseFrames(local_test::BoxAhead(233, {.at_bottom = true}), 64).path_obstacle_frames, 0);
}

TEST(VisualCues, ObstacleCueWorksAtEveryAnalysisSize) {
  for (const int side : {32, 33, 47, 97, 116}) {
    const VisualFeatures box = AnalyseFrames(local_test::BoxAhead(233), side);
    ASSERT_TRUE(box.valid) << side;
    EXPECT_GE(box.path_obstacle_frames, 8) << side;
    EXPECT_EQ(AnalyseFrames(local_test::BoxAhead(233, {.frames_with_box = 0}), side).path_obstacle_frames, 0)
        << side;
  }
}

TEST(VisualCues, AnalysisIsDeterministic) {
  const Frames f = local_test::LowCeiling(233);
  const VisualFeatures a = AnalyseFrames(f, 96), b = AnalyseFrames(f, 96);
  ASSERT_TRUE(a.valid);
  EXPECT_EQ(a.vertical_motion, b.vertical_motion);
  EXPECT_EQ(a.upper_dark_share, b.upper_dark_share);
  EXPECT_EQ(a.hazard_upper, b.hazard_upper);
}

TEST(VisualCues, EmptyFramesAreNotAnalysed) {
  const VisualFeatures feats = AnalyseFrames(Frames{}, 96);
  EXPECT_FALSE(feats.valid);
  const VisualEvidence ev = InterpretVisual(feats);
  EXPECT_NEAR(ev.strength, 0.0, 1e-9);
}

// Downscale's fast path (bilinear to 2x the target, then the exact 2x area
// average) stands in for OpenCV's INTER_AREA, which is slow for non-integer
// ratios: for the sizes decoded grids give it must produce nearly the same
// pixels, or the visual cues and the place descriptor would drift.
TEST(VisualCues, DownscaleMatchesAreaAveragingForDecodedFrameSizes) {
  const cv::Mat scene = TexturedScene(400, 400, 21);
  for (const int source : {117, 150, 233}) {
    for (const int side : {48, 64, 96}) {
      if (source <= side) continue;
      cv::Mat src, fast, area, diff;
      cv::resize(scene(cv::Rect(0, 0, 300, 300)), src, cv::Size(source, source), 0, 0, cv::INTER_AREA);
      agent::Downscale(src, fast, side);
      cv::resize(src, area, cv::Size(side, side), 0, 0, cv::INTER_AREA);
      ASSERT_EQ(fast.size(), area.size());
      cv::absdiff(fast, area, diff);
      const double mean = cv::mean(diff.reshape(1))[0];
      EXPECT_LT(mean, 1.5) << source << " -> " << side;  // grey levels of 255; measured 0.3-1.0
    }
  }
}

}  // namespace
}  // namespace locomem::agent::local
