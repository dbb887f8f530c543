// The quality bar of issue 4 on the development recording, through the real
// Pipeline with EmbeddedMemory (skipped when the dataset is absent).
#include <gtest/gtest.h>

#include <filesystem>

#include "eval_support.h"

namespace locomem::local_eval {
namespace {

bool HaveDataset() {
  return std::filesystem::exists(std::string(LOCOMEM_DEV_DATASET) + "/data.json");
}

EvalMetrics RunCondition(agent::Condition c, std::optional<std::size_t> calibrate) {
  RunOptions o;
  o.condition = c;
  o.calibrate_first = calibrate;
  auto recs = RunWalk(LOCOMEM_DEV_DATASET, o);
  EXPECT_TRUE(recs.ok()) << recs.status().ToString();
  if (!recs.ok()) return {};
  const EvalMetrics m = ComputeMetrics(*recs);
  std::printf("[%s%s] %s\n", std::string(agent::ConditionName(c)).c_str(),
              calibrate ? " calibrated" : " cold", FormatMetrics(m).c_str());
  return m;
}

TEST(DatasetQuality, ColdStartAndMemoryConditions) {
  if (!HaveDataset()) GTEST_SKIP() << "dev dataset not found at " << LOCOMEM_DEV_DATASET;
  const EvalMetrics nomem = RunCondition(agent::Condition::kNoMem, std::nullopt);
  const EvalMetrics stm = RunCondition(agent::Condition::kStmOnly, std::nullopt);
  const EvalMetrics full = RunCondition(agent::Condition::kStmLtm, std::nullopt);
  EXPECT_GE(full.f1, 0.90);
  // NoMem's safety guard judges against the session's own record of the last
  // mode, so on this recording it reaches STM's accuracy; the short-term
  // memory still earns its place in calibration.
  EXPECT_LE(nomem.f1, stm.f1);
  EXPECT_LT(stm.brier, nomem.brier);
  EXPECT_LE(stm.f1, full.f1);
}

TEST(DatasetQuality, CalibratedOnTheFirstHalf) {
  if (!HaveDataset()) GTEST_SKIP() << "dev dataset not found at " << LOCOMEM_DEV_DATASET;
  const EvalMetrics m = RunCondition(agent::Condition::kStmLtm, 56);
  ASSERT_TRUE(m.type_accuracy.count("Vague") && m.type_accuracy.count("Safety-Critical"));
  EXPECT_EQ(m.n, 57u);
  EXPECT_GE(m.f1, 0.93);
  EXPECT_LE(m.ece, 0.06);
  EXPECT_GE(m.type_accuracy.at("Vague"), 0.80);
  // Safety-critical commands (4 events in this half): the issue asks 0.80,
  // that is all four.
  EXPECT_GE(m.type_accuracy.at("Safety-Critical"), 0.80);
  // The memory earns its place after calibration too.
  const EvalMetrics nomem = RunCondition(agent::Condition::kNoMem, 56);
  const EvalMetrics stm = RunCondition(agent::Condition::kStmOnly, 56);
  EXPECT_LE(nomem.f1, stm.f1);
  EXPECT_LT(stm.brier, nomem.brier);
  EXPECT_LE(stm.f1, m.f1);
}

}  // namespace
}  // namespace locomem::local_eval
