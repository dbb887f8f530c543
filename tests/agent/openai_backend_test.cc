// The OpenAI-compatible backend against a fake server on a loopback port:
// what the client sends, and how it handles every scripted reply.
#include "locomem/agent/openai_backend.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "locomem/agent/agent_config.h"
#include "support/fake_openai_server.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using locomem::testing::FakeOpenAiServer;
using locomem::testing::FakeReply;
using nlohmann::json;

std::string Base64Decode(const std::string& in) {
  static const std::string kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  int val = 0, bits = -8;
  for (char c : in) {
    const auto pos = kAlphabet.find(c);
    if (pos == std::string::npos) break;
    val = (val << 6) + static_cast<int>(pos);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

/// The image of a "data:image/jpeg;base64,..." URL, decoded.
cv::Mat DecodeJpegDataUrl(const std::string& url) {
  const std::string jpg = Base64Decode(url.substr(std::string("data:image/jpeg;base64,").size()));
  return cv::imdecode(cv::Mat(1, static_cast<int>(jpg.size()), CV_8UC1, const_cast<char*>(jpg.data())),
                      cv::IMREAD_COLOR);
}

class OpenAiBackendTest : public ::testing::Test {
 protected:
  OpenAiConfig Config() const {
    OpenAiConfig c;
    c.base_url = server_.base_url();
    c.model = "gpt-4o-test";
    c.api_key = "sk-test-secret";
    c.initial_backoff = std::chrono::milliseconds(10);
    c.max_backoff = std::chrono::milliseconds(50);
    c.timeout = std::chrono::milliseconds(20000);
    return c;
  }
  std::shared_ptr<PerceptionBackend> Backend(const OpenAiConfig& c) {
    auto b = MakeOpenAiBackend(c);
    EXPECT_TRUE(b.ok()) << b.status().ToString();
    return b.ok() ? *b : nullptr;
  }
  static Event MakeEvent() {
    Event e;
    e.session_id = "worker-1";
    e.timestamp = 88.5;
    e.command = "I'm heading up.";
    e.frames = testing::SyntheticFrames(2);
    return e;
  }
  static PerceptionContext StmCtx() {
    PerceptionContext ctx;
    ctx.stm.lines = {
        "At 80.5: Level-Ground Navigation in a construction environment, interacting with a floor",
        "At 60.0: Stair Ascension in a indoor environment, interacting with a stairs"};
    return ctx;
  }
  static json UserText(const locomem::testing::RecordedRequest& r) {
    return r.json()["messages"][1]["content"][0]["text"];
  }

  FakeOpenAiServer server_;
};

TEST_F(OpenAiBackendTest, SendsModelTemperatureStrictSchemaImageAndStmLines) {
  server_.Enqueue(FakeOpenAiServer::ChatJson(
      FakeOpenAiServer::Perception("Vertical Ladder Up Climbing", 0.85), 900, 150));
  auto b = Backend(Config());
  const Event ev = MakeEvent();
  auto out = b->Perceive(ev, StmCtx());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->perception.mode, Mode::kVerticalLadderUp);
  EXPECT_EQ(out->usage.prompt_tokens, 900);
  EXPECT_EQ(out->usage.completion_tokens, 150);
  EXPECT_EQ(b->name(), "openai");

  const auto reqs = server_.requests();
  ASSERT_EQ(reqs.size(), 1u);
  EXPECT_EQ(reqs[0].path, "/v1/chat/completions");
  EXPECT_EQ(reqs[0].header("Authorization"), "Bearer sk-test-secret");
  const json body = reqs[0].json();
  EXPECT_EQ(body["model"], "gpt-4o-test");
  EXPECT_DOUBLE_EQ(body["temperature"].get<double>(), 0.7);
  EXPECT_EQ(body["max_tokens"], 600);
  const json& rf = body["response_format"];
  EXPECT_EQ(rf["type"], "json_schema");
  EXPECT_EQ(rf["json_schema"]["strict"], true);
  EXPECT_EQ(rf["json_schema"]["schema"]["additionalProperties"], false);
  EXPECT_EQ(rf["json_schema"]["schema"]["required"].size(), 11u);
  EXPECT_EQ(body["messages"][0]["role"], "system");
  EXPECT_NE(body["messages"][0]["content"].get<std::string>().find("Transition safety"), std::string::npos);
  const std::string text = UserText(reqs[0]);
  EXPECT_NE(text.find("I'm heading up."), std::string::npos);
  EXPECT_NE(
      text.find("At 80.5: Level-Ground Navigation in a construction environment, interacting with a floor"),
      std::string::npos);
  EXPECT_NE(text.find("At 60.0: Stair Ascension"), std::string::npos);
  EXPECT_LT(text.find("At 80.5"), text.find("At 60.0"));  // most recent first
  const std::string url = body["messages"][1]["content"][1]["image_url"]["url"];
  const std::string prefix = "data:image/jpeg;base64,";
  ASSERT_EQ(url.rfind(prefix, 0), 0u);
  EXPECT_EQ(Base64Decode(url.substr(prefix.size())), ev.frames.encoded[0]);  // the grid as received
}

TEST_F(OpenAiBackendTest, NoMemContextSaysThereIsNoHistory) {
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception()));
  ASSERT_TRUE(Backend(Config())->Perceive(MakeEvent(), {}).ok());
  EXPECT_NE(UserText(server_.requests()[0]).get<std::string>().find("(none: no recent events)"),
            std::string::npos);
}

TEST_F(OpenAiBackendTest, NineFramesAreSentAsOneComposedGrid) {
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception()));
  Event ev = MakeEvent();
  auto frames = DecodeFrames(testing::SyntheticFrameBytes(50, ".png"));
  ASSERT_TRUE(frames.ok());
  ev.frames = *frames;
  ASSERT_TRUE(Backend(Config())->Perceive(ev, {}).ok());
  const std::string url = server_.requests()[0].json()["messages"][1]["content"][1]["image_url"]["url"];
  ASSERT_EQ(url.rfind("data:image/jpeg;base64,", 0), 0u);
  const cv::Mat img = DecodeJpegDataUrl(url);
  EXPECT_EQ(img.cols, 150);
  EXPECT_EQ(img.rows, 150);
}

TEST_F(OpenAiBackendTest, NineJpegFramesDecodedAtWorkingScaleReachTheModelAtFullResolution) {
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception()));
  Event ev = MakeEvent();
  auto frames = DecodeFrames(testing::SyntheticFrameBytes(240, ".jpg"));  // decoded at 1/2: 120 px
  ASSERT_TRUE(frames.ok());
  ASSERT_TRUE(frames->reduced());
  ev.frames = *frames;
  ASSERT_TRUE(Backend(Config())->Perceive(ev, {}).ok());
  const json body = server_.requests()[0].json();
  const std::string url = body["messages"][1]["content"][1]["image_url"]["url"];
  ASSERT_EQ(url.rfind("data:image/jpeg;base64,", 0), 0u);
  const cv::Mat img = DecodeJpegDataUrl(url);
  EXPECT_EQ(img.cols, 720);
  EXPECT_EQ(img.rows, 720);
  EXPECT_NE(UserText(server_.requests()[0]).get<std::string>().find("240x240 px"), std::string::npos);
}

TEST_F(OpenAiBackendTest, RefineSendsLtmContextInitialPerceptionAndLowerTemperature) {
  server_.Enqueue(
      FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Construction Ladder Down Climbing")));
  LtmHit hit;
  hit.event.mode = Mode::kConstructionLadderDown;
  hit.event.summary = "Worker at the top of the orange construction ladder, about to descend";
  hit.event.command = "I'm walking forward.";
  hit.event.scores = {0.9, 0.3, 0.8, 0.95};
  hit.composite = 0.734;
  hit.similarity = 0.81;
  Perception initial;
  initial.mode = Mode::kLevelGround;
  initial.short_summary = "walking forward near a ladder top";
  auto out = Backend(Config())->Refine(MakeEvent(), StmCtx(), {hit}, initial);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->perception.mode, Mode::kConstructionLadderDown);
  const auto req = server_.requests().at(0);
  EXPECT_DOUBLE_EQ(req.json()["temperature"].get<double>(), 0.5);
  const std::string text = UserText(req);
  EXPECT_NE(
      text.find("1. Construction Ladder Down Climbing: Worker at the top of the orange construction ladder"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("composite 0.73"), std::string::npos);
  EXPECT_NE(text.find("discrepancy 0.8"), std::string::npos);
  EXPECT_NE(text.find("- mode: Level-Ground Navigation"), std::string::npos);
  EXPECT_NE(text.find("walking forward near a ladder top"), std::string::npos);
  EXPECT_NE(text.find("At 80.5: Level-Ground Navigation"), std::string::npos);
}

TEST_F(OpenAiBackendTest, InvalidJsonThenValidUsesOneRepairAttempt) {
  server_.Enqueue(FakeOpenAiServer::Chat("Sure! The worker is climbing. {not json", 100, 10));
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension"), 200, 20));
  auto out = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->perception.mode, Mode::kStairAscension);
  EXPECT_EQ(out->usage.total(), 330);
  const auto reqs = server_.requests();
  ASSERT_EQ(reqs.size(), 2u);
  const json msgs = reqs[1].json()["messages"];
  ASSERT_EQ(msgs.size(), 4u);
  EXPECT_EQ(msgs[2]["role"], "assistant");
  EXPECT_EQ(msgs[2]["content"], "Sure! The worker is climbing. {not json");
  EXPECT_EQ(msgs[3]["role"], "user");
  EXPECT_NE(msgs[3]["content"].get<std::string>().find("perception is not valid JSON"), std::string::npos);
}

TEST_F(OpenAiBackendTest, MarkdownFencedJsonIsAccepted) {
  server_.Enqueue(
      FakeOpenAiServer::Chat("```json\n" + FakeOpenAiServer::Perception("Sitting Down").dump() + "\n```"));
  auto out = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->perception.mode, Mode::kSittingDown);
}

TEST_F(OpenAiBackendTest, WrongEnumTwiceIsAnErrorNamingTheField) {
  server_.SetDefault(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Jumping")));
  auto out = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(out.status().message().find("locomotion_mode 'Jumping' is not one of the 12 modes"),
            std::string::npos)
      << out.status().message();
  EXPECT_NE(out.status().message().find("after 1 repair attempt"), std::string::npos);
  EXPECT_EQ(server_.request_count(), 2u);
}

TEST_F(OpenAiBackendTest, OutOfRangeScoreIsRepairedOrRejected) {
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Level-Ground Navigation", 1.7)));
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Level-Ground Navigation", 0.7)));
  auto ok = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_DOUBLE_EQ(ok->perception.scores.confidence, 0.7);

  server_.SetDefault(
      FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Level-Ground Navigation", 0.5, 2.0)));
  auto bad = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("vagueness is 2, outside [0,1]"), std::string::npos)
      << bad.status().message();
}

TEST_F(OpenAiBackendTest, RetriesA429HonouringRetryAfter) {
  server_.Enqueue(FakeOpenAiServer::Error(429, "slow down", 0.2));
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception()));
  auto out = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(server_.request_count(), 2u);
}

TEST_F(OpenAiBackendTest, ARetryAfterBeyondTheLimitFailsAtOnce) {
  server_.SetDefault(FakeOpenAiServer::Error(429, "come back tomorrow", 86400));
  auto out = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(out.status().message().find("HTTP 429"), std::string::npos);
  EXPECT_EQ(server_.request_count(), 1u);
}

TEST_F(OpenAiBackendTest, Retries500sThenSucceeds) {
  server_.Enqueue(FakeOpenAiServer::Error(500, "boom"));
  server_.Enqueue(FakeOpenAiServer::Error(503, "busy"));
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Low Space Navigation")));
  auto out = Backend(Config())->Perceive(MakeEvent(), {});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->perception.mode, Mode::kLowSpace);
  EXPECT_EQ(server_.request_count(), 3u);
}

TEST_F(OpenAiBackendTest, PersistentServerErrorsAreUnavailableAfterBoundedAttempts) {
  server_.SetDefault(FakeOpenAiServer::Error(502, "bad gateway"));
  OpenAiConfig c = Config();
  c.max_attempts = 3;
  auto out = Backend(c)->Perceive(MakeEvent(), {});
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(out.status().message().find("HTTP 502 after 3 attempt(s)"), std::string::npos)
      << out.status().message();
  EXPECT_EQ(server_.request_count(), 3u);
}

TEST_F(OpenAiBackendTest, AHangPastTheTimeoutIsDeadlineExceeded) {
  FakeReply hang = FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception());
  hang.delay = std::chrono::milliseconds(20000);
  server_.SetDefault(hang);
  OpenAiConfig c = Config();
  c.timeout = std::chrono::milliseconds(300);
  auto out = Backend(c)->Perceive(MakeEvent(), {});
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(out.status().message().find("timed out"), std::string::npos) << out.status().message();
  EXPECT_EQ(server_.request_count(), 1u);  // a timed-out attempt is not retried
}

TEST_F(OpenAiBackendTest, TheRequestDeadlineCapsTheCall) {
  FakeReply hang = FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception());
  hang.delay = std::chrono::milliseconds(20000);
  server_.SetDefault(hang);
  PerceptionContext ctx;
  ctx.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  auto out = Backend(Config())->Perceive(MakeEvent(), ctx);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kDeadlineExceeded);

  ctx.deadline = std::chrono::steady_clock::now() - std::chrono::milliseconds(1);
  auto expired = Backend(Config())->Perceive(MakeEvent(), ctx);
  EXPECT_EQ(expired.status().code(), StatusCode::kDeadlineExceeded);
}

TEST_F(OpenAiBackendTest, ConnectionRefusedIsUnavailableAfterRetries) {
  OpenAiConfig c = Config();
  c.base_url = "http://127.0.0.1:" + std::to_string(locomem::testing::ClosedLoopbackPort()) + "/v1";
  c.max_attempts = 2;
  auto out = Backend(c)->Perceive(MakeEvent(), {});
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(out.status().message().find("LLM call"), std::string::npos);
}

TEST_F(OpenAiBackendTest, AuthAndRequestErrorsMapToTheirCodes) {
  server_.Enqueue(FakeOpenAiServer::Error(401, "bad key"));
  EXPECT_EQ(Backend(Config())->Perceive(MakeEvent(), {}).status().code(), StatusCode::kUnauthenticated);
  server_.Enqueue(FakeOpenAiServer::Error(400, "image too large"));
  auto r = Backend(Config())->Perceive(MakeEvent(), {});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("image too large"), std::string::npos);
  server_.Enqueue(FakeOpenAiServer::Error(404, "no such model"));
  EXPECT_EQ(Backend(Config())->Perceive(MakeEvent(), {}).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(server_.request_count(), 3u);  // none of these is retried
}

TEST_F(OpenAiBackendTest, JsonObjectModeAndNoApiKey) {
  server_.Enqueue(FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception()));
  OpenAiConfig c = Config();
  c.response_format = "json_object";
  c.api_key.clear();
  c.temperature_perceive = 0.2;
  c.max_tokens = 321;
  ASSERT_TRUE(Backend(c)->Perceive(MakeEvent(), {}).ok());
  const auto req = server_.requests()[0];
  EXPECT_EQ(req.json()["response_format"]["type"], "json_object");
  EXPECT_EQ(req.header("Authorization"), "");
  EXPECT_DOUBLE_EQ(req.json()["temperature"].get<double>(), 0.2);
  EXPECT_EQ(req.json()["max_tokens"], 321);
}

TEST(OpenAiConfigTest, EnvironmentOverridesConfig) {
  AgentConfig cfg;
  config::Environment env({{"LOCOMEM_LLM_BASE_URL", "http://127.0.0.1:9/v1"},
                           {"LOCOMEM_LLM_MODEL", "llama3"},
                           {"OPENAI_API_KEY", "sk-fallback"}});
  ASSERT_TRUE(ApplyEnvOverrides(cfg, env).ok());
  const OpenAiConfig& c = cfg.llm;
  EXPECT_EQ(c.base_url, "http://127.0.0.1:9/v1");
  EXPECT_EQ(c.model, "llama3");
  EXPECT_EQ(c.api_key, "sk-fallback");
  // The embedder follows the LLM's address and key unless given its own.
  EXPECT_EQ(cfg.embedder.openai.base_url, "http://127.0.0.1:9/v1");
  EXPECT_EQ(cfg.embedder.openai.api_key, "sk-fallback");
  EXPECT_EQ(cfg.speech.openai.api_key, "sk-fallback");
  AgentConfig primary;
  ASSERT_TRUE(ApplyEnvOverrides(primary, config::Environment({{"LOCOMEM_LLM_API_KEY", "sk-primary"},
                                                              {"OPENAI_API_KEY", "x"}}))
                  .ok());
  EXPECT_EQ(primary.llm.api_key, "sk-primary");
}

TEST(OpenAiConfigTest, RejectsBadSettings) {
  OpenAiConfig c;
  EXPECT_TRUE(ValidateOpenAiConfig(c).ok());
  c.base_url = "ftp://x";
  EXPECT_FALSE(ValidateOpenAiConfig(c).ok());
  c = {};
  c.temperature_refine = 3;
  EXPECT_FALSE(ValidateOpenAiConfig(c).ok());
  c = {};
  c.max_tokens = 0;
  EXPECT_FALSE(ValidateOpenAiConfig(c).ok());
  c = {};
  c.prompt_version = "v999";
  EXPECT_NE(ValidateOpenAiConfig(c).message().find("v999"), std::string::npos);
  c = {};
  c.image_detail = "ultra";
  EXPECT_FALSE(MakeOpenAiBackend(c).ok());
}

}  // namespace
}  // namespace locomem::agent
