// Clients of the real locomem-prediction: the curl examples of docs/API.md
// and docs/SPEECH.md (extracted and run as written; the other docs' examples
// are in doc_examples_test.cc), the OpenAPI document, the cross-language
// Python client (Debian's python3-grpcio with stubs generated from proto/)
// and the C++ replay example, on synthetic data from locomem-synth.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "doc_examples.h"
#include "locomem/synth/speech.h"
#include "prediction_test_util.h"
#include "support/installed.h"

namespace locomem::testing {
namespace {

class PredictionClientsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The shipped defaults: the examples must work as a user runs them.
    PredictionServer::Options options;
    options.shipped_clock_policy = true;
    server_ = PredictionServer::Start(options).release();
    if (server_ == nullptr) return;
    dataset_ = server_->dir() + "/walk";
    const auto synth =
        RunCommand(BinaryPath("synth/locomem-synth") + " --out " + dataset_ + " --events 6 --seed 7");
    if (synth.exit_code != 0) ADD_FAILURE() << "locomem-synth failed: " << synth.output;
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(server_, nullptr); }

  static PredictionServer* server_;
  static std::string dataset_;
};
PredictionServer* PredictionClientsTest::server_ = nullptr;
std::string PredictionClientsTest::dataset_;

TEST_F(PredictionClientsTest, ApiDocCurlExamplesRunAsWritten) {
  const std::string doc = ReadAll(std::string(LOCOMEM_SOURCE_DIR) + "/docs/API.md");
  const auto blocks = BashBlocks(doc);
  ASSERT_GE(blocks.size(), 6u) << "docs/API.md lost its curl examples";
  // The examples use ./frames.jpg and $LOCOMEM (the REST base URL).
  const std::string work = server_->dir() + "/curl";
  std::filesystem::create_directories(work);
  {
    std::ofstream grid(work + "/frames.jpg", std::ios::binary);
    grid << SyntheticGridJpeg(Mode::kLevelGround);
  }
  int index = 0;
  for (const std::string& block : blocks) {
    ++index;
    if (block.find("curl") == std::string::npos) continue;
    const std::string script = work + "/example" + std::to_string(index) + ".sh";
    {
      std::ofstream out(script);
      out << "set -euo pipefail\ncd " << work << "\nexport LOCOMEM=" << server_->http_base() << "\n" << block;
    }
    const auto r = RunCommand("bash " + script);
    ASSERT_EQ(r.exit_code, 0) << "example " << index << " failed:\n" << block << "\n---\n" << r.output;
    const bool expects_error = block.find("# expect: error") != std::string::npos;
    if (block.find("/metrics") != std::string::npos) {
      EXPECT_NE(r.output.find("locomem_"), std::string::npos) << block;
      continue;
    }
    // Every other example prints JSON objects (one or more, one per line or pretty-printed).
    std::istringstream lines(r.output);
    const auto json = nlohmann::json::parse(r.output, nullptr, false);
    if (json.is_discarded()) {
      // Several answers concatenated: check the last line.
      std::string last, l;
      while (std::getline(lines, l))
        if (!l.empty()) last = l;
      const auto tail = nlohmann::json::parse(last, nullptr, false);
      ASSERT_FALSE(tail.is_discarded()) << "example " << index << " did not print JSON:\n" << r.output;
      EXPECT_EQ(tail.contains("error"), expects_error) << block << "\n" << r.output;
    } else {
      EXPECT_EQ(json.contains("error"), expects_error) << block << "\n" << r.output;
    }
  }
}

TEST_F(PredictionClientsTest, SpeechDocCurlExampleRunsAsWritten) {
  std::string example;
  for (const CodeBlock& b : CodeBlocks(ReadAll(std::string(LOCOMEM_SOURCE_DIR) + "/docs/SPEECH.md")))
    if (b.text.rfind("curl", 0) == 0) example = b.text;
  ASSERT_FALSE(example.empty()) << "docs/SPEECH.md lost its curl example";
  // ./frames.jpg and ./cmd.wav, the spoken command.
  const std::string work = server_->dir() + "/speech";
  std::filesystem::create_directories(work);
  std::ofstream(work + "/frames.jpg", std::ios::binary) << SyntheticGridJpeg(Mode::kLevelGround);
  LOCOMEM_REQUIRE_INSTALLED(synth::SpeechToolsAvailable(), "flite (speaks cmd.wav) is not installed");
  auto wav = synth::RenderSpeech("I'm walking forward", {});
  ASSERT_TRUE(wav.ok()) << wav.status().ToString();
  std::ofstream(work + "/cmd.wav", std::ios::binary) << *wav;
  const auto r = RunBash(work, "export LOCOMEM=" + server_->http_base(), example, work + "/example.sh");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.output;
  EXPECT_FALSE(j.contains("error")) << r.output;
  EXPECT_EQ(j.value("sessionId", ""), "worker-7") << r.output;
  ASSERT_TRUE(j.contains("transcript")) << r.output;
  EXPECT_EQ(j["transcript"].value("recognizer", ""), "pocketsphinx") << r.output;
  EXPECT_FALSE(j["transcript"].value("text", "").empty()) << r.output;
}

TEST_F(PredictionClientsTest, OpenApiDocumentParsesAndCoversTheRoutes) {
  YAML::Node doc;
  ASSERT_NO_THROW(doc = YAML::LoadFile(std::string(LOCOMEM_SOURCE_DIR) + "/docs/openapi.yaml"));
  EXPECT_EQ(doc["openapi"].as<std::string>().substr(0, 2), "3.");
  const YAML::Node paths = doc["paths"];
  ASSERT_TRUE(paths.IsMap());
  for (const char* p : {"/v1/predict", "/v1/sessions/{id}", "/v1/feedback", "/v1/decisions",
                        "/v1/decisions/{event_id}", "/healthz", "/readyz", "/metrics"})
    EXPECT_TRUE(paths[p].IsDefined()) << p;
  EXPECT_TRUE(paths["/v1/predict"]["post"]["requestBody"]["content"]["multipart/form-data"].IsDefined());
  EXPECT_TRUE(doc["components"]["schemas"]["Error"].IsDefined());
}

TEST_F(PredictionClientsTest, PythonClientCallsPredictStreamPredictAndGetDecision) {
  const std::string client = std::string(LOCOMEM_SOURCE_DIR) + "/clients/examples/python/locomem_client.py";
  const std::string stubs = std::string(LOCOMEM_BINARY_DIR) + "/python";
  if (!std::filesystem::exists(stubs + "/locomem/v1/prediction_pb2_grpc.py"))
    FAIL() << "python stubs missing in " << stubs << " (target locomem_python_stubs)";
  const std::string base =
      "/usr/bin/python3 " + client + " --target " + server_->grpc_address() + " --stubs " + stubs;
  const std::string grid = server_->dir() + "/py-grid.jpg";
  {
    std::ofstream out(grid, std::ios::binary);
    out << SyntheticGridJpeg(Mode::kStairAscension);
  }
  auto unary =
      RunCommand(base + " predict --grid " + grid + " --command \"I'm going up the stairs\" --session py-u");
  ASSERT_EQ(unary.exit_code, 0) << unary.output;
  const auto u = nlohmann::json::parse(unary.output, nullptr, false);
  ASSERT_FALSE(u.is_discarded()) << unary.output;
  EXPECT_EQ(u["sessionId"], "py-u");
  EXPECT_TRUE(u["perception"]["modeName"].is_string());
  // Its decision record over DecisionService.
  auto decision = RunCommand(base + " decision " + u["eventId"].get<std::string>());
  ASSERT_EQ(decision.exit_code, 0) << decision.output;
  const auto d = nlohmann::json::parse(decision.output, nullptr, false);
  ASSERT_FALSE(d.is_discarded()) << decision.output;
  EXPECT_EQ(d["eventId"], u["eventId"]);
  EXPECT_EQ(d["recordSha256"].get<std::string>().size(), 64u) << decision.output;
  EXPECT_NE(d["body"].get<std::string>().find("\"session_id\":\"py-u\""), std::string::npos)
      << decision.output;
  auto unknown = RunCommand(base + " decision no-such-event");
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  EXPECT_NE(unknown.output.find("NOT_FOUND"), std::string::npos) << unknown.output;

  // A walk of its own: the suite's walk is replayed by the C++ example, and
  // an event id is stored once.
  const std::string walk = server_->dir() + "/py-walk";
  const auto synth =
      RunCommand(BinaryPath("synth/locomem-synth") + " --out " + walk + " --events 6 --seed 8");
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  auto stream = RunCommand(base + " stream --dataset " + walk + " --sessions 2 --session-prefix py");
  ASSERT_EQ(stream.exit_code, 0) << stream.output;
  std::istringstream lines(stream.output);
  std::string line;
  std::map<std::string, int> per_session;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << line;
    EXPECT_FALSE(j.contains("error")) << line;
    per_session[j["sessionId"].get<std::string>()]++;
  }
  EXPECT_EQ(per_session["py-0"], 3);
  EXPECT_EQ(per_session["py-1"], 3);
}

TEST_F(PredictionClientsTest, CppReplayExampleStreamsASyntheticWalk) {
  const auto r =
      RunCommand(BinaryPath("clients/examples/locomem-replay") + " --target " + server_->grpc_address() +
                 " --dataset " + dataset_ + " --stream --session cpp-replay");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("6 events replayed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| "), std::string::npos) << "reasoning lines expected:\n" << r.output;
}

}  // namespace
}  // namespace locomem::testing
