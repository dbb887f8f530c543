// `locomem predict` as a user runs it: the real binary, a grid file on disk,
// the local backend or the openai backend against the fake server.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "pipeline_support.h"
#include "support/fake_openai_server.h"
#include "support/process.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using locomem::testing::ChildProcess;
using locomem::testing::FakeOpenAiServer;

class CliPredictTest : public ::testing::Test {
 protected:
  void SetUp() override {
    binary_ = locomem::testing::BinaryPath("clients/cli/locomem");
    if (!std::filesystem::exists(binary_)) GTEST_FAIL() << "locomem binary not built at " << binary_;
    grid_ = dir_.file("grid.jpg");
    std::ofstream(grid_, std::ios::binary) << testing::Encode(testing::SyntheticGrid(233, 3, 1), ".jpg");
  }

  /// Runs the CLI; returns the exit code and fills `out` with stdout+stderr.
  int Run(const std::vector<std::string>& args, std::string& out,
          std::map<std::string, std::string> env = {}) {
    ChildProcess::Options o;
    o.path = binary_;
    o.args = args;
    o.env = std::move(env);
    o.log_file = dir_.file("log" + std::to_string(runs_++) + ".txt");
    std::string err;
    auto child = ChildProcess::Start(o, &err);
    EXPECT_NE(child, nullptr) << err;
    if (!child) return -1;
    const auto code = child->Wait(std::chrono::seconds(120));
    out = child->Log();
    if (!code) child->Kill();
    return code.value_or(-1);
  }

  testing::TempDir dir_;
  std::string binary_, grid_;
  int runs_ = 0;
};

TEST_F(CliPredictTest, LocalBackendPrintsTheApiJson) {
  std::string out;
  const int code = Run({"predict", "--grid", grid_, "--command", "I'm climbing down the ladder.", "--session",
                        "w1", "--timestamp", "81.5", "--backend", "local", "--json"},
                       out);
  ASSERT_EQ(code, 0) << out;
  const auto j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(j["sessionId"], "w1");
  EXPECT_EQ(j["backend"], "local");
  EXPECT_EQ(j["condition"], "STM_LTM");
  EXPECT_DOUBLE_EQ(j["timestamp"].get<double>(), 81.5);
  EXPECT_TRUE(ModeFromName(j["perception"]["modeName"].get<std::string>()).has_value());
  EXPECT_FALSE(j["eventId"].get<std::string>().empty());
  ASSERT_TRUE(j["timings"].is_array());
  EXPECT_EQ(j["timings"][0]["stage"], "decode");
  EXPECT_EQ(j["timings"].back()["stage"], "total");
  EXPECT_EQ(j["guard"]["needsConfirmation"], false);
  EXPECT_EQ(j["guard"]["kept"], false);
}

TEST_F(CliPredictTest, EachInvocationWithoutASessionIsANewSession) {
  std::string a, b;
  ASSERT_EQ(Run({"predict", "--grid", grid_, "--command", "I'm walking.", "--timestamp", "5", "--json"}, a),
            0)
      << a;
  ASSERT_EQ(Run({"predict", "--grid", grid_, "--command", "I'm walking.", "--timestamp", "6", "--json"}, b),
            0)
      << b;
  const auto ja = nlohmann::json::parse(a, nullptr, false), jb = nlohmann::json::parse(b, nullptr, false);
  ASSERT_FALSE(ja.is_discarded() || jb.is_discarded()) << a << b;
  const std::string sa = ja["sessionId"], sb = jb["sessionId"];
  EXPECT_EQ(sa.rfind("cli-", 0), 0u) << sa;
  EXPECT_NE(sa, sb);  // never one shared default session
  std::string human;
  ASSERT_EQ(Run({"predict", "--grid", grid_, "--command", "I'm walking.", "--timestamp", "5"}, human), 0);
  EXPECT_NE(human.find("session:     cli-"), std::string::npos) << human;
}

TEST_F(CliPredictTest, HumanOutputNamesModeConfidenceClarityAndReasoning) {
  std::string out;
  ASSERT_EQ(Run({"predict", "--grid", grid_, "--command", "I'm walking.", "--timestamp", "5"}, out), 0)
      << out;
  for (const char* field : {"mode:", "confidence:", "clarity:", "reasoning:"}) {
    EXPECT_NE(out.find(field), std::string::npos) << field << "\n" << out;
  }
}

TEST_F(CliPredictTest, OpenAiBackendTalksToTheConfiguredServer) {
  FakeOpenAiServer server;
  server.SetDefault(
      FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Descension", 0.9, 0.1, 0.1)));
  std::string out;
  const int code = Run({"predict", "--grid", grid_, "--command", "Going down the stairs.", "--timestamp", "3",
                        "--backend", "openai", "--json"},
                       out, {{"LOCOMEM_LLM_BASE_URL", server.base_url()}, {"LOCOMEM_LLM_MODEL", "fake-4o"}});
  ASSERT_EQ(code, 0) << out;
  const auto j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(j["perception"]["mode"], "STAIR_DESCENSION");
  EXPECT_EQ(j["backend"], "openai");
  ASSERT_GE(server.request_count(), 1u);
  EXPECT_EQ(server.requests()[0].json()["model"], "fake-4o");
}

// A rejected LLM reply makes the fallback answer and logs a warning: the
// warning goes to stderr, stdout stays one JSON document (`| jq` works).
TEST_F(CliPredictTest, JsonOutputStaysCleanWhenTheLlmReplyIsRejected) {
  FakeOpenAiServer server;
  server.SetDefault(FakeOpenAiServer::Chat("this is not the JSON object you asked for"));
  ChildProcess::Options o;
  o.path = binary_;
  o.args = {"predict",     "--grid", grid_,       "--command", "Going down the stairs.",
            "--timestamp", "3",      "--backend", "openai",    "--json"};
  o.env = {{"LOCOMEM_LLM_BASE_URL", server.base_url()}, {"LOCOMEM_LLM_MODEL", "fake-4o"}};
  o.log_file = dir_.file("stderr.txt");
  o.stdout_file = dir_.file("stdout.txt");
  std::string err;
  auto child = ChildProcess::Start(o, &err);
  ASSERT_NE(child, nullptr) << err;
  const auto code = child->Wait(std::chrono::seconds(120));
  const std::string stderr_text = child->Log();
  std::ifstream in(o.stdout_file);
  const std::string stdout_text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(code.value_or(-1), 0) << stderr_text;
  const auto j = nlohmann::json::parse(stdout_text, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << "stdout is not pure JSON:\n" << stdout_text;
  EXPECT_FALSE(j["fallbackReason"].get<std::string>().empty()) << stdout_text;
  EXPECT_NE(stderr_text.find("warn"), std::string::npos) << stderr_text;
}

TEST_F(CliPredictTest, BadFramesExitWithCode2AndNameTheFrame) {
  std::vector<std::string> args = {"predict", "--command", "I'm walking.", "--frames"};
  for (int i = 0; i < 9; ++i) {
    const std::string path = dir_.file("f" + std::to_string(i) + ".png");
    std::ofstream f(path, std::ios::binary);
    if (i == 3) {
      f << "garbage";
    } else {
      f << testing::Encode(testing::SyntheticFrame(i, 64, 64), ".png");
    }
    args.push_back(path);
  }
  std::string out;
  EXPECT_EQ(Run(args, out), 2);
  EXPECT_NE(out.find("frame 4 of 9 is not a decodable JPEG/PNG image"), std::string::npos) << out;
  EXPECT_NE(Run({"predict", "--grid", grid_, "--command", "   "}, out), 0);
  EXPECT_NE(out.find("command is empty"), std::string::npos) << out;
}

}  // namespace
}  // namespace locomem::agent
