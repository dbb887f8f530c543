// Quality on the development recording, through the real Pipeline with
// EmbeddedMemory (skipped when the dataset is absent). Figures on all of its
// events are saturated (the backend was developed on them), so the memory
// conditions are judged by a time-ordered 4-fold cross-validation: each block
// of consecutive events replayed cold, and after the other blocks were
// stored as a labelled walk of the same site.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eval_support.h"
#include "support/recording.h"

namespace locomem::local_eval {
namespace {

std::string Dataset() {
  const auto dir = testing::RecordingDir();
  return dir ? dir->string() : std::string();
}

/// How many events the recording holds (the folds cut it into blocks).
std::size_t EventCount() {
  std::ifstream in(std::filesystem::path(Dataset()) / "data.json");
  const auto doc = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return doc.is_array() ? doc.size() : 0;
}

EvalMetrics RunCondition(agent::Condition c, std::optional<std::size_t> calibrate) {
  RunOptions o;
  o.condition = c;
  o.calibrate_first = calibrate;
  auto recs = RunWalk(Dataset(), o);
  EXPECT_TRUE(recs.ok()) << recs.status().ToString();
  if (!recs.ok()) return {};
  const EvalMetrics m = ComputeMetrics(*recs);
  std::printf("[%s%s] %s\n", std::string(agent::ConditionName(c)).c_str(),
              calibrate ? " calibrated" : " cold", FormatMetrics(m).c_str());
  return m;
}

/// Pooled metrics of the held-out blocks of a 4-fold time-ordered CV.
EvalMetrics Folds(agent::Condition c, bool calibrated) {
  std::vector<EvalRecord> pooled;
  constexpr std::size_t kFolds = 4;
  const std::size_t kEvents = EventCount();
  for (std::size_t f = 0; f < kFolds; ++f) {
    RunOptions o;
    o.condition = c;
    o.replay_range = std::make_pair(kEvents * f / kFolds, kEvents * (f + 1) / kFolds);
    o.calibrate_all_but = calibrated;
    auto recs = RunWalk(Dataset(), o);
    EXPECT_TRUE(recs.ok()) << recs.status().ToString();
    if (!recs.ok()) return {};
    pooled.insert(pooled.end(), recs->begin(), recs->end());
  }
  const EvalMetrics m = ComputeMetrics(pooled);
  std::printf("[4-fold %s%s] %s\n", std::string(agent::ConditionName(c)).c_str(),
              calibrated ? " calibrated" : " cold", FormatMetrics(m).c_str());
  return m;
}

// These run on the development recording, whose events the cold default
// fusion model was fitted on and the cues and rules were written on: they are
// regression floors that catch a broken pipeline, not estimates of quality
// (docs/LOCAL_BACKEND.md, "Measured figures", has the forward estimate).
// The order NoMem < STMOnly <= STM+LTM is a goal this recording does not
// show: STM carries a misread event's mode into the guard's judgement of the
// next one.
TEST(DatasetQuality, TimeOrderedCrossValidation) {
  if (!testing::RecordingDir()) GTEST_SKIP() << testing::NoRecordingReason();
  const EvalMetrics nomem = Folds(agent::Condition::kNoMem, false);
  const EvalMetrics stm = Folds(agent::Condition::kStmOnly, false);
  const EvalMetrics cold = Folds(agent::Condition::kStmLtm, false);
  const EvalMetrics calibrated = Folds(agent::Condition::kStmLtm, true);
  ASSERT_EQ(calibrated.n, EventCount());
  EXPECT_GE(nomem.f1, 0.85);
  EXPECT_GE(stm.f1, 0.85);
  EXPECT_GE(cold.f1, 0.85);
  // The memory of the site shows: calibrated STM+LTM above every cold condition.
  EXPECT_GT(calibrated.f1, std::max({nomem.f1, stm.f1, cold.f1}));
  EXPECT_GE(calibrated.type_accuracy.at("Safety-Critical"), 0.5);
  EXPECT_LE(calibrated.ece, 0.1);
}

TEST(DatasetQuality, WholeRecordingColdStart) {
  if (!testing::RecordingDir()) GTEST_SKIP() << testing::NoRecordingReason();
  const EvalMetrics full = RunCondition(agent::Condition::kStmLtm, std::nullopt);
  EXPECT_GE(full.f1, 0.85);
}

TEST(DatasetQuality, CalibratedOnTheFirstHalf) {
  if (!testing::RecordingDir()) GTEST_SKIP() << testing::NoRecordingReason();
  const EvalMetrics m = RunCondition(agent::Condition::kStmLtm, 56);
  ASSERT_TRUE(m.type_accuracy.count("Vague") && m.type_accuracy.count("Safety-Critical"));
  EXPECT_EQ(m.n, 57u);
  EXPECT_GE(m.f1, 0.85);
  EXPECT_LE(m.ece, 0.1);
  const EvalMetrics nomem = RunCondition(agent::Condition::kNoMem, 56);
  const EvalMetrics stm = RunCondition(agent::Condition::kStmOnly, 56);
  // The memory earns its place after calibration.
  EXPECT_LE(nomem.f1, m.f1);
  EXPECT_LE(stm.f1, m.f1);
}

}  // namespace
}  // namespace locomem::local_eval
