// End-to-end against a running prediction service: `locomem eval --target`
// replays a synthetic walk through gRPC PredictionService/Predict.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/ports.h"
#include "support/process.h"

namespace locomem::eval {
namespace {

namespace fs = std::filesystem;
using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;

using nlohmann::json;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(EvalAgainstService, ReplaysThroughGrpcWithOneSessionPerCondition) {
  const std::string server_bin = BinaryPath("services/prediction/locomem-prediction");
  if (!fs::exists(server_bin)) GTEST_SKIP() << "locomem-prediction is not built in this tree";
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

  std::unique_ptr<ChildProcess> server;
  std::string address;
  // A free port can be taken by someone else between picking and binding.
  for (int attempt = 0; attempt < 3 && !server; ++attempt) {
    const int port = locomem::testing::PickFreePort();
    address = locomem::testing::LoopbackAddress(port);
    server = ChildProcess::Start(
        ChildProcess::Options::Command(
            server_bin, {"--listen", address, "--http-listen", "off", "--db", (dir / "svc.sqlite").string()},
            (dir / "server.log").string()),
        &error);
    ASSERT_NE(server, nullptr) << error;
    if (!locomem::testing::WaitForGrpcServing(address, std::chrono::seconds(60))) {
      server->Kill();
      server.reset();
    }
  }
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

}  // namespace
}  // namespace locomem::eval
