// End-to-end against a running prediction service: `locomem eval --target`
// replays a synthetic walk through gRPC PredictionService/Predict.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.h"
#include "support/ports.h"
#include "support/process.h"

namespace locomem::eval {
namespace {

namespace fs = std::filesystem;
using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;

using nlohmann::json;

using e2e::Slurp;

// Starts locomem-prediction on a free loopback port (embedded memory in
// dir/svc.sqlite); nullptr when it does not become SERVING.
std::unique_ptr<ChildProcess> StartServer(const std::string& server_bin, const fs::path& dir,
                                          const std::vector<std::string>& extra, std::string& address) {
  std::string error;
  // A free port can be taken by someone else between picking and binding.
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int port = locomem::testing::PickFreePort();
    address = locomem::testing::LoopbackAddress(port);
    std::vector<std::string> args = {"--listen", address, "--http-listen",
                                     "off",      "--db",  (dir / "svc.sqlite").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    auto server = ChildProcess::Start(
        ChildProcess::Options::Command(server_bin, args, (dir / "server.log").string()), &error);
    if (!server) {
      ADD_FAILURE() << error;
      return nullptr;
    }
    if (locomem::testing::WaitForGrpcServing(address, std::chrono::seconds(60))) return server;
    server->Kill();
  }
  return nullptr;
}

TEST(EvalAgainstService, ReplaysThroughGrpcWithOneSessionPerCondition) {
  const std::string server_bin = BinaryPath("services/prediction/locomem-prediction");
  if (!fs::exists(server_bin)) GTEST_FAIL() << "locomem-prediction is not built in this tree";
  const fs::path dir = fs::temp_directory_path() / ("locomem-eval-svc-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string error;
  auto synth = ChildProcess::Start(
      ChildProcess::Options::Command(BinaryPath("synth/locomem-synth"),
                                     {"--out", (dir / "walk").string(), "--events", "12", "--seed", "8"}),
      &error);
  ASSERT_NE(synth, nullptr) << error;
  ASSERT_EQ(synth->Wait(std::chrono::seconds(60)), 0);
  ASSERT_NE(synth = ChildProcess::Start(ChildProcess::Options::Command(BinaryPath("synth/locomem-synth"),
                                                                       {"--out", (dir / "calib").string(),
                                                                        "--events", "6", "--seed", "9"}),
                                        &error),
            nullptr);
  ASSERT_EQ(synth->Wait(std::chrono::seconds(60)), 0);

  std::string address;
  std::unique_ptr<ChildProcess> server = StartServer(server_bin, dir, {}, address);
  ASSERT_NE(server, nullptr) << "locomem-prediction did not become SERVING: " << Slurp(dir / "server.log");

  auto eval =
      ChildProcess::Start(ChildProcess::Options::Command(
                              BinaryPath("clients/cli/locomem"),
                              {"eval", "--data", (dir / "walk").string(), "--target", address, "--calibrate",
                               (dir / "calib").string(), "--json", (dir / "out.json").string(),
                               "--predictions", (dir / "pred.jsonl").string(), "--quiet"},
                              (dir / "eval.log").string()),
                          &error);
  ASSERT_NE(eval, nullptr) << error;
  const auto rc = eval->Wait(std::chrono::seconds(240));
  ASSERT_EQ(rc, 0) << Slurp(dir / "eval.log") << "\nserver:\n" << Slurp(dir / "server.log");
  const json j = json::parse(Slurp(dir / "out.json"));
  EXPECT_EQ(j["run"]["target"], address);
  EXPECT_EQ(j["run"]["calibration_events"], 6);
  ASSERT_EQ(j["conditions"].size(), 3u);
  for (const auto& c : j["conditions"]) {
    EXPECT_EQ(c["evaluated"], 12) << c["condition"];
    EXPECT_EQ(c["errors"], 0) << c["condition"];
  }
  std::ifstream pred(dir / "pred.jsonl");
  for (std::string line; std::getline(pred, line);) {
    const json p = json::parse(line);
    if (p["condition"] != "stm+ltm") {
      EXPECT_FALSE(p["refined"].get<bool>()) << line;
    }
  }
  server->Terminate();
  fs::remove_all(dir);
}

// --folds against a service: every fold run has its own sessions and LTM
// namespaces there, so the cold figures are exactly those of the in-process
// folds (with every event refined, a namespace shared with an earlier run
// would change them). The calibrated runs store the calibration blocks
// through Predict + SubmitFeedback rather than the in-process import, whose
// stored scores differ slightly: they agree to 0.02 in Brier and ECE and exactly in accuracy.
TEST(EvalAgainstService, FoldsGiveTheInProcessFigures) {
  const std::string server_bin = BinaryPath("services/prediction/locomem-prediction");
  if (!fs::exists(server_bin)) GTEST_FAIL() << "locomem-prediction is not built in this tree";
  const fs::path dir = fs::temp_directory_path() / ("locomem-eval-svc-folds-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "agent.yaml") << "threshold: {base: 1.0, step: 0.0, max: 1.0}\n";
  std::ofstream(dir / "service.yaml") << "agent:\n  threshold: {base: 1.0, step: 0.0, max: 1.0}\n";
  std::string error;
  auto synth = ChildProcess::Start(
      ChildProcess::Options::Command(BinaryPath("synth/locomem-synth"),
                                     {"--out", (dir / "walk").string(), "--events", "14", "--seed", "12"}),
      &error);
  ASSERT_NE(synth, nullptr) << error;
  ASSERT_EQ(synth->Wait(std::chrono::seconds(60)), 0);
  std::string address;
  auto server = StartServer(server_bin, dir, {"--config", (dir / "service.yaml").string()}, address);
  ASSERT_NE(server, nullptr) << "locomem-prediction did not become SERVING: " << Slurp(dir / "server.log");

  const auto eval = [&](std::vector<std::string> extra, const std::string& name) {
    std::vector<std::string> args = {"eval", "--data", (dir / "walk").string(),           "--folds",
                                     "2",    "--json", (dir / (name + ".json")).string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto child = ChildProcess::Start(ChildProcess::Options::Command(BinaryPath("clients/cli/locomem"), args,
                                                                    (dir / (name + ".log")).string()),
                                     &error);
    EXPECT_NE(child, nullptr) << error;
    return child ? child->Wait(std::chrono::seconds(240)) : std::nullopt;
  };
  ASSERT_EQ(eval({"--target", address}, "remote"), 0)
      << Slurp(dir / "remote.log") << Slurp(dir / "server.log");
  // Calibration against a service fits no fusion model: neither here.
  ASSERT_EQ(eval({"--config", (dir / "agent.yaml").string(), "--no-site-model"}, "local"), 0)
      << Slurp(dir / "local.log");
  const json remote = json::parse(Slurp(dir / "remote.json"))["folds"];
  const json local = json::parse(Slurp(dir / "local.json"))["folds"];
  ASSERT_EQ(remote["runs"].size(), 4u);  // 2 folds x (cold, calibrated)
  ASSERT_EQ(remote["runs"].size(), local["runs"].size());
  for (std::size_t i = 0; i < remote["runs"].size(); ++i) {
    const json& r = remote["runs"][i];
    const json& l = local["runs"][i];
    EXPECT_EQ(r["calibration_events"], l["calibration_events"]) << i;
    for (auto it = l["figures"].begin(); it != l["figures"].end(); ++it) {
      const json& rf = r["figures"][it.key()];
      EXPECT_EQ(rf["errors"], 0) << i << " " << it.key();
      EXPECT_EQ(rf["evaluated"], it.value()["evaluated"]) << i << " " << it.key();
      // Calibrating through the service (predict + SubmitFeedback) stores the
      // perception's scores where the in-process import stores a label's
      // (confidence 1): retrieval's composite ranking and the refinement
      // vote weigh the same confirmed events a little differently. The
      // answers agree (accuracy is equal); their probabilities differ slightly.
      const double tolerance = r["run"] == "cold" ? 1e-9 : 0.02;
      EXPECT_EQ(rf["accuracy"], it.value()["accuracy"]) << i << " " << it.key();
      for (const char* key : {"brier", "ece"}) {
        EXPECT_NEAR(rf[key].get<double>(), it.value()[key].get<double>(), tolerance)
            << i << " " << r["run"] << " " << it.key() << " " << key;
      }
    }
  }
  EXPECT_EQ(remote["runs"][1]["calibration_events"], 7);
  server->Terminate();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace locomem::eval
