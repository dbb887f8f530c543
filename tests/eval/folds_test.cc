// Time-ordered cross-validation: fold planning, calibration blocks, the
// subset datasets, spreads and the aggregation of fold figures.
#include "locomem/eval/folds.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "locomem/eval/fold_figures.h"
#include "locomem/synth/synth.h"
#include "test_records.h"

namespace locomem::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str());
}

TEST(FoldPlan, BlocksAreConsecutiveCoverEveryEventAndDifferByAtMostOne) {
  for (std::size_t n = 2; n <= 40; ++n) {
    for (int k = 2; k <= static_cast<int>(n); ++k) {
      auto plan = PlanFolds(n, k, FoldsMode::kOthers);
      ASSERT_TRUE(plan.ok()) << plan.status().ToString();
      ASSERT_EQ(plan->blocks.size(), static_cast<std::size_t>(k));
      std::size_t next = 0, smallest = n, largest = 0;
      for (const FoldBlock& b : plan->blocks) {
        EXPECT_EQ(b.begin, next) << "n=" << n << " k=" << k;
        EXPECT_GT(b.end, b.begin) << "n=" << n << " k=" << k;
        next = b.end;
        smallest = std::min(smallest, b.size());
        largest = std::max(largest, b.size());
      }
      EXPECT_EQ(next, n);
      EXPECT_LE(largest - smallest, 1u) << "n=" << n << " k=" << k;
    }
  }
  // The documented formula: block b holds [floor(b*n/K), floor((b+1)*n/K)).
  auto plan = PlanFolds(25, 3, FoldsMode::kOthers);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->blocks[0].end, 8u);
  EXPECT_EQ(plan->blocks[1].end, 16u);
  EXPECT_EQ(plan->blocks[2].end, 25u);
}

TEST(FoldPlan, RejectsFewerThanTwoFoldsOrMoreFoldsThanEvents) {
  for (int k : {-1, 0, 1}) {
    auto plan = PlanFolds(10, k, FoldsMode::kOthers);
    ASSERT_FALSE(plan.ok()) << k;
    EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(plan.status().message().find("at least 2"), std::string::npos) << plan.status().ToString();
  }
  auto too_many = PlanFolds(10, 11, FoldsMode::kForward);
  ASSERT_FALSE(too_many.ok());
  EXPECT_NE(too_many.status().message().find("10 events"), std::string::npos) << too_many.status().ToString();
  EXPECT_TRUE(PlanFolds(10, 10, FoldsMode::kForward).ok());
}

TEST(FoldPlan, CalibrationBlocksAreTheOthersOrTheOnesBefore) {
  auto others = PlanFolds(12, 4, FoldsMode::kOthers);
  ASSERT_TRUE(others.ok());
  EXPECT_EQ(others->CalibrationBlocks(0), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(others->CalibrationBlocks(2), (std::vector<int>{0, 1, 3}));
  auto forward = PlanFolds(12, 4, FoldsMode::kForward);
  ASSERT_TRUE(forward.ok());
  EXPECT_TRUE(forward->CalibrationBlocks(0).empty());
  EXPECT_EQ(forward->CalibrationBlocks(1), (std::vector<int>{0}));
  EXPECT_EQ(forward->CalibrationBlocks(3), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(FoldsModeFromName("forward"), FoldsMode::kForward);
  EXPECT_EQ(FoldsModeFromName("others"), FoldsMode::kOthers);
  EXPECT_FALSE(FoldsModeFromName("random").has_value());
}

TEST(FoldSpread, IsTheMeanAndTheSampleStandardDeviation) {
  const Spread s = SpreadOf({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.folds, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-12);  // numpy.std(ddof=1)
  EXPECT_EQ(SpreadOf({0.7}).sd, 0.0);
  EXPECT_EQ(SpreadOf({}).folds, 0);
}

class FoldData : public SynthWalkTest {
 protected:
  FoldData() : SynthWalkTest("eval-folds", 14, 5) {}
};

TEST_F(FoldData, SubsetDirectoryHoldsTheSourceEntriesOfItsBlocksInTimeOrder) {
  auto plan = PlanFolds(ds_.events.size(), 3, FoldsMode::kOthers);
  ASSERT_TRUE(plan.ok());
  const std::vector<FoldBlock> blocks = {plan->blocks[0], plan->blocks[2]};
  ASSERT_TRUE(WriteDatasetSubset(ds_, blocks, dir_ / "subset").ok());
  auto subset = LoadDataset(dir_ / "subset");
  ASSERT_TRUE(subset.ok()) << subset.status().ToString();
  std::vector<std::string> expected_ids;
  for (const FoldBlock& b : blocks)
    for (std::size_t i = b.begin; i < b.end; ++i) expected_ids.push_back(ds_.events[i].id);
  ASSERT_EQ(subset->events.size(), expected_ids.size());
  // The source entries, byte for byte the same JSON objects.
  std::map<std::string, json> source;
  for (const json& o : ReadJson(ds_.dir / "data.json")) source[o["id"].get<std::string>()] = o;
  const json written = ReadJson(dir_ / "subset" / "data.json");
  ASSERT_EQ(written.size(), expected_ids.size());
  for (std::size_t i = 0; i < expected_ids.size(); ++i) {
    EXPECT_EQ(subset->events[i].id, expected_ids[i]);
    EXPECT_EQ(written[i], source.at(expected_ids[i]));
    EXPECT_EQ(subset->events[i].start, SubsetDataset(ds_, blocks).events[i].start);
    std::ifstream a(subset->events[i].image_path, std::ios::binary),
        b(ds_.dir / "images" / (expected_ids[i] + ".jpg"), std::ios::binary);
    std::stringstream sa, sb;
    sa << a.rdbuf();
    sb << b.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << "image of " << expected_ids[i];
  }
}

TEST_F(FoldData, AggregatesAreMeansOverFoldsAndPooledIsOneComputationOverAllFolds) {
  const std::vector<std::string> conditions = {"nomem", "stm", "stm+ltm"};
  auto plan = PlanFolds(ds_.events.size(), 3, FoldsMode::kForward);
  ASSERT_TRUE(plan.ok());
  const FoldsRunOutput run = MakeFoldsRun(ds_, *plan, conditions);
  const FoldsFigures f = SummarizeFolds(ds_, *plan, conditions, run, TestTransitionAllowed);

  ASSERT_EQ(f.blocks.size(), 3u);
  EXPECT_EQ(f.blocks[1].first_id, ds_.events[plan->blocks[1].begin].id);
  EXPECT_EQ(f.blocks[1].last_id, ds_.events[plan->blocks[1].end - 1].id);
  EXPECT_EQ(f.calibrated_equals_cold, (std::vector<std::string>{"nomem", "stm"}));
  ASSERT_EQ(f.runs.size(), 5u);  // 3 cold + calibrated for folds 2 and 3
  ASSERT_EQ(f.cold.size(), 3u);
  ASSERT_EQ(f.calibrated.size(), 1u);
  EXPECT_EQ(f.calibrated[0].condition, "stm+ltm");
  EXPECT_EQ(f.calibrated[0].folds, (std::vector<int>{2, 3}));
  EXPECT_EQ(f.cold[2].folds, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(f.cold_on_calibrated_folds[2].folds, (std::vector<int>{2, 3}));

  for (const auto& [aggregate, run_name] :
       {std::pair{&f.cold[0], kColdRun}, std::pair{&f.calibrated[0], kCalibratedRun},
        std::pair{&f.cold_on_calibrated_folds[2], kColdRun}}) {
    std::vector<double> acc, f1;
    std::vector<EvalRecord> pooled;
    for (const FoldRunFigures& r : f.runs) {
      if (r.info.run != run_name) continue;
      if (std::find(aggregate->folds.begin(), aggregate->folds.end(), r.info.fold) == aggregate->folds.end())
        continue;
      for (const ConditionSummary& s : r.conditions) {
        if (s.condition != aggregate->condition) continue;
        acc.push_back(s.accuracy);
        f1.push_back(s.weighted.f1);
      }
      for (const EvalRecord& rec : run.records)
        if (rec.fold == r.info.fold && rec.run == run_name && rec.condition == aggregate->condition)
          pooled.push_back(rec);
    }
    EXPECT_DOUBLE_EQ(aggregate->accuracy.mean, SpreadOf(acc).mean);
    EXPECT_DOUBLE_EQ(aggregate->weighted_f1.sd, SpreadOf(f1).sd);
    const ConditionSummary expected = Summarize(aggregate->condition, pooled, TestTransitionAllowed);
    EXPECT_EQ(aggregate->pooled.evaluated, expected.evaluated);
    EXPECT_DOUBLE_EQ(aggregate->pooled.weighted.f1, expected.weighted.f1);
    EXPECT_DOUBLE_EQ(aggregate->pooled.brier, expected.brier);
    EXPECT_DOUBLE_EQ(aggregate->pooled.ece, expected.ece);
    EXPECT_EQ(aggregate->pooled.unsafe_transitions, expected.unsafe_transitions);
  }
  // Pooled over all folds of the cold run: every event of the recording once.
  EXPECT_EQ(f.cold[0].pooled.evaluated, static_cast<int>(ds_.events.size()));
  // Each block is its own session: its first event has no previous mode.
  EXPECT_EQ(f.cold[0].pooled.transitions_checked, static_cast<int>(ds_.events.size()) - 3);
  // The calibrated records differ from the cold ones (offset 1), and so do the figures.
  EXPECT_NE(f.calibrated[0].pooled.accuracy, f.cold_on_calibrated_folds[2].pooled.accuracy);

  const std::string table = FormatFoldsTable(f);
  EXPECT_NE(table.find("3 folds, mode forward, 14 events"), std::string::npos) << table;
  EXPECT_NE(table.find("calibrated = cold for NoMem, STMOnly"), std::string::npos) << table;
  EXPECT_NE(table.find("cold (same folds)"), std::string::npos) << table;
  EXPECT_NE(table.find("pooled"), std::string::npos) << table;
}

}  // namespace
}  // namespace locomem::eval
