// Clients of the real locomem-prediction: the curl examples of docs/API.md
// (extracted and run as written), the OpenAPI document, the cross-language
// Python client (Debian's python3-grpcio with stubs generated from proto/)
// and the C++ replay example, on synthetic data from locomem-synth.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "prediction_test_util.h"

namespace locomem::testing {
namespace {

struct CommandResult {
  int exit_code = -1;
  std::string output;
};

CommandResult RunCommand(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return r;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ```bash blocks of a markdown file.
std::vector<std::string> BashBlocks(const std::string& markdown) {
  std::vector<std::string> blocks;
  std::istringstream in(markdown);
  std::string line, current;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside && line.rfind("```bash", 0) == 0) {
      inside = true;
      current.clear();
    } else if (inside && line.rfind("```", 0) == 0) {
      inside = false;
      blocks.push_back(current);
    } else if (inside) {
      current += line + "\n";
    }
  }
  return blocks;
}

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
