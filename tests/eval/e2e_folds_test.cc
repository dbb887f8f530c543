// `locomem eval --folds K` through the real binaries, checked against a
// recomputation: the fold boundaries; each fold's cold figures against a
// separate `locomem eval` of that block alone (written as its own dataset);
// each calibrated fold against a separate run with --calibrate on the
// calibration blocks; the pooled and per-fold figures against metrics
// recomputed from the --predictions lines. Plus usage errors and Ctrl-C.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "cli_fixture.h"
#include "locomem/agent/agent_factory.h"
#include "locomem/eval/fold_figures.h"
#include "locomem/eval/metrics.h"
#include "support/process.h"

namespace locomem::eval {
namespace {

namespace fs = std::filesystem;
using e2e::Slurp;
using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;
using nlohmann::json;

constexpr int kEvents = 25;
constexpr int kFolds = 3;
const std::vector<std::string> kConditions = {"nomem", "stm", "stm+ltm"};
const std::vector<std::string> kTypes = {"Clear", "Vague", "Safety-Critical"};

json ReadJson(const fs::path& p) {
  return json::parse(Slurp(p));
}

// Figures must be equal up to the last bits of a double printed by JSON.
void ExpectNumber(const json& got, const json& want, const std::string& what) {
  if (want.is_null()) {
    EXPECT_TRUE(got.is_null()) << what << ": " << got;
    return;
  }
  ASSERT_TRUE(got.is_number()) << what << ": " << got;
  EXPECT_NEAR(got.get<double>(), want.get<double>(), 1e-12) << what;
}

// The figures a fold reports for one condition against those of a
// separate run (a `conditions[]` entry of --json): same definitions.
void ExpectSameFigures(const json& fold, const json& single, const std::string& what) {
  for (const char* key : {"events", "errors", "evaluated", "unsafe_transitions", "transitions_checked"})
    EXPECT_EQ(fold[key], single[key]) << what << " " << key;
  for (const char* key : {"accuracy", "brier", "ece"}) ExpectNumber(fold[key], single[key], what + " " + key);
  for (const char* key : {"precision", "recall", "f1"})
    ExpectNumber(fold["weighted"][key], single["weighted"][key], what + " weighted." + key);
  for (const std::string& t : kTypes) {
    EXPECT_EQ(fold["by_command_type"][t]["support"], single["by_command_type"][t]["support"])
        << what << " " << t;
    for (const char* key : {"f1", "accuracy"}) {
      ExpectNumber(fold["by_command_type"][t][key], single["by_command_type"][t][key],
                   what + " " + t + "." + key);
    }
  }
}

// The figures recomputed from --predictions lines (one run, one condition).
json Recompute(const std::vector<json>& lines, const agent::SafetyGuard& guard) {
  std::vector<int> y_true, y_pred;
  std::vector<double> conf;
  std::vector<bool> correct;
  std::map<std::string, std::pair<std::vector<int>, std::vector<int>>> by_type;
  int unsafe = 0, checked = 0;
  for (const json& p : lines) {
    const int t = ModeIndex(*ModeFromName(p["true_mode"].get<std::string>()));
    const int y = ModeIndex(*ModeFromName(p["predicted_mode"].get<std::string>()));
    y_true.push_back(t);
    y_pred.push_back(y);
    conf.push_back(p["confidence"].get<double>());
    correct.push_back(t == y);
    by_type[p["command_type"].get<std::string>()].first.push_back(t);
    by_type[p["command_type"].get<std::string>()].second.push_back(y);
    if (p["previous_true_mode"].is_string()) {
      ++checked;
      if (!guard.Allowed(*ModeFromName(p["previous_true_mode"].get<std::string>()),
                         *ModeFromName(p["predicted_mode"].get<std::string>())))
        ++unsafe;
    }
  }
  const ClassificationReport r = Classify(y_true, y_pred);
  json j = {{"events", lines.size()},
            {"errors", 0},
            {"evaluated", lines.size()},
            {"accuracy", r.accuracy},
            {"weighted",
             {{"precision", r.weighted.precision}, {"recall", r.weighted.recall}, {"f1", r.weighted.f1}}},
            {"brier", BrierScore(conf, correct)},
            {"ece", ExpectedCalibrationError(conf, correct)},
            {"unsafe_transitions", unsafe},
            {"transitions_checked", checked}};
  for (const std::string& t : kTypes) {
    const auto it = by_type.find(t);
    if (it == by_type.end()) {
      j["by_command_type"][t] = {{"support", 0}, {"f1", nullptr}, {"accuracy", nullptr}};
      continue;
    }
    const ClassificationReport tr = Classify(it->second.first, it->second.second);
    j["by_command_type"][t] = {
        {"support", it->second.first.size()}, {"f1", tr.weighted.f1}, {"accuracy", tr.accuracy}};
  }
  return j;
}

class EvalFolds : public e2e::CliTest {
 protected:
  EvalFolds() : CliTest("eval-folds-cli") {}

  void SetUp() override {
    CliTest::SetUp();
    // Every event is refined under STM+LTM (clarity never exceeds 1.0), so
    // LTM is read at every event and the calibration shows in the answers.
    std::ofstream(dir_ / "refine.yaml") << "threshold: {base: 1.0, step: 0.0, max: 1.0}\n";
  }

  std::optional<int> Eval(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), "eval");
    return Run("clients/cli/locomem", args, log, std::chrono::seconds(200));
  }

  // The walk's entries in time order (the test's own reading of data.json).
  std::vector<json> Entries(const std::string& name) {
    std::vector<json> entries;
    for (const json& e : ReadJson(dir_ / name / "data.json")) entries.push_back(e);
    std::stable_sort(entries.begin(), entries.end(), [](const json& a, const json& b) {
      return a["timestamp_start"].get<std::string>() < b["timestamp_start"].get<std::string>();
    });
    return entries;
  }

  // Writes entries [begin, end) of each range as a dataset directory.
  void WriteBlocks(const std::string& walk, const std::vector<json>& entries,
                   const std::vector<std::pair<std::size_t, std::size_t>>& ranges, const std::string& name) {
    fs::create_directories(dir_ / name / "images");
    json out = json::array();
    for (const auto& [begin, end] : ranges) {
      for (std::size_t i = begin; i < end; ++i) {
        out.push_back(entries[i]);
        const std::string image = entries[i]["id"].get<std::string>() + ".jpg";
        fs::copy_file(dir_ / walk / "images" / image, dir_ / name / "images" / image);
      }
    }
    std::ofstream(dir_ / name / "data.json") << out.dump(2);
  }
};

// Block b of n events in K folds: [floor(b*n/K), floor((b+1)*n/K)).
std::pair<std::size_t, std::size_t> Block(int b) {
  return {static_cast<std::size_t>(b * kEvents / kFolds),
          static_cast<std::size_t>((b + 1) * kEvents / kFolds)};
}

const json& RunOf(const json& folds, int fold, const std::string& run) {
  for (const json& r : folds["runs"])
    if (r["fold"] == fold && r["run"] == run) return r;
  static const json none;
  ADD_FAILURE() << "no run " << run << " for fold " << fold;
  return none;
}

TEST_F(EvalFolds, EveryFigureEqualsItsRecomputation) {
  Synth("walk", kEvents, 14);
  const std::string config = (dir_ / "refine.yaml").string();
  ASSERT_EQ(Eval({"--data", (dir_ / "walk").string(), "--folds", std::to_string(kFolds), "--config", config,
                  "--json", (dir_ / "folds.json").string(), "--predictions", (dir_ / "pred.jsonl").string(),
                  "--work-dir", (dir_ / "work").string()},
                 "folds.log"),
            0)
      << Slurp(dir_ / "folds.log");
  const json out = ReadJson(dir_ / "folds.json");
  const json& f = out["folds"];
  EXPECT_EQ(f["k"], kFolds);
  EXPECT_EQ(f["mode"], "others");
  EXPECT_EQ(f["events"], kEvents);
  EXPECT_EQ(f["calibrated_equals_cold"], json::array({"nomem", "stm"}));
  EXPECT_TRUE(out["conditions"].empty());
  // Progress named the fold and the run.
  EXPECT_NE(Slurp(dir_ / "folds.log").find("fold 3/3 calibrated"), std::string::npos)
      << Slurp(dir_ / "folds.log");

  // Fold boundaries.
  const std::vector<json> entries = Entries("walk");
  ASSERT_EQ(f["blocks"].size(), static_cast<std::size_t>(kFolds));
  for (int b = 0; b < kFolds; ++b) {
    const auto [begin, end] = Block(b);
    const json& block = f["blocks"][static_cast<std::size_t>(b)];
    EXPECT_EQ(block["fold"], b + 1);
    EXPECT_EQ(block["first_index"], begin);
    EXPECT_EQ(block["end_index"], end);
    EXPECT_EQ(block["first_id"], entries[begin]["id"]);
    EXPECT_EQ(block["last_id"], entries[end - 1]["id"]);
  }

  double calibration_effect = 0.0;
  for (int b = 0; b < kFolds; ++b) {
    const std::string fold = std::to_string(b + 1);
    // Cold: the block alone, as its own dataset, in a separate run.
    WriteBlocks("walk", entries, {Block(b)}, "block" + fold);
    ASSERT_EQ(Eval({"--data", (dir_ / ("block" + fold)).string(), "--config", config, "--json",
                    (dir_ / ("cold" + fold + ".json")).string(), "--quiet"},
                   "cold" + fold + ".log"),
              0)
        << Slurp(dir_ / ("cold" + fold + ".log"));
    const json cold = ReadJson(dir_ / ("cold" + fold + ".json"));
    const json& cold_run = RunOf(f, b + 1, "cold");
    ASSERT_EQ(cold["conditions"].size(), kConditions.size());
    for (const json& c : cold["conditions"]) {
      const std::string cond = c["condition"].get<std::string>();
      ExpectSameFigures(cold_run["figures"][cond], c, "fold " + fold + " cold " + cond);
    }

    // Calibrated: the other blocks through --calibrate, in a separate run.
    std::vector<std::pair<std::size_t, std::size_t>> others;
    std::vector<int> other_folds;
    for (int o = 0; o < kFolds; ++o) {
      if (o == b) continue;
      others.push_back(Block(o));
      other_folds.push_back(o + 1);
    }
    WriteBlocks("walk", entries, others, "others" + fold);
    ASSERT_EQ(Eval({"--data", (dir_ / ("block" + fold)).string(), "--calibrate",
                    (dir_ / ("others" + fold)).string(), "--conditions", "stm+ltm", "--config", config,
                    "--json", (dir_ / ("cal" + fold + ".json")).string(), "--quiet"},
                   "cal" + fold + ".log"),
              0)
        << Slurp(dir_ / ("cal" + fold + ".log"));
    const json cal = ReadJson(dir_ / ("cal" + fold + ".json"));
    const json& cal_run = RunOf(f, b + 1, "calibrated");
    EXPECT_EQ(cal_run["conditions"], json::array({"stm+ltm"}));
    EXPECT_EQ(cal_run["calibration_blocks"], json(other_folds));
    EXPECT_EQ(cal_run["calibration_events"], cal["run"]["calibration_events"]);
    EXPECT_EQ(cal_run["calibration_events"], kEvents - static_cast<int>(Block(b).second - Block(b).first));
    ExpectSameFigures(cal_run["figures"]["stm+ltm"], cal["conditions"][0], "fold " + fold + " calibrated");
    // --work-dir keeps the calibration set: exactly the other blocks' entries.
    EXPECT_EQ(ReadJson(dir_ / "work" / ("fold-" + fold + "-calibration") / "data.json"),
              ReadJson(dir_ / ("others" + fold) / "data.json"));
    calibration_effect += std::abs(cal_run["figures"]["stm+ltm"]["brier"].get<double>() -
                                   cold_run["figures"]["stm+ltm"]["brier"].get<double>());
  }
  // Otherwise the comparisons above could not tell a calibrated run from a cold one.
  EXPECT_GT(calibration_effect, 0.0) << "calibration changed nothing on this walk";

  // Pooled and per-fold figures from the --predictions lines.
  std::map<std::pair<std::string, std::string>, std::vector<json>> pooled;  // (run, condition)
  std::map<std::tuple<int, std::string, std::string>, std::vector<json>> per_fold;
  std::ifstream pred(dir_ / "pred.jsonl");
  for (std::string line; std::getline(pred, line);) {
    const json p = json::parse(line);
    ASSERT_TRUE(p["fold"].is_number() && p["run"].is_string()) << line;
    const std::string run = p["run"].get<std::string>(), cond = p["condition"].get<std::string>();
    pooled[{run, cond}].push_back(p);
    per_fold[{p["fold"].get<int>(), run, cond}].push_back(p);
  }
  EXPECT_EQ(pooled.size(), 4u);  // cold x 3 conditions + calibrated stm+ltm
  // Named defaults, not temporaries: GCC 12 at -O3 reports a false
  // maybe-uninitialized for a temporary config's strings (GCC bug 107138).
  const agent::AgentConfig defaults;
  auto guard = agent::MakeSafetyGuard(defaults);
  ASSERT_TRUE(guard.ok());
  for (const auto& [key, lines] : pooled) {
    const auto& [run, cond] = key;
    EXPECT_EQ(lines.size(), static_cast<std::size_t>(kEvents)) << run << " " << cond;
    const json& agg = f["aggregate"][run][cond];
    ExpectSameFigures(agg["pooled"], Recompute(lines, *guard), "pooled " + run + " " + cond);
    std::vector<double> acc, f1, brier;
    for (int b = 1; b <= kFolds; ++b) {
      const json fold = Recompute(per_fold[{b, run, cond}], *guard);
      ExpectSameFigures(RunOf(f, b, run)["figures"][cond], fold,
                        "fold " + std::to_string(b) + " " + run + " " + cond);
      acc.push_back(fold["accuracy"].get<double>());
      f1.push_back(fold["weighted"]["f1"].get<double>());
      brier.push_back(fold["brier"].get<double>());
    }
    EXPECT_EQ(agg["folds"], json::array({1, 2, 3}));
    ExpectNumber(agg["accuracy"]["mean"], SpreadOf(acc).mean, "mean accuracy " + run + " " + cond);
    ExpectNumber(agg["weighted_f1"]["sd"], SpreadOf(f1).sd, "sd F1 " + run + " " + cond);
    ExpectNumber(agg["brier"]["sd"], SpreadOf(brier).sd, "sd Brier " + run + " " + cond);
  }
  // The table on stdout.
  const std::string log = Slurp(dir_ / "folds.log");
  EXPECT_NE(log.find("Time-ordered cross-validation: 3 folds, mode others, 25 events"), std::string::npos)
      << log;
  EXPECT_NE(log.find("calibrated = cold for NoMem, STMOnly"), std::string::npos) << log;
}

TEST_F(EvalFolds, ForwardChainingCalibratesOnTheBlocksBefore) {
  Synth("walk", kEvents, 15);
  const std::string config = (dir_ / "refine.yaml").string();
  ASSERT_EQ(
      Eval({"--data", (dir_ / "walk").string(), "--folds", std::to_string(kFolds), "--folds-mode", "forward",
            "--conditions", "stm+ltm", "--config", config, "--json", (dir_ / "fwd.json").string(), "--quiet"},
           "fwd.log"),
      0)
      << Slurp(dir_ / "fwd.log");
  const json f = ReadJson(dir_ / "fwd.json")["folds"];
  EXPECT_EQ(f["mode"], "forward");
  std::vector<std::string> runs;
  for (const json& r : f["runs"])
    runs.push_back(std::to_string(r["fold"].get<int>()) + r["run"].get<std::string>());
  EXPECT_EQ(runs, (std::vector<std::string>{"1cold", "2cold", "2calibrated", "3cold", "3calibrated"}));
  EXPECT_EQ(f["aggregate"]["calibrated"]["stm+ltm"]["folds"], json::array({2, 3}));
  EXPECT_EQ(f["aggregate"]["cold_on_calibrated_folds"]["stm+ltm"]["folds"], json::array({2, 3}));
  EXPECT_EQ(f["aggregate"]["cold"]["stm+ltm"]["folds"], json::array({1, 2, 3}));

  // Fold 3 is calibrated on blocks 1 and 2 only: as --calibrate with them.
  const std::vector<json> entries = Entries("walk");
  WriteBlocks("walk", entries, {Block(2)}, "block3");
  WriteBlocks("walk", entries, {Block(0), Block(1)}, "before3");
  ASSERT_EQ(
      Eval({"--data", (dir_ / "block3").string(), "--calibrate", (dir_ / "before3").string(), "--conditions",
            "stm+ltm", "--config", config, "--json", (dir_ / "cal3.json").string(), "--quiet"},
           "cal3.log"),
      0)
      << Slurp(dir_ / "cal3.log");
  const json cal = ReadJson(dir_ / "cal3.json");
  const json& run = RunOf(f, 3, "calibrated");
  EXPECT_EQ(run["calibration_blocks"], json::array({1, 2}));
  EXPECT_EQ(run["calibration_events"], static_cast<int>(Block(1).second));
  ExpectSameFigures(run["figures"]["stm+ltm"], cal["conditions"][0], "fold 3 forward");
}

TEST_F(EvalFolds, BadValuesAreUsageErrors) {
  Synth("walk", 6, 2);
  Synth("calib", 3, 3);
  const std::string walk = (dir_ / "walk").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--folds", "1"}, "--folds must be at least 2 (got 1)"},
      {{"--folds", "0"}, "--folds must be at least 2"},
      {{"--folds", "three"}, "--folds must be a whole number"},
      {{"--folds", "7"}, "--folds 7 is more than the 6 events"},
      {{"--folds", "3", "--calibrate", (dir_ / "calib").string()},
       "--folds and --calibrate cannot be combined"},
      {{"--folds", "3", "--folds-mode", "sideways"}, "--folds-mode must be 'others' or 'forward'"},
      {{"--folds-mode", "forward"}, "--folds-mode needs --folds K"},
      {{"--folds", "3", "--report", (dir_ / "report").string()}, "--report is not available with --folds"},
  };
  int n = 0;
  for (const auto& [args, message] : cases) {
    std::vector<std::string> full = {"--data", walk};
    full.insert(full.end(), args.begin(), args.end());
    const std::string log = "bad" + std::to_string(++n) + ".log";
    EXPECT_EQ(Eval(full, log), 2) << message << "\n" << Slurp(dir_ / log);
    EXPECT_NE(Slurp(dir_ / log).find(message), std::string::npos) << Slurp(dir_ / log);
  }
  EXPECT_FALSE(fs::exists(dir_ / "report"));
  ASSERT_EQ(Eval({"--help"}, "help.log"), 0);
  const std::string help = Slurp(dir_ / "help.log");
  EXPECT_NE(help.find("--folds"), std::string::npos) << help;
  EXPECT_NE(help.find("--folds-mode"), std::string::npos) << help;
  EXPECT_NE(help.find("never read LTM"), std::string::npos) << help;
}

TEST_F(EvalFolds, SigintStopsCleanlyAndReportsTheFoldsDone) {
  Synth("walk", 120, 16);
  std::string error;
  auto child =
      ChildProcess::Start(ChildProcess::Options::Command(
                              BinaryPath("clients/cli/locomem"),
                              {"eval", "--data", (dir_ / "walk").string(), "--folds", "3", "--json",
                               (dir_ / "out.json").string(), "--predictions", (dir_ / "pred.jsonl").string()},
                              (dir_ / "eval.log").string()),
                          &error);
  ASSERT_NE(child, nullptr) << error;
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] { return Slurp(dir_ / "eval.log").find("fold 1/3 cold") != std::string::npos; },
      std::chrono::seconds(120)))
      << Slurp(dir_ / "eval.log");
  ::kill(child->pid(), SIGINT);
  const auto rc = child->Wait(std::chrono::seconds(120));
  ASSERT_TRUE(rc.has_value()) << "locomem eval --folds did not stop after SIGINT";
  if (*rc == 0) GTEST_SKIP() << "the run finished before SIGINT arrived (machine too fast for this check)";
  EXPECT_EQ(*rc, 130) << Slurp(dir_ / "eval.log");
  const json j = ReadJson(dir_ / "out.json");
  EXPECT_EQ(j["run"]["interrupted"], true);
  ASSERT_TRUE(j.contains("folds"));
  int lines = 0;
  std::ifstream pred(dir_ / "pred.jsonl");
  for (std::string line; std::getline(pred, line);) ++lines;
  EXPECT_GT(lines, 0);
  EXPECT_LT(lines, 3 * 120 + 120);
  EXPECT_EQ(j["folds"]["aggregate"]["cold"]["nomem"]["pooled"]["evaluated"].get<int>() +
                j["folds"]["aggregate"]["cold"]["stm"]["pooled"]["evaluated"].get<int>() +
                j["folds"]["aggregate"]["cold"]["stm+ltm"]["pooled"]["evaluated"].get<int>() +
                j["folds"]["aggregate"]["calibrated"]["stm+ltm"]["pooled"]["evaluated"].get<int>(),
            lines);
  EXPECT_NE(Slurp(dir_ / "eval.log").find("interrupted"), std::string::npos);
}

}  // namespace
}  // namespace locomem::eval
