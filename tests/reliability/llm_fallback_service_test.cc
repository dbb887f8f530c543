// End to end through the real locomem-prediction binary: `backend: openai`
// pointed at the fake OpenAI server, which answers HTTP 500. Predict still
// answers OK, from the local backend, with a fallback_reason; the fallback
// counter and the open breaker show on /metrics, and the open breaker keeps
// later predictions away from the LLM.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdio>
#include <string>

#include "services/prediction_test_util.h"
#include "support/fake_openai_server.h"

namespace locomem::testing {
namespace {

std::string WriteFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  EXPECT_NE(f, nullptr) << path;
  if (f) {
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  return path;
}

TEST(LlmFallbackService, OpenAiBackendAnsweringHttp500IsAnsweredByLocalWithAReason) {
  FakeOpenAiServer llm;
  llm.SetDefault(FakeOpenAiServer::Error(500, "the fake LLM is down"));
  const std::string dir = MakeTempDir("locomem-rel-llm");
  const std::string config = WriteFile(dir + "/prediction.yaml",
                                       "agent:\n"
                                       "  backend: openai\n"
                                       "  llm:\n"
                                       "    base_url: " +
                                           llm.base_url() +
                                           "\n"
                                           "    model: fake-4o\n"
                                           "    max_attempts: 2\n"
                                           "    initial_backoff_ms: 10\n"
                                           "    max_backoff_ms: 20\n"
                                           "  fallback:\n"
                                           "    circuit_failures: 2\n"
                                           "    circuit_open_ms: 600000\n");
  PredictionServer::Options opts;
  opts.extra_args = {"--config", config};
  auto server = PredictionServer::Start(opts);
  ASSERT_NE(server, nullptr);
  auto stub = server->Stub();

  v1::PredictResult first;
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(20));
    const auto s =
        stub->Predict(&ctx, MakeRequest("rel-fb", 1, "I'm walking forward", Mode::kLevelGround), &first);
    ASSERT_TRUE(s.ok()) << s.error_message() << "\n" << server->process().Log();
  }
  EXPECT_EQ(first.backend(), "local");
  EXPECT_NE(first.fallback_reason().find("openai failed: UNAVAILABLE"), std::string::npos)
      << first.fallback_reason();
  EXPECT_NE(first.fallback_reason().find("HTTP 500"), std::string::npos) << first.fallback_reason();
  EXPECT_NE(first.fallback_reason().find("local answered"), std::string::npos) << first.fallback_reason();
  EXPECT_FALSE(first.degraded());
  const std::size_t seen_after_first = llm.request_count();
  EXPECT_GE(seen_after_first, 2u);  // max_attempts per LLM call

  // Until the breaker opens (2 failed calls), then no call reaches the LLM.
  v1::PredictResult later;
  for (int i = 2; i <= 4; ++i) {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(20));
    const auto s =
        stub->Predict(&ctx, MakeRequest("rel-fb", i, "I'm walking forward", Mode::kLevelGround), &later);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(later.backend(), "local");
  }
  EXPECT_NE(later.fallback_reason().find("circuit open"), std::string::npos) << later.fallback_reason();
  EXPECT_LE(llm.request_count(), 4u);  // 2 failed calls x 2 attempts, whatever the refinements

  httplib::Client http("127.0.0.1", server->http_port());
  http.set_read_timeout(20, 0);
  auto metrics = http.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find(
                "locomem_llm_fallbacks_total{fallback=\"local\",primary=\"openai\",reason=\"UNAVAILABLE\"}"),
            std::string::npos)
      << metrics->body;
  EXPECT_NE(metrics->body.find("reason=\"circuit_open\""), std::string::npos);
  EXPECT_NE(metrics->body.find("locomem_llm_circuit_state{primary=\"openai\"} 1"), std::string::npos);
}

}  // namespace
}  // namespace locomem::testing
