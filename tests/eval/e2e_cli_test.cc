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
    ++lines;
  }
  EXPECT_EQ(lines, 48);
  const std::string html = Slurp(dir_ / "report" / "report.html");
  EXPECT_NE(html.find("id=\"ablation\""), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "report" / "summary.md").find("## Ablation"), std::string::npos);
  // The progress bar went to stderr with a running accuracy.
  EXPECT_NE(Slurp(dir_ / "eval.log").find("acc "), std::string::npos);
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
  EXPECT_NE(Slurp(dir_ / "bad1.log").find("unknown condition 'foo'"), std::string::npos)
      << Slurp(dir_ / "bad1.log");
  EXPECT_EQ(Run("clients/cli/locomem", {"eval", "--data", (dir_ / "nowhere").string()}, "bad2.log"), 1);
  EXPECT_NE(Slurp(dir_ / "bad2.log").find("NOT_FOUND"), std::string::npos) << Slurp(dir_ / "bad2.log");
}

}  // namespace
}  // namespace locomem::eval
