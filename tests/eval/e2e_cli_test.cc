// End-to-end through the binaries: locomem-synth writes a walk, `locomem
// eval` replays it in-process and writes --json, --predictions and --report;
// SIGINT stops a run cleanly; bad arguments fail with a message.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.h"
#include "locomem/condition.h"
#include "support/process.h"

namespace locomem::eval {
namespace {

namespace fs = std::filesystem;
using e2e::Slurp;
using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;

using nlohmann::json;

class EvalCli : public e2e::CliTest {
 protected:
  EvalCli() : CliTest("eval-cli") {}
};

TEST_F(EvalCli, WritesJsonPredictionsAndReport) {
  Synth("walk", 16, 4);
  const auto rc =
      Run("clients/cli/locomem",
          {"eval", "--data", (dir_ / "walk").string(), "--json", (dir_ / "out.json").string(),
           "--predictions", (dir_ / "pred.jsonl").string(), "--report", (dir_ / "report").string()},
          "eval.log");
  ASSERT_EQ(rc, 0) << Slurp(dir_ / "eval.log");
  const json j = json::parse(Slurp(dir_ / "out.json"));
  EXPECT_EQ(j["schema_version"], 1);
  EXPECT_EQ(j["run"]["interrupted"], false);
  EXPECT_EQ(j["run"]["dataset_events"], 16);
  ASSERT_EQ(j["conditions"].size(), 3u);
  EXPECT_EQ(j["conditions"][0]["condition"], "nomem");
  EXPECT_EQ(j["conditions"][2]["condition"], "stm+ltm");
  for (const auto& c : j["conditions"]) {
    EXPECT_EQ(c["evaluated"], 16);
    EXPECT_TRUE(c["weighted"]["f1"].is_number());
    EXPECT_TRUE(c["latency_ms"].contains("client_total"));
  }
  std::ifstream pred(dir_ / "pred.jsonl");
  int lines = 0;
  for (std::string line; std::getline(pred, line);) {
    const json p = json::parse(line);
    EXPECT_TRUE(p["predicted_mode"].is_string()) << line;
    EXPECT_TRUE(p["needs_confirmation"].is_boolean()) << line;
    ++lines;
  }
  EXPECT_EQ(lines, 48);
  for (const auto& c : j["conditions"]) {
    EXPECT_LE(c["confirmation"]["wrong_flagged"], c["confirmation"]["wrong"]);
    EXPECT_LE(c["confirmation"]["wrong_confident"], c["confirmation"]["wrong"]);
  }
  const std::string html = Slurp(dir_ / "report" / "report.html");
  EXPECT_NE(html.find("id=\"ablation\""), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "report" / "summary.md").find("## Ablation"), std::string::npos);
  // The progress bar went to stderr with a running accuracy.
  EXPECT_NE(Slurp(dir_ / "eval.log").find("acc "), std::string::npos);
}

// Site calibration through the binaries: `memory import` stores the walk and
// the fusion model fitted on it, `memory model show` prints that model,
// `memory fit --out` writes one without storing, and a calibrated eval fits
// its own.
TEST_F(EvalCli, ImportFitsAndStoresTheFusionModel) {
  Synth("walk", 30, 7);
  const std::string db = (dir_ / "site.db").string();
  ASSERT_EQ(Run("clients/cli/locomem", {"memory", "import", "--data", (dir_ / "walk").string(), "--db", db},
                "import.log"),
            0)
      << Slurp(dir_ / "import.log");
  const std::string imported = Slurp(dir_ / "import.log");
  EXPECT_NE(imported.find("imported 30 labelled events"), std::string::npos) << imported;
  EXPECT_NE(imported.find("clear_command"), std::string::npos) << imported;
  EXPECT_NE(imported.find("out of fold (30 events"), std::string::npos) << imported;
  EXPECT_NE(imported.find("stored fusion model fusion-v1-"), std::string::npos) << imported;

  // The command's own --db (before the subcommand) is the import's too.
  Synth("small", 6, 9);
  ASSERT_EQ(Run("clients/cli/locomem",
                {"memory", "--db", (dir_ / "other.db").string(), "import", "--data",
                 (dir_ / "small").string(), "--no-fit"},
                "import-parent.log"),
            0)
      << Slurp(dir_ / "import-parent.log");
  EXPECT_NE(Slurp(dir_ / "import-parent.log").find("imported 6 labelled events"), std::string::npos)
      << Slurp(dir_ / "import-parent.log");

  ASSERT_EQ(Run("clients/cli/locomem", {"memory", "model", "show", "--db", db}, "show.log"), 0)
      << Slurp(dir_ / "show.log");
  EXPECT_NE(Slurp(dir_ / "show.log").find("locomem.fusion.v1"), std::string::npos)
      << Slurp(dir_ / "show.log");

  ASSERT_EQ(Run("clients/cli/locomem",
                {"memory", "fit", "--data", (dir_ / "walk").string(), "--cold", "--out",
                 (dir_ / "m.json").string()},
                "fit.log"),
            0)
      << Slurp(dir_ / "fit.log");
  const json model = json::parse(Slurp(dir_ / "m.json"));
  EXPECT_EQ(model["format"], "locomem.fusion.v1");
  EXPECT_TRUE(model["weights"]["clear_command"].is_number());
  EXPECT_FALSE(model.contains("frame_classifier"));  // --cold: no image data of the walk
  EXPECT_EQ(
      Run("clients/cli/locomem", {"memory", "fit", "--data", (dir_ / "nowhere").string()}, "fit-bad.log"), 2);
  EXPECT_NE(Slurp(dir_ / "fit-bad.log").find("data.json"), std::string::npos) << Slurp(dir_ / "fit-bad.log");

  Synth("later", 12, 8);
  ASSERT_EQ(Run("clients/cli/locomem",
                {"eval", "--data", (dir_ / "later").string(), "--calibrate", (dir_ / "walk").string(),
                 "--conditions", "stm+ltm", "--predictions", (dir_ / "cal.jsonl").string()},
                "cal.log"),
            0)
      << Slurp(dir_ / "cal.log");
  std::ifstream pred(dir_ / "cal.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(pred, line));
  EXPECT_NE(json::parse(line)["id"], nullptr);
}

TEST_F(EvalCli, SigintStopsCleanlyAndReportsWhatWasDone) {
  Synth("walk", 120, 5);
  std::string error;
  auto child = ChildProcess::Start(ChildProcess::Options::Command(BinaryPath("clients/cli/locomem"),
                                                                  {"eval", "--data", (dir_ / "walk").string(),
                                                                   "--json", (dir_ / "out.json").string()},
                                                                  (dir_ / "eval.log").string()),
                                   &error);
  ASSERT_NE(child, nullptr) << error;
  // Progress lines appear every 10 % (stderr is not a terminal); interrupt
  // once the first condition has started.
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] { return Slurp(dir_ / "eval.log").find("1/3") != std::string::npos; }, std::chrono::seconds(120)))
      << Slurp(dir_ / "eval.log");
  ::kill(child->pid(), SIGINT);
  const auto rc = child->Wait(std::chrono::seconds(120));
  ASSERT_TRUE(rc.has_value()) << "locomem eval did not stop after SIGINT";
  if (*rc == 0) GTEST_SKIP() << "the run finished before SIGINT arrived (machine too fast for this check)";
  EXPECT_EQ(*rc, 130) << Slurp(dir_ / "eval.log");
  const json j = json::parse(Slurp(dir_ / "out.json"));
  EXPECT_EQ(j["run"]["interrupted"], true);
  ASSERT_GE(j["conditions"].size(), 1u);
  int evaluated = 0;
  for (const auto& c : j["conditions"]) evaluated += c["evaluated"].get<int>();
  EXPECT_LT(evaluated, 3 * 120);
  EXPECT_NE(Slurp(dir_ / "eval.log").find("interrupted"), std::string::npos);
}

TEST_F(EvalCli, BadArgumentsFailWithAMessage) {
  Synth("walk", 3, 1);
  EXPECT_EQ(Run("clients/cli/locomem",
                {"eval", "--data", (dir_ / "walk").string(), "--conditions", "nomem,foo"}, "bad1.log"),
            1);
  // The message lists the accepted names from the one table (locomem/condition.h).
  EXPECT_NE(Slurp(dir_ / "bad1.log")
                .find("--conditions: unknown value 'foo'; accepted: " + AcceptedConditionNames()),
            std::string::npos)
      << Slurp(dir_ / "bad1.log");
  EXPECT_EQ(Run("clients/cli/locomem",
                {"eval", "--data", (dir_ / "walk").string(), "--conditions", "nomem,NO_MEM"}, "bad3.log"),
            1);
  EXPECT_NE(Slurp(dir_ / "bad3.log").find("condition 'nomem' given twice"), std::string::npos)
      << Slurp(dir_ / "bad3.log");
  EXPECT_EQ(Run("clients/cli/locomem", {"eval", "--data", (dir_ / "nowhere").string()}, "bad2.log"), 1);
  EXPECT_NE(Slurp(dir_ / "bad2.log").find("NOT_FOUND"), std::string::npos) << Slurp(dir_ / "bad2.log");
}

// --conditions takes the aliases of the one condition table (the proto enum
// names and report display names) and reports under the canonical names.
TEST_F(EvalCli, ConditionsTakeTheAliasesOfTheOneTable) {
  Synth("walk", 3, 1);
  ASSERT_EQ(Run("clients/cli/locomem",
                {"eval", "--data", (dir_ / "walk").string(), "--conditions", "NO_MEM, STMOnly,stm_ltm",
                 "--json", (dir_ / "out.json").string(), "--quiet"},
                "aliases.log"),
            0)
      << Slurp(dir_ / "aliases.log");
  const json j = json::parse(Slurp(dir_ / "out.json"));
  ASSERT_EQ(j["conditions"].size(), 3u);
  EXPECT_EQ(j["conditions"][0]["condition"], "nomem");
  EXPECT_EQ(j["conditions"][1]["condition"], "stm");
  EXPECT_EQ(j["conditions"][2]["condition"], "stm+ltm");
}

}  // namespace
}  // namespace locomem::eval
