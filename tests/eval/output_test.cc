// JSON schema stability (golden key set), predictions JSONL, and the HTML /
// Markdown report built from a tiny synthetic dataset.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "locomem/eval/json_output.h"
#include "locomem/eval/report.h"
#include "locomem/synth/synth.h"
#include "test_records.h"

namespace locomem::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class EvalOutput : public SynthWalkTest {
 protected:
  EvalOutput() : SynthWalkTest("eval-output", 14, 3) {}
};

void Flatten(const json& j, const std::string& prefix, std::set<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
      out.insert(key);
      Flatten(it.value(), key, out);
    }
  } else if (j.is_array() && !j.empty() && j.front().is_object()) {
    Flatten(j.front(), prefix + "[]", out);
  }
}

// The outputs of a --folds run: the records of MakeFoldsRun and their figures.
EvalResult MakeFoldsResult(const Dataset& ds, FoldsMode mode) {
  const std::vector<std::string> conditions = {"nomem", "stm", "stm+ltm"};
  auto plan = PlanFolds(ds.events.size(), 3, mode);
  EXPECT_TRUE(plan.ok()) << plan.status().ToString();
  EvalResult r;
  r.meta.dataset = ds.dir.string();
  r.meta.conditions = conditions;
  const FoldsRunOutput run = MakeFoldsRun(ds, *plan, conditions);
  r.folds = SummarizeFolds(ds, *plan, conditions, run, TestTransitionAllowed);
  r.records = run.records;
  return r;
}

TEST_F(EvalOutput, JsonKeySetMatchesTheGoldenSchema) {
  const EvalResult r = MakeResult(ds_, {"nomem", "stm", "stm+ltm"});
  std::set<std::string> keys;
  Flatten(ResultToJson(r), "", keys);
  // The golden set is the union of a plain run's keys and a --folds run's.
  Flatten(ResultToJson(MakeFoldsResult(ds_, FoldsMode::kOthers)), "", keys);
  const fs::path golden = fs::path(LOCOMEM_SOURCE_DIR) / "tests/eval/fixtures/json_schema_keys.txt";
  if (std::getenv("LOCOMEM_UPDATE_GOLDEN") != nullptr) {
    std::ofstream out(golden);
    for (const auto& k : keys) out << k << "\n";
  }
  std::ifstream in(golden);
  ASSERT_TRUE(in) << "missing " << golden << " (run with LOCOMEM_UPDATE_GOLDEN=1 once, then review it)";
  std::set<std::string> expected;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) expected.insert(line);
  for (const auto& k : expected) EXPECT_TRUE(keys.count(k)) << "key removed from the JSON schema: " << k;
  for (const auto& k : keys) EXPECT_TRUE(expected.count(k)) << "key added without updating the golden: " << k;
  EXPECT_EQ(ResultToJson(r)["schema_version"], kSchemaVersion);
}

TEST_F(EvalOutput, EmptyCommandTypeIsNullNotZero) {
  Dataset clear_only = ds_;
  for (auto& e : clear_only.events) e.command_type = CommandType::kClear;
  const EvalResult r = MakeResult(clear_only, {"nomem"});
  const json j = SummaryToJson(r.summaries.at(0));
  EXPECT_EQ(j["by_command_type"]["Vague"]["support"], 0);
  EXPECT_TRUE(j["by_command_type"]["Vague"]["f1"].is_null());
  EXPECT_TRUE(j["by_command_type"]["Safety-Critical"]["accuracy"].is_null());
  EXPECT_TRUE(j["by_command_type"]["Clear"]["f1"].is_number());
  EXPECT_EQ(j["by_command_type"]["Clear"]["support"], static_cast<int>(clear_only.events.size()));
}

TEST_F(EvalOutput, FiguresFollowTheRecords) {
  const EvalResult r = MakeResult(ds_, {"nomem", "stm+ltm"});
  ASSERT_EQ(r.summaries.size(), 2u);
  const auto& s = r.summaries[0];
  EXPECT_EQ(s.events, static_cast<int>(ds_.events.size()));
  EXPECT_EQ(s.refined.count, 1);
  EXPECT_EQ(s.guard.overrides, 1);
  EXPECT_EQ(s.transitions_checked, static_cast<int>(ds_.events.size()) - 1);
  EXPECT_EQ(s.latency_ms.count("perceive"), 1u);
  EXPECT_EQ(s.latency_ms.at("client_total").count, static_cast<int>(ds_.events.size()));
  ASSERT_EQ(r.refinements.size(), 2u);
  EXPECT_EQ(r.refinements[0].count, 1);
}

TEST_F(EvalOutput, PredictionsJsonlHasOneObjectPerEventAndCondition) {
  const EvalResult r = MakeResult(ds_, {"nomem", "stm"});
  const fs::path p = dir_ / "pred.jsonl";
  ASSERT_TRUE(WritePredictionsJsonl(p, r.records).ok());
  std::ifstream in(p);
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    const json j = json::parse(line);
    for (const char* key :
         {"id", "condition", "command_type", "true_mode", "predicted_mode", "confidence", "vagueness",
          "discrepancy", "clarity", "refined", "guard_override", "backend", "latency"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
  }
  EXPECT_EQ(lines, static_cast<int>(2 * ds_.events.size()));
}

TEST_F(EvalOutput, FoldRunsPutFoldAndRunOnEveryPredictionLine) {
  const EvalResult plain = MakeResult(ds_, {"nomem"});
  EXPECT_FALSE(RecordToJson(plain.records.at(0)).contains("fold"));
  EXPECT_FALSE(RecordToJson(plain.records.at(0)).contains("run"));
  const EvalResult folds = MakeFoldsResult(ds_, FoldsMode::kForward);
  std::set<std::pair<int, std::string>> seen;
  for (const EvalRecord& rec : folds.records) {
    const json j = RecordToJson(rec);
    ASSERT_TRUE(j.contains("fold") && j.contains("run")) << j.dump();
    seen.insert({j["fold"].get<int>(), j["run"].get<std::string>()});
  }
  // Forward chaining: block 1 has nothing before it, so no calibrated run.
  const std::set<std::pair<int, std::string>> expected = {
      {1, "cold"}, {2, "cold"}, {2, "calibrated"}, {3, "cold"}, {3, "calibrated"}};
  EXPECT_EQ(seen, expected);
  const json j = ResultToJson(folds);
  EXPECT_TRUE(j["conditions"].empty()) << "a --folds run reports under folds only";
  EXPECT_EQ(j["folds"]["mode"], "forward");
  EXPECT_EQ(j["folds"]["aggregate"]["calibrated"]["stm+ltm"]["folds"], json::array({2, 3}));
  EXPECT_FALSE(j["folds"]["aggregate"]["calibrated"].contains("nomem"));
  EXPECT_EQ(j["folds"]["calibrated_equals_cold"], json::array({"nomem", "stm"}));
}

TEST_F(EvalOutput, ReportHasEverySectionAndIsSelfContained) {
  const EvalResult r = MakeResult(ds_, {"nomem", "stm", "stm+ltm"});
  ASSERT_TRUE(WriteReport(dir_ / "report", r).ok());
  std::ifstream in(dir_ / "report" / "report.html");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string html = ss.str();
  for (const char* id : {"run", "ablation", "by-command-type", "confusion", "error-rate", "per-class",
                         "distributions", "refinement", "safety", "latency"}) {
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\">"), std::string::npos) << id;
  }
  EXPECT_NE(html.find("paper NoMem"), std::string::npos);
  EXPECT_NE(html.find("0.90"), std::string::npos);  // the paper's STM+LTM F1 beside ours
  // 3 heat maps (12x12 cells each), KDE curves, bars.
  std::size_t cells = 0;
  for (std::size_t pos = 0; (pos = html.find("class=\"cell\"", pos)) != std::string::npos; ++pos) ++cells;
  EXPECT_EQ(cells, 3u * 144u);
  EXPECT_NE(html.find("class=\"kde\""), std::string::npos);
  EXPECT_NE(html.find("class=\"bar\""), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  std::ifstream md(dir_ / "report" / "summary.md");
  std::stringstream ms;
  ms << md.rdbuf();
  EXPECT_NE(ms.str().find("| STM+LTM |"), std::string::npos);
  EXPECT_NE(ms.str().find("## Weighted F1 by command type"), std::string::npos);
}

}  // namespace
}  // namespace locomem::eval
