// Secrets and frames never reach the logs of the REAL binaries: the prediction
// service runs at log level debug with API tokens and the LLM key from the
// environment (never in a config file), the prediction service talks to a
// fake OpenAI-compatible server (the one stand-in allowed) that once answers
// 401 echoing the key, as real providers do, and to the memory service with
// its own token; the test makes accepted and refused calls (wrong tokens,
// malformed bodies holding a frame) on gRPC and REST, then searches both
// logs for every secret and for the frames' base64.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "cert_fixture.h"
#include "service_launch.h"
#include "support/fake_openai_server.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

constexpr char kLlmKey[] = "llm-key-Zq7xK2pW9vB4nR8tY3mL6cJ1";
constexpr char kWrongToken[] = "wrong-secret-token-Hs83kdP0qLm2";
constexpr char kMemoryToken[] = "memory-link-token-Vb61Qz8Rk0wE";

TEST(PredictionSecrets, TokensKeysAndFramesNeverReachTheLogs) {
  ASSERT_TRUE(Certs().error.empty()) << Certs().error;
  FakeOpenAiServer llm;
  llm.Enqueue(FakeOpenAiServer::Error(401, std::string("Incorrect API key provided: ") + kLlmKey +
                                               ". You can find your API key at https://example.invalid"));
  llm.SetDefault(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception()));

  Launch ml;
  ml.env = {{"LOCOMEM_API_TOKENS", std::string("prediction:admin:") + kMemoryToken}};
  auto memory = StartMemoryService(ml);
  ASSERT_TRUE(memory);

  Launch pl;
  pl.memory = memory->grpc_address();
  pl.config_yaml = "logging: {level: debug}\n";
  pl.args = {"--backend", "openai"};
  pl.env = {
      {"LOCOMEM_API_TOKENS", std::string("gw-a:gateway:") + kGatewayToken + ",ops:admin:" + kAdminToken},
      {"LOCOMEM_LLM_API_KEY", kLlmKey},
      {"LOCOMEM_LLM_BASE_URL", llm.base_url()},
      {"LOCOMEM_LLM_MODEL", "test-model"},
      {"LOCOMEM_MEMORY_TOKEN", kMemoryToken}};
  auto prediction = StartPredictionService(pl);
  ASSERT_TRUE(prediction);

  auto stub = v1::PredictionService::NewStub(prediction->Channel({}));
  const auto request = PredictRequestFor("w1", 100, Mode::kStairAscension, 7);
  for (const std::string& token :
       {std::string(kGatewayToken), std::string(kGatewayToken), std::string(kWrongToken)}) {
    auto ctx = CallContext(token);
    v1::PredictResult out;
    (void)stub->Predict(ctx.get(), request, &out);
  }
  {
    auto ctx = CallContext(kAdminToken);
    v1::GetSessionRequest req;
    req.set_session_id("w1");
    v1::GetSessionResponse out;
    EXPECT_TRUE(stub->GetSession(ctx.get(), req, &out).ok());
  }
  const std::string b64 = Base64(GridJpeg(Mode::kStairDescension, 9));
  const std::string body =
      "{\"session_id\":\"w2\",\"timestamp\":5,\"command\":\"go down\",\"grid\":\"" + b64 + "\"}";
  auto http = prediction->Http({});
  auto ok = http->Post("/v1/predict", Bearer(kGatewayToken), body, "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
  auto refused = http->Post("/v1/predict", Bearer(kWrongToken), body, "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 401);
  // Malformed: the JSON ends inside the grid string; and a grid that is not base64 at its end.
  auto truncated =
      http->Post("/v1/predict", Bearer(kGatewayToken), body.substr(0, body.size() - 10), "application/json");
  ASSERT_TRUE(truncated);
  EXPECT_EQ(truncated->status, 400);
  std::string bad = body;
  bad.insert(bad.size() - 3, "!!");
  auto bad_b64 = http->Post("/v1/predict", Bearer(kGatewayToken), bad, "application/json");
  ASSERT_TRUE(bad_b64);
  EXPECT_EQ(bad_b64->status, 400);
  EXPECT_GE(llm.request_count(), 2u) << "the openai backend was not used";
  ASSERT_TRUE(llm.requests().front().header("Authorization").find(kLlmKey) != std::string::npos)
      << "the key is sent to the LLM server";

  EXPECT_EQ(prediction->process->Terminate(), 0);
  EXPECT_EQ(memory->process->Terminate(), 0);
  const std::string logs[] = {prediction->Log(), memory->Log()};
  ASSERT_NE(logs[0].find("request_id="), std::string::npos) << "no prediction log lines captured:\n"
                                                            << logs[0];
  const std::string grpc_b64 = Base64(request.grid());
  for (const std::string& log : logs) {
    for (const std::string& secret :
         {std::string(kLlmKey), std::string(kGatewayToken), std::string(kAdminToken),
          std::string(kWrongToken), std::string(kMemoryToken)}) {
      EXPECT_EQ(log.find(secret), std::string::npos) << "secret " << secret.substr(0, 6) << "... logged:\n"
                                                     << log;
    }
    // Any 40-character window of a frame's base64 (the start and the middle).
    for (const std::string& frame : {b64, grpc_b64}) {
      EXPECT_EQ(log.find(frame.substr(0, 40)), std::string::npos) << "frame base64 logged:\n" << log;
      EXPECT_EQ(log.find(frame.substr(frame.size() / 2, 40)), std::string::npos) << "frame base64 logged:\n"
                                                                                 << log;
      EXPECT_EQ(log.find(frame.substr(frame.size() - 50, 40)), std::string::npos) << "frame base64 logged:\n"
                                                                                  << log;
    }
  }
}

}  // namespace
}  // namespace locomem::testing
