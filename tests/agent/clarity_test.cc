// The method's clarity score and its per-session threshold, and the names of
// the memory conditions (docs/METHOD.md).
#include <gtest/gtest.h>

#include "locomem/agent/pipeline.h"

namespace locomem::agent {
namespace {

TEST(ClarityTest, FollowsTheMethodFormula) {
  PipelineConfig cfg;
  Scores s{0.8, 0.2, 0.4, 0.5};  // confidence, vagueness, discrepancy, importance
  EXPECT_NEAR(Clarity(s, cfg), 0.3 * 0.8 + 0.5 * 0.6 + 0.2 * 0.8, 1e-12);
  EXPECT_NEAR(Clarity({1, 0, 0, 0}, cfg), 1.0, 1e-12);
  EXPECT_NEAR(Clarity({0, 1, 1, 0}, cfg), 0.0, 1e-12);
}

TEST(ClarityTest, ThresholdRampsByOnePercentPerCycleUpTo075) {
  PipelineConfig cfg;
  EXPECT_DOUBLE_EQ(ClarityThreshold(0, cfg), 0.35);
  EXPECT_NEAR(ClarityThreshold(10, cfg), 0.45, 1e-12);
  EXPECT_NEAR(ClarityThreshold(39, cfg), 0.74, 1e-12);
  EXPECT_DOUBLE_EQ(ClarityThreshold(40, cfg), 0.75);
  EXPECT_DOUBLE_EQ(ClarityThreshold(1000, cfg), 0.75);
}

TEST(ConditionTest, NamesRoundTrip) {
  for (Condition c : {Condition::kNoMem, Condition::kStmOnly, Condition::kStmLtm}) {
    EXPECT_EQ(ConditionFromName(ConditionName(c)), c);
  }
  EXPECT_FALSE(ConditionFromName("ltm").has_value());
}

}  // namespace
}  // namespace locomem::agent
