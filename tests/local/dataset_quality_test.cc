// Quality on the development recording, through the real Pipeline with
// EmbeddedMemory (skipped when the dataset is absent). Figures on all of its
// events are saturated (the backend was developed on them), so the memory
// conditions are judged by a time-ordered 4-fold cross-validation: each block
// of consecutive events replayed cold, and after the other blocks were
// stored as a labelled walk of the same site.
#include <gtest/gtest.h>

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

TEST(DatasetQuality, TimeOrderedCrossValidation) {
  if (!testing::RecordingDir()) GTEST_SKIP() << testing::NoRecordingReason();
  const EvalMetrics nomem = Folds(agent::Condition::kNoMem, false);
  const EvalMetrics stm = Folds(agent::Condition::kStmOnly, false);
  const EvalMetrics cold = Folds(agent::Condition::kStmLtm, false);
  const EvalMetrics calibrated = Folds(agent::Condition::kStmLtm, true);
  ASSERT_EQ(calibrated.n, EventCount());
  // NoMem's safety guard judges against the session's own record of the last
  // mode, so it can reach STM's accuracy; STM is still better calibrated.
  EXPECT_LE(nomem.f1, stm.f1);
  EXPECT_LT(stm.brier, nomem.brier);
  EXPECT_GE(cold.f1, 0.92);
  // The memory of the site shows: calibrated STM+LTM above STMOnly.
  EXPECT_GE(calibrated.f1, 0.95);
  EXPECT_GT(calibrated.f1, stm.f1);
  EXPECT_GE(calibrated.type_accuracy.at("Safety-Critical"), 0.75);
  EXPECT_GE(calibrated.type_accuracy.at("Vague"), 0.90);
  EXPECT_LE(calibrated.ece, 0.05);
  EXPECT_LE(calibrated.brier, 0.07);
}

TEST(DatasetQuality, WholeRecordingColdStart) {
  if (!testing::RecordingDir()) GTEST_SKIP() << testing::NoRecordingReason();
  const EvalMetrics full = RunCondition(agent::Condition::kStmLtm, std::nullopt);
  EXPECT_GE(full.f1, 0.90);
}

TEST(DatasetQuality, CalibratedOnTheFirstHalf) {
  if (!testing::RecordingDir()) GTEST_SKIP() << testing::NoRecordingReason();
  const EvalMetrics m = RunCondition(agent::Condition::kStmLtm, 56);
  ASSERT_TRUE(m.type_accuracy.count("Vague") && m.type_accuracy.count("Safety-Critical"));
  EXPECT_EQ(m.n, 57u);
  EXPECT_GE(m.f1, 0.93);
  EXPECT_LE(m.ece, 0.06);
  EXPECT_GE(m.type_accuracy.at("Vague"), 0.80);
  // Safety-critical commands (4 events in this half).
  EXPECT_GE(m.type_accuracy.at("Safety-Critical"), 0.75);
  // The memory earns its place after calibration too.
  const EvalMetrics nomem = RunCondition(agent::Condition::kNoMem, 56);
  const EvalMetrics stm = RunCondition(agent::Condition::kStmOnly, 56);
  EXPECT_LE(nomem.f1, stm.f1);
  EXPECT_LT(stm.brier, nomem.brier);
  EXPECT_LE(stm.f1, m.f1);
}

}  // namespace
}  // namespace locomem::local_eval
