// `locomem eval --backend cascade` against the fake OpenAI-compatible
// server: the real binaries (locomem-synth writes a walk, locomem replays it
// in-process with the cascade), and the output reports agreement and
// revision statistics.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/fake_openai_server.h"
#include "support/process.h"

namespace locomem::agent::cascade {
namespace {

namespace fs = std::filesystem;
using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;
using locomem::testing::FakeOpenAiServer;
using nlohmann::json;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::optional<int> RunBinary(const std::string& binary, const std::vector<std::string>& args,
                             std::map<std::string, std::string> env, const fs::path& log) {
  std::string error;
  auto options = ChildProcess::Options::Command(BinaryPath(binary), args, log.string());
  options.env = std::move(env);
  auto child = ChildProcess::Start(options, &error);
  if (!child) {
    ADD_FAILURE() << "cannot start " << binary << ": " << error;
    return std::nullopt;
  }
  return child->Wait(std::chrono::seconds(240));
}

TEST(CascadeEval, EvalWithTheCascadeReportsAgreementAndRevisions) {
  if (!fs::exists(BinaryPath("clients/cli/locomem")) || !fs::exists(BinaryPath("synth/locomem-synth")))
    GTEST_FAIL() << "locomem / locomem-synth are not built in this tree";
  const fs::path dir = fs::temp_directory_path() / ("locomem-cascade-eval-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  ASSERT_EQ(
      RunBinary("synth/locomem-synth", {"--out", (dir / "walk").string(), "--events", "8", "--seed", "3"}, {},
                dir / "synth.log"),
      0)
      << Slurp(dir / "synth.log");

  FakeOpenAiServer server;
  // The LLM always answers level-ground walking, a little slowly.
  auto reply =
      FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Level-Ground Navigation", 0.9, 0.1, 0.1));
  reply.delay = std::chrono::milliseconds(50);
  server.SetDefault(reply);
  {
    std::ofstream cfg(dir / "agent.yaml");
    cfg << "cascade: {policy: always, llm_deadline_ms: 20000}\n"
        << "llm: {max_attempts: 1, repair_attempts: 0}\n";
  }
  const auto rc = RunBinary(
      "clients/cli/locomem",
      {"eval", "--data", (dir / "walk").string(), "--backend", "cascade", "--conditions", "stm,stm+ltm",
       "--config", (dir / "agent.yaml").string(), "--json", (dir / "out.json").string(), "--predictions",
       (dir / "pred.jsonl").string()},
      {{"LOCOMEM_LLM_BASE_URL", server.base_url()}, {"LOCOMEM_LLM_API_KEY", "test-key"}}, dir / "eval.log");
  const std::string log = Slurp(dir / "eval.log");
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("cascade: revised 8/8"), std::string::npos) << log;
  const json j = json::parse(Slurp(dir / "out.json"));
  ASSERT_EQ(j["conditions"].size(), 2u);
  for (const auto& c : j["conditions"]) {
    ASSERT_TRUE(c.contains("cascade")) << c.dump();
    const json& k = c["cascade"];
    EXPECT_EQ(k["events"], 8);
    EXPECT_EQ(k["revised"], 8);
    EXPECT_TRUE(k["agreement_rate"].is_number());
    EXPECT_GE(k["agreed"].get<int>(), 0);
    EXPECT_LE(k["changed_mode"].get<int>(), 8);
  }
  // Two conditions of 8 events: every event went to the LLM once.
  EXPECT_EQ(server.request_count(), 16u);
  std::ifstream pred(dir / "pred.jsonl");
  int lines = 0;
  for (std::string line; std::getline(pred, line); ++lines) {
    const json p = json::parse(line);
    EXPECT_EQ(p["backend"], "openai") << line;
    EXPECT_TRUE(p["cascade"]["provisional_mode"].is_string()) << line;
    EXPECT_EQ(p["cascade"]["llm_revised"], true) << line;
  }
  EXPECT_EQ(lines, 16);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace locomem::agent::cascade
