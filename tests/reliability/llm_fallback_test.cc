// LLM faults: the real openai backend (libcurl, retries, repair round) talks
// to the fake OpenAI server on loopback, wrapped in the FallbackBackend with
// the real local backend. Each fault must end in a bounded number of requests
// seen by the server, the local backend answering within the deadline, and a
// reason that names the failure. The breaker (manual clock) opens, skips the
// LLM during the cool-down, probes it once and closes when it recovers.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "locomem/agent/fallback_backend.h"
#include "locomem/agent/frames.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/openai_backend.h"
#include "services/prediction_test_util.h"
#include "support/fake_openai_server.h"

namespace locomem::agent {
namespace {

using locomem::testing::FakeOpenAiServer;
using locomem::testing::FakeReply;
using namespace std::chrono_literals;

/// A clock the test moves by hand (the breaker's cool-down).
struct ManualClock {
  std::atomic<std::int64_t> offset_ms{0};
  const CircuitBreaker::Clock::time_point base = CircuitBreaker::Clock::now();
  CircuitBreaker::TimeSource source() {
    return [this] { return base + std::chrono::milliseconds(offset_ms.load()); };
  }
  void Advance(std::chrono::milliseconds d) { offset_ms += d.count(); }
};

Event MakeEvent(double t) {
  Event e;
  e.session_id = "rel-llm";
  e.timestamp = t;
  e.command = "I'm walking forward.";
  auto frames = DecodeGrid(locomem::testing::SyntheticGridJpeg(Mode::kLevelGround));
  EXPECT_TRUE(frames.ok()) << frames.status().ToString();
  if (frames.ok()) e.frames = std::move(frames).value();
  return e;
}

OpenAiConfig LlmConfig(const std::string& base_url) {
  OpenAiConfig c;
  c.base_url = base_url;
  c.model = "fake-4o";
  c.max_attempts = 3;
  c.initial_backoff = 10ms;
  c.max_backoff = 20ms;
  c.repair_attempts = 1;
  return c;
}

class LlmFallbackTest : public ::testing::Test {
 protected:
  std::shared_ptr<FallbackBackend> Make(const std::string& base_url, int circuit_failures = 100) {
    FallbackConfig fc;
    fc.circuit_failures = circuit_failures;
    fc.circuit_open = 30000ms;
    fc.reserve = 1500ms;
    auto llm = MakeOpenAiBackend(LlmConfig(base_url));
    EXPECT_TRUE(llm.ok()) << llm.status().ToString();
    auto fb = MakeFallbackBackend(*llm, local::MakeLocalBackend(), fc, nullptr, clock_.source());
    EXPECT_TRUE(fb.ok()) << fb.status().ToString();
    return *fb;
  }

  /// Perceive with a deadline `budget` from now; checks it returned in time.
  PerceptionOutput PerceiveWithin(PerceptionBackend& b, std::chrono::milliseconds budget) {
    PerceptionContext ctx;
    const auto start = std::chrono::steady_clock::now();
    ctx.deadline = start + budget;
    auto out = b.Perceive(event_, ctx);
    const auto done = std::chrono::steady_clock::now();
    EXPECT_TRUE(out.ok()) << out.status().ToString();
    EXPECT_LE(done, *ctx.deadline)
        << "answered " << std::chrono::duration_cast<std::chrono::milliseconds>(done - start).count()
        << " ms after the start, deadline " << budget.count() << " ms";
    return out.ok() ? std::move(out).value() : PerceptionOutput{};
  }

  ManualClock clock_;
  FakeOpenAiServer server_;
  Event event_ = MakeEvent(10);
};

struct Fault {
  const char* name;
  std::function<void(FakeOpenAiServer&)> arm;
  std::size_t requests;  ///< exactly this many reach the server
  const char* reason;    ///< substring of fallback_reason
};

std::string ValidBody() {
  return FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension")).body;
}

TEST_F(LlmFallbackTest, EveryLlmFaultEndsInABoundedRetryAndTheLocalAnswerWithinTheDeadline) {
  const Fault faults[] = {
      {"hang past the deadline",
       [](FakeOpenAiServer& s) {
         s.SetDefault(FakeReply{200, ValidBody(), {}, 60s, {}});
       },
       1, "openai failed: DEADLINE_EXCEEDED"},
      {"429 storm",
       [](FakeOpenAiServer& s) { s.SetDefault(FakeOpenAiServer::Error(429, "slow down", 0.01)); }, 3,
       "HTTP 429 after 3 attempt(s)"},
      {"500s", [](FakeOpenAiServer& s) { s.SetDefault(FakeOpenAiServer::Error(500, "boom")); }, 3,
       "HTTP 500 after 3 attempt(s)"},
      {"truncated body",
       [](FakeOpenAiServer& s) {
         s.SetDefault(FakeReply{200, ValidBody(), {}, 0ms, std::size_t{40}});
       },
       3, "openai failed: UNAVAILABLE"},
      {"non-JSON reply",
       [](FakeOpenAiServer& s) {
         s.SetDefault(FakeReply{200, "<html>bad gateway</html>", {}, 0ms, {}});
       },
       1, "reply is not JSON"},
      {"wrong mode",
       [](FakeOpenAiServer& s) {
         s.SetDefault(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Flying Upwards")));
       },
       2, "openai failed: INVALID_ARGUMENT"},
      {"out-of-range scores",
       [](FakeOpenAiServer& s) {
         s.SetDefault(
             FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension", 1.7, 0.1, -0.2)));
       },
       2, "openai failed: INVALID_ARGUMENT"},
  };
  for (const Fault& f : faults) {
    SCOPED_TRACE(f.name);
    FakeOpenAiServer server;
    f.arm(server);
    auto b = Make(server.base_url());
    const PerceptionOutput out = PerceiveWithin(*b, 4000ms);
    EXPECT_EQ(out.answered_by, "local");
    EXPECT_NE(out.fallback_reason.find(f.reason), std::string::npos) << out.fallback_reason;
    EXPECT_NE(out.fallback_reason.find("; local answered"), std::string::npos) << out.fallback_reason;
    EXPECT_TRUE(ValidatePerception(out.perception).ok());
    EXPECT_EQ(server.request_count(), f.requests) << out.fallback_reason;
  }
}

TEST_F(LlmFallbackTest, ConnectionRefusedFallsBackWithoutAnyRequest) {
  auto b = Make("http://127.0.0.1:" + std::to_string(locomem::testing::ClosedLoopbackPort()) + "/v1");
  const PerceptionOutput out = PerceiveWithin(*b, 4000ms);
  EXPECT_EQ(out.answered_by, "local");
  EXPECT_NE(out.fallback_reason.find("openai failed: UNAVAILABLE"), std::string::npos) << out.fallback_reason;
  EXPECT_EQ(server_.request_count(), 0u);
}

TEST_F(LlmFallbackTest, AHealthyLlmAnswersItselfAndNamesNoFallback) {
  server_.SetDefault(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension")));
  auto b = Make(server_.base_url());
  const PerceptionOutput out = PerceiveWithin(*b, 4000ms);
  EXPECT_TRUE(out.answered_by.empty());
  EXPECT_TRUE(out.fallback_reason.empty());
  EXPECT_EQ(out.perception.mode, Mode::kStairAscension);
  EXPECT_EQ(b->name(), "openai");
}

TEST_F(LlmFallbackTest, TooLittleTimeLeftSkipsTheLlm) {
  server_.SetDefault(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension")));
  auto b = Make(server_.base_url());
  const PerceptionOutput out = PerceiveWithin(*b, 1400ms);  // less than the 1500 ms reserve
  EXPECT_EQ(out.answered_by, "local");
  EXPECT_NE(out.fallback_reason.find("openai skipped:"), std::string::npos) << out.fallback_reason;
  EXPECT_NE(out.fallback_reason.find("kept for the fallback"), std::string::npos) << out.fallback_reason;
  EXPECT_EQ(server_.request_count(), 0u);
}

TEST_F(LlmFallbackTest, BreakerOpensSkipsTheLlmProbesAfterTheCoolDownAndClosesOnRecovery) {
  server_.SetDefault(FakeOpenAiServer::Error(500, "down"));
  auto b = Make(server_.base_url(), /*circuit_failures=*/2);
  // Two failing calls (3 attempts each) open the breaker.
  for (int i = 0; i < 2; ++i) {
    const auto out = PerceiveWithin(*b, 4000ms);
    EXPECT_EQ(out.answered_by, "local");
    EXPECT_NE(out.fallback_reason.find("HTTP 500"), std::string::npos) << out.fallback_reason;
  }
  EXPECT_EQ(server_.request_count(), 6u);
  EXPECT_EQ(b->breaker().state(), BreakerState::kOpen);

  // Cool-down: the LLM is not called at all.
  for (int i = 0; i < 3; ++i) {
    clock_.Advance(5000ms);
    const auto out = PerceiveWithin(*b, 4000ms);
    EXPECT_EQ(out.answered_by, "local");
    EXPECT_NE(out.fallback_reason.find("openai skipped: circuit open for another"), std::string::npos)
        << out.fallback_reason;
  }
  EXPECT_EQ(server_.request_count(), 6u);

  // After the cool-down one probe goes through; it fails: open again at once.
  clock_.Advance(20000ms);
  EXPECT_EQ(b->breaker().state(), BreakerState::kHalfOpen);
  auto probe = PerceiveWithin(*b, 4000ms);
  EXPECT_NE(probe.fallback_reason.find("openai failed (circuit probe)"), std::string::npos)
      << probe.fallback_reason;
  EXPECT_EQ(server_.request_count(), 9u);
  EXPECT_EQ(b->breaker().state(), BreakerState::kOpen);
  (void)PerceiveWithin(*b, 4000ms);
  EXPECT_EQ(server_.request_count(), 9u);

  // The LLM recovers; the next probe succeeds and closes the breaker.
  server_.SetDefault(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension")));
  clock_.Advance(31000ms);
  auto ok = PerceiveWithin(*b, 4000ms);
  EXPECT_TRUE(ok.answered_by.empty()) << ok.fallback_reason;
  EXPECT_EQ(ok.perception.mode, Mode::kStairAscension);
  EXPECT_EQ(b->breaker().state(), BreakerState::kClosed);
  EXPECT_EQ(server_.request_count(), 10u);
  (void)PerceiveWithin(*b, 4000ms);
  EXPECT_EQ(server_.request_count(), 11u);
}

TEST_F(LlmFallbackTest, RefineFallsBackToo) {
  server_.SetDefault(FakeOpenAiServer::Error(503, "overloaded"));
  auto b = Make(server_.base_url());
  PerceptionContext ctx;
  ctx.deadline = std::chrono::steady_clock::now() + 4000ms;
  Perception initial;
  initial.mode = Mode::kLevelGround;
  initial.mode_probabilities.assign(kModeCount, 1.0 / kModeCount);
  initial.scores = Scores{0.5, 0.5, 0.5, 0.5};
  auto out = b->Refine(event_, ctx, {}, initial);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->answered_by, "local");
  EXPECT_NE(out->fallback_reason.find("HTTP 503"), std::string::npos) << out->fallback_reason;
}

}  // namespace
}  // namespace locomem::agent
