// locomem-loadgen against a real locomem-prediction (embedded memory on a
// temp SQLite file, local backend): unary, streaming and REST runs of a few
// seconds, checked through the --json report. Skips when the service binary
// is not built yet.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "locomem/condition.h"
#include "support/installed.h"
#include "support/ports.h"
#include "support/process.h"
#include "support/recording.h"

namespace locomem::loadgen {
namespace {

namespace fs = std::filesystem;
using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;

const std::string kLoadgen = BinaryPath("clients/loadgen/locomem-loadgen");
const std::string kPrediction = BinaryPath("services/prediction/locomem-prediction");

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

// Runs a command line and captures stdout (stderr goes to the test log).
CommandResult RunCommand(const std::string& cmd) {
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), pipe)) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

TEST(LoadgenCli, RefusesNonLoopbackTargets) {
  if (!fs::exists(kLoadgen)) GTEST_FAIL() << kLoadgen << " is not built";
  const auto r = RunCommand(kLoadgen + " --target 10.11.12.13:50051 --duration 1 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("not a loopback address"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--allow-remote"), std::string::npos) << r.out;
}

TEST(LoadgenCli, ReportsUnreachableServers) {
  if (!fs::exists(kLoadgen)) GTEST_FAIL() << kLoadgen << " is not built";
  const int port = locomem::testing::PickFreePort();
  const auto r = RunCommand(kLoadgen + " --target 127.0.0.1:" + std::to_string(port) +
                            " --duration 1 --connect-timeout-ms 300 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("UNAVAILABLE"), std::string::npos) << r.out;
}

// --condition is read by the one condition name table (locomem/condition.h):
// an alias passes (the run then fails only for want of a server), an unknown
// name is a usage error listing the accepted names.
TEST(LoadgenCli, ConditionTakesTheNamesOfTheOneTable) {
  if (!fs::exists(kLoadgen)) GTEST_FAIL() << kLoadgen << " is not built";
  const auto bad = RunCommand(kLoadgen + " --target 127.0.0.1:1 --duration 1 --condition full 2>&1");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--condition: unknown value 'full'; accepted: " + AcceptedConditionNames()),
            std::string::npos)
      << bad.out;
  const int port = locomem::testing::PickFreePort();
  for (const char* alias : {"STM_LTM", "StmOnly", "no_mem"}) {
    const auto r = RunCommand(kLoadgen + " --target 127.0.0.1:" + std::to_string(port) +
                              " --duration 1 --connect-timeout-ms 300 --condition " + alias + " 2>&1");
    EXPECT_EQ(r.exit_code, 1) << alias << ": " << r.out;
    EXPECT_NE(r.out.find("UNAVAILABLE"), std::string::npos) << alias << ": " << r.out;
  }
}

class LoadgenAgainstService : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kPrediction)) GTEST_FAIL() << kPrediction << " is not built yet";
    if (!fs::exists(kLoadgen)) GTEST_FAIL() << kLoadgen << " is not built";
    dir_ = fs::temp_directory_path() / ("locomem-loadgen-it-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (int attempt = 0; attempt < 3 && !server_; ++attempt) {
      grpc_port_ = locomem::testing::PickFreePort();
      http_port_ = locomem::testing::PickFreePort();
      ChildProcess::Options o;
      o.path = kPrediction;
      o.args = {"--listen",      locomem::testing::LoopbackAddress(grpc_port_),
                "--http-listen", locomem::testing::LoopbackAddress(http_port_),
                "--memory",      "embedded",
                "--db",          (dir_ / "ltm.db").string(),
                "--backend",     "local"};
      o.log_file = (dir_ / "server.log").string();
      // Functional runs beside other builds: events wait up to their deadline.
      o.env["LOCOMEM_DECISION_BUDGET_MS"] = "0";
      o.env["LOCOMEM_SPEECH_BUDGET_MS"] = "0";
      std::string error;
      auto child = ChildProcess::Start(o, &error);
      ASSERT_TRUE(child) << error;
      if (locomem::testing::WaitForGrpcServing(locomem::testing::LoopbackAddress(grpc_port_),
                                               std::chrono::seconds(30)) &&
          locomem::testing::WaitForPortOpen(http_port_, std::chrono::seconds(10))) {
        server_ = std::move(child);
      } else {
        log_ = child->Log();
        child->Kill();
      }
    }
    ASSERT_TRUE(server_) << "locomem-prediction did not become ready:\n" << log_;
  }
  void TearDown() override {
    if (server_) server_->Terminate();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  nlohmann::json RunJson(const std::string& args, int port) {
    const auto r = RunCommand(kLoadgen + " --target 127.0.0.1:" + std::to_string(port) + " --json " + args);
    EXPECT_EQ(r.exit_code, 0) << r.out << "\nserver log:\n" << server_->Log();
    const auto j = nlohmann::json::parse(r.out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r.out;
    return j;
  }

  static void ExpectCleanRun(const nlohmann::json& j, std::int64_t events) {
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j["scheduled"], events) << j.dump(2);
    EXPECT_EQ(j["ok"], events) << j.dump(2);
    EXPECT_EQ(j["unfinished"], 0) << j.dump(2);
    EXPECT_TRUE(j["errors"].empty()) << j.dump(2);
    EXPECT_EQ(j["degraded"], 0) << j.dump(2);
    EXPECT_GT(j["latency_ms"]["p50"].get<double>(), 0.0);
    EXPECT_GE(j["latency_ms"]["max"].get<double>(), j["latency_ms"]["p99"].get<double>());
    EXPECT_GT(j["measured"]["throughput_eps"].get<double>(), 0.0);
  }

  fs::path dir_;
  int grpc_port_ = 0;
  int http_port_ = 0;
  std::unique_ptr<ChildProcess> server_;
  std::string log_;
};

TEST_F(LoadgenAgainstService, UnaryRunWithServerRss) {
  const auto j = RunJson(
      "--unary --sessions 4 --rate 2 --duration 2 --warmup 0.5 --deadline-ms 20000 --frames 8"
      " --server-pid " +
          std::to_string(server_->pid()),
      grpc_port_);
  ExpectCleanRun(j, 20);
  EXPECT_EQ(j["measured"]["ok"], 16);
  ASSERT_TRUE(j.contains("rss_kb")) << j.dump(2);
  EXPECT_GT(j["rss_kb"]["start"].get<std::int64_t>(), 0);
  EXPECT_GT(j["rss_kb"]["end"].get<std::int64_t>(), 0);
  EXPECT_GE(j["rss_kb"]["samples"].size(), 2u);
  EXPECT_EQ(j["config"]["mode"], "unary");
}

TEST_F(LoadgenAgainstService, StreamingRun) {
  const auto j =
      RunJson("--stream --sessions 6 --rate 1 --duration 2 --connections 2 --deadline-ms 20000 --frames 8",
              grpc_port_);
  ExpectCleanRun(j, 12);
  EXPECT_EQ(j["config"]["mode"], "stream");
}

TEST_F(LoadgenAgainstService, RestRunWithCount) {
  const auto j =
      RunJson("--rest --sessions 3 --rate 4 --count 10 --deadline-ms 20000 --frames 4", http_port_);
  ExpectCleanRun(j, 10);
  EXPECT_EQ(j["config"]["mode"], "rest");
}

TEST_F(LoadgenAgainstService, DatasetDirectoryFrames) {
  const auto dataset = testing::RecordingDir();
  if (!dataset) GTEST_SKIP() << testing::NoRecordingReason();
  const auto j = RunJson(
      "--sessions 2 --rate 2 --duration 1.5 --deadline-ms 20000 --frames 6 --data " + dataset->string(),
      grpc_port_);
  ExpectCleanRun(j, 6);
}

// Spoken commands: the utterance is sent instead of the text and the
// service recognises every one of them (its ASR counter says so).
TEST_F(LoadgenAgainstService, AudioUtterancesInsteadOfText) {
  LOCOMEM_REQUIRE_INSTALLED(std::system("command -v flite >/dev/null && command -v curl >/dev/null") == 0,
                            "flite or curl is not installed");
  LOCOMEM_REQUIRE_INSTALLED(fs::exists("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin"),
                            "pocketsphinx-en-us is not installed");
  const fs::path wav = dir_ / "cmd.wav";
  ASSERT_EQ(std::system(("flite -voice slt -t 'climbing down the ladder' -o " + wav.string()).c_str()), 0);
  for (const std::string mode : {"--unary", "--rest"}) {
    const auto j = RunJson(
        mode + " --sessions 2 --rate 2 --count 4 --deadline-ms 20000 --frames 4 --audio " + wav.string(),
        mode == "--rest" ? http_port_ : grpc_port_);
    ExpectCleanRun(j, 4);
    EXPECT_EQ(j["config"]["utterances"], 1) << j.dump(2);
  }
  const auto metrics = RunCommand("curl -s http://127.0.0.1:" + std::to_string(http_port_) + "/metrics");
  EXPECT_NE(metrics.out.find("locomem_asr_requests_total{outcome=\"ok\"} 8"), std::string::npos)
      << metrics.out;
}

}  // namespace
}  // namespace locomem::loadgen
