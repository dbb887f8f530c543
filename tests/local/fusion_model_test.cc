// The fitted fusion: the decision of least expected cost, a visible conflict
// between the words and the scene, the model's JSON, the solver, and the
// whole fit on a synthetic walk written to a temp dir (real SQLite scratch
// memories, the real embedders and backend).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "fusion.h"
#include "fusion_solver.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/local/fusion_fit.h"
#include "locomem/agent/place_descriptor.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/synth/synth.h"

namespace locomem::agent::local {
namespace {

namespace fs = std::filesystem;

ModeDist Peaked(Mode m, double p) {
  ModeDist d;
  d.fill((1.0 - p) / (kModeCount - 1));
  d[ModeIndex(m)] = p;
  return d;
}

TEST(FusionDecision, AHazardTheSceneSupportsBeatsAMoreProbableRoutineMode) {
  ModeDist p{};
  p[ModeIndex(Mode::kLevelGround)] = 0.6;
  p[ModeIndex(Mode::kStairDescension)] = 0.4;
  EXPECT_EQ(LeastCostMode(p, 2.0), Mode::kStairDescension);
  // Without the asymmetry the most probable mode is answered.
  EXPECT_EQ(LeastCostMode(p, 1.0), Mode::kLevelGround);
  // A routine answer stays when the hazard is unlikely enough.
  p[ModeIndex(Mode::kLevelGround)] = 0.8;
  p[ModeIndex(Mode::kStairDescension)] = 0.2;
  EXPECT_EQ(LeastCostMode(p, 2.0), Mode::kLevelGround);
}

TEST(FusionDecision, AClearCommandAgainstAStrongSceneIsAConflictNotACertainty) {
  FusionModel model = ColdDefaultFusionModel();
  SourceOutputs s = UniformSources();
  s.command = Peaked(Mode::kLevelGround, 0.97);
  s.vagueness = 0.05;
  s.place = Peaked(Mode::kConstructionLadderDown, 0.95);
  s.place_similarity = 1.0;
  s.stm = Peaked(Mode::kConstructionLadderDown, 0.8);
  const FusionResult r = Fuse(s, model);
  EXPECT_GE(r.scores.discrepancy, kConflictDiscrepancy);
  ASSERT_TRUE(r.conflict.has_value());
  EXPECT_EQ(r.conflict->command_mode, Mode::kLevelGround);
  EXPECT_EQ(r.conflict->scene_mode, Mode::kConstructionLadderDown);
  EXPECT_TRUE(r.needs_confirmation);
  EXPECT_NE(r.confirmation_reason.find("scene says"), std::string::npos) << r.confirmation_reason;
  EXPECT_LE(*std::max_element(r.probabilities.begin(), r.probabilities.end()),
            kConflictMaxProbability + 1e-9);
  EXPECT_LT(r.scores.confidence, 0.9);
}

TEST(FusionDecision, AgreementIsNeitherFlaggedNorCapped) {
  SourceOutputs s = UniformSources();
  s.command = Peaked(Mode::kStairAscension, 0.9);
  s.vagueness = 0.1;
  s.place = Peaked(Mode::kStairAscension, 0.9);
  s.place_similarity = 0.9;
  const FusionResult r = Fuse(s, ColdDefaultFusionModel());
  EXPECT_EQ(r.mode, Mode::kStairAscension);
  EXPECT_FALSE(r.conflict.has_value());
  EXPECT_FALSE(r.needs_confirmation) << r.confirmation_reason;
  EXPECT_GT(r.scores.confidence, kConflictMaxProbability);
}

TEST(FusionDecision, TheWeightsDecideWhichSourceWins) {
  SourceOutputs s = UniformSources();
  s.command = Peaked(Mode::kLevelGround, 0.9);
  s.vagueness = 0.0;
  s.frame_model = Peaked(Mode::kLowSpace, 0.9);
  FusionModel words;
  words.weights.fill(0.0);
  words.weight(FusionTerm::kClearCommand) = 2.0;
  words.weight(FusionTerm::kFrameModel) = 0.2;
  FusionModel frames = words;
  frames.weight(FusionTerm::kClearCommand) = 0.2;
  frames.weight(FusionTerm::kFrameModel) = 2.0;
  EXPECT_EQ(Fuse(s, words).most_probable, Mode::kLevelGround);
  EXPECT_EQ(Fuse(s, frames).most_probable, Mode::kLowSpace);
}

TEST(FusionModelJson, RoundTripsAndRefusesBadDocuments) {
  FusionModel m = ColdDefaultFusionModel();
  m.id = "fusion-v3-abc";
  m.conflict_slope = 0.75;
  m.frames.centroids[ModeIndex(Mode::kLowSpace)].assign(kPlaceFrameLength, 0.05F);
  m.frames.scale = 12.5;
  auto back = FusionModel::FromJson(m.ToJson());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->id, m.id);
  EXPECT_EQ(back->weights, m.weights);
  EXPECT_DOUBLE_EQ(back->conflict_slope, 0.75);
  EXPECT_DOUBLE_EQ(back->frames.scale, 12.5);
  EXPECT_EQ(back->frames.centroids[ModeIndex(Mode::kLowSpace)].size(),
            static_cast<std::size_t>(kPlaceFrameLength));

  EXPECT_EQ(FusionModel::FromJson("{").status().code(), StatusCode::kInvalidArgument);
  // Absurd values that would overflow the logits are refused.
  FusionModel huge = m;
  huge.weight(FusionTerm::kStmPrior) = 1e300;
  EXPECT_EQ(FusionModel::FromJson(huge.ToJson()).status().code(), StatusCode::kInvalidArgument);
  // Fields of the wrong type are refused, never thrown.
  EXPECT_EQ(FusionModel::FromJson("{\"format\": 3}").status().code(), StatusCode::kInvalidArgument);
  std::string wrong_type = m.ToJson();
  const auto events = wrong_type.find("\"id\": ");
  ASSERT_NE(events, std::string::npos);
  wrong_type.replace(events, 6, "\"id\": 7, \"was\":");
  EXPECT_EQ(FusionModel::FromJson(wrong_type).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FusionModel::FromJson("{\"format\":\"other\"}").status().code(), StatusCode::kInvalidArgument);
  std::string negative = m.ToJson();
  const auto at = negative.find("\"stm_prior\": ");
  ASSERT_NE(at, std::string::npos);
  negative.insert(at + 13, "-");
  auto refused = FusionModel::FromJson(negative);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("stm_prior"), std::string::npos) << refused.status().message();
}

// The solver finds the informative source and gives a noise source little
// weight; weights never go negative.
TEST(FusionSolver, FitsMoreWeightToTheSourceThatKnows) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> mode(0, kModeCount - 1);
  std::vector<FitSample> samples;
  for (int i = 0; i < 200; ++i) {
    const int truth = mode(rng);
    SourceOutputs s = UniformSources();
    // The command is right 80% of the time; the STM prior is noise.
    s.command = Peaked(ModeAt(rng() % 5 == 0 ? mode(rng) : truth), 0.7);
    s.vagueness = 0.0;
    s.stm = Peaked(ModeAt(mode(rng)), 0.7);
    FitSample f;
    f.sources = s;
    f.terms = Terms(s, 0.02);
    f.label = truth;
    samples.push_back(f);
  }
  Weights prior;
  prior.fill(1.0);
  const Weights w = FitWeights(samples, prior, 1.0);
  EXPECT_GT(w[static_cast<std::size_t>(FusionTerm::kClearCommand)],
            3.0 * w[static_cast<std::size_t>(FusionTerm::kStmPrior)]);
  for (double v : w) EXPECT_GE(v, 0.0);
}

TEST(FusionSolver, TemperatureFlattensAnOverconfidentModel) {
  // Logits that are right only half the time at p ~ 1: a larger temperature.
  std::vector<ModeDist> z;
  std::vector<int> y;
  std::vector<double> d;
  for (int i = 0; i < 40; ++i) {
    ModeDist logit{};
    logit[0] = 10.0;
    z.push_back(logit);
    y.push_back(i % 2 == 0 ? 0 : 1);
    d.push_back(0.0);
  }
  EXPECT_GT(FitTemperature(z, y, d).temperature, 2.0);
}

class FusionFit : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("locomem_fusion_fit_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    synth::WalkOptions wo;
    wo.events = 60;
    wo.seed = 11;
    ASSERT_TRUE(synth::WriteDataset(dir_, wo).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }

  static ScratchMemoryFactory Scratch() { return &memory::EmbeddedMemory::OpenScratch; }

  fs::path dir_;
};

TEST_F(FusionFit, FitsOutOfFoldAndReportsWhatItMeasured) {
  auto te = MakeTextEmbedder({});
  auto ie = MakeImageEmbedder({});
  ASSERT_TRUE(te.ok() && ie.ok());
  FusionFitOptions fo;
  fo.id = "test-fit";
  int folds_done = 0;
  auto model =
      FitFusionModel(dir_.string(), Scratch(), **te, **ie, {}, fo,
                     [&](int, int, const std::string& what) { folds_done += what == "fold" ? 1 : 0; });
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(folds_done, fo.folds);
  EXPECT_EQ(model->id, "test-fit");
  ASSERT_TRUE(model->report.has_value());
  EXPECT_EQ(model->report->events, 60);
  EXPECT_GT(model->report->oof_accuracy, 0.5);
  EXPECT_GT(model->temperature, 0.0);
  for (double w : model->weights) EXPECT_GE(w, 0.0);
  EXPECT_FALSE(model->frames.empty());
  // The frames-alone classifier answers differently for different scenes.
  const FrameClassifier& fc = model->frames;
  const auto lsn = fc.centroids[ModeIndex(Mode::kLowSpace)];
  const auto lgn = fc.centroids[ModeIndex(Mode::kLevelGround)];
  ASSERT_FALSE(lsn.empty());
  ASSERT_FALSE(lgn.empty());
  EXPECT_GT(fc.Classify(lsn)[ModeIndex(Mode::kLowSpace)], fc.Classify(lgn)[ModeIndex(Mode::kLowSpace)]);
  // The report text names every weight.
  const std::string text = FitReportText(*model);
  for (int t = 0; t < kFusionTermCount; ++t) {
    EXPECT_NE(text.find(FusionTermName(static_cast<FusionTerm>(t))), std::string::npos) << text;
  }
  // A cold fit carries no image data of the walk.
  fo.fit_frame_classifier = false;
  auto cold = FitFusionModel(dir_.string(), Scratch(), **te, **ie, {}, fo);
  ASSERT_TRUE(cold.ok());
  EXPECT_TRUE(cold->frames.empty());
}

TEST_F(FusionFit, AShortWalkGetsFewerFoldsAndATinyOneNone) {
  auto te = MakeTextEmbedder({});
  auto ie = MakeImageEmbedder({});
  ASSERT_TRUE(te.ok() && ie.ok());
  FusionFitOptions fo;
  fo.folds = 40;
  auto model = FitFusionModel(dir_.string(), Scratch(), **te, **ie, {}, fo);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->report->folds, 30);  // 60 events: two per block at least
  const fs::path tiny = dir_.parent_path() / ("locomem_fusion_tiny_" + std::to_string(::getpid()));
  synth::WalkOptions wo;
  wo.events = 3;
  ASSERT_TRUE(synth::WriteDataset(tiny, wo).ok());
  auto none = FitFusionModel(tiny.string(), Scratch(), **te, **ie, {}, {});
  fs::remove_all(tiny);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(none.status().message().find("at least 4"), std::string::npos) << none.status().message();
  auto missing = FitFusionModel((dir_ / "nowhere").string(), Scratch(), **te, **ie, {}, {});
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace locomem::agent::local
