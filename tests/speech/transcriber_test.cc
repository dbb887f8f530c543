// The OpenAI-compatible transcription backend against a local fake server:
// the request it sends, the reply shapes, every failure, and the fallback
// to the embedded recogniser with the circuit breaker.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <mutex>

#include "locomem/agent/speech/fallback_recognizer.h"
#include "locomem/agent/speech/openai_transcriber.h"
#include "locomem/agent/speech/pocketsphinx_recognizer.h"
#include "locomem/synth/speech.h"
#include "support/fake_openai_server.h"
#include "support/installed.h"

namespace locomem::agent::speech {
namespace {

using testing::FakeOpenAiServer;
using testing::FakeReply;
using testing::kTranscriptionsPath;

Audio Tone() {
  Audio a;
  for (int i = 0; i < 16000; ++i)
    a.samples.push_back(static_cast<std::int16_t>(6000 * std::sin(2 * 3.14159265 * 300 * i / 16000.0)));
  return a;
}

TranscriptionConfig Config(const FakeOpenAiServer& server) {
  TranscriptionConfig c;
  c.base_url = server.base_url();
  c.api_key = "sk-test";
  c.model = "whisper-small";
  c.timeout = std::chrono::milliseconds(800);
  c.max_attempts = 2;
  c.initial_backoff = std::chrono::milliseconds(1);
  c.max_backoff = std::chrono::milliseconds(2);
  return c;
}

TEST(OpenAiTranscriber, SendsMultipartWavAndReadsVerboseJson) {
  FakeOpenAiServer server;
  server.Enqueue(FakeOpenAiServer::Transcription(" I'm climbing down the ladder.", -0.2, 0.1),
                 kTranscriptionsPath);
  auto asr = MakeOpenAiTranscriber(Config(server));
  ASSERT_TRUE(asr.ok()) << asr.status().ToString();
  const auto t = (*asr)->Transcribe(Tone(), {});
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->text, "i'm climbing down the ladder");
  EXPECT_EQ(t->recognizer, "openai");
  EXPECT_NEAR(t->confidence, std::exp(-0.2) * 0.9, 1e-9);
  const auto reqs = server.requests();
  ASSERT_EQ(reqs.size(), 1u);
  EXPECT_EQ(reqs[0].path, kTranscriptionsPath);
  EXPECT_EQ(reqs[0].header("Authorization"), "Bearer sk-test");
  EXPECT_NE(reqs[0].header("Content-Type").find("multipart/form-data; boundary="), std::string::npos);
  std::map<std::string, testing::RecordedPart> parts;
  for (const auto& p : reqs[0].parts) parts[p.name] = p;
  EXPECT_EQ(parts["model"].content, "whisper-small");
  EXPECT_EQ(parts["response_format"].content, "verbose_json");
  EXPECT_EQ(parts["language"].content, "en");
  EXPECT_EQ(parts["file"].filename, "command.wav");
  // The decoded utterance as 16 kHz mono WAV, sample for sample.
  const auto sent = DecodeAudio(parts["file"].content);
  ASSERT_TRUE(sent.ok()) << sent.status().ToString();
  EXPECT_EQ(sent->samples, Tone().samples);
}

TEST(OpenAiTranscriber, PlainTextReplyGetsTheDefaultConfidence) {
  FakeOpenAiServer server;
  server.Enqueue(FakeOpenAiServer::Transcription("Going up.", std::nullopt), kTranscriptionsPath);
  auto cfg = Config(server);
  cfg.default_confidence = 0.7;
  const auto t = (*MakeOpenAiTranscriber(cfg))->Transcribe(Tone(), {});
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->text, "going up");
  EXPECT_DOUBLE_EQ(t->confidence, 0.7);
}

TEST(OpenAiTranscriber, FailureMatrix) {
  struct Case {
    std::string name;
    std::vector<FakeReply> replies;
    StatusCode code;
    std::string message;
    std::size_t requests;
  };
  const std::vector<Case> cases = {
      {"retried_5xx_then_ok",
       {FakeOpenAiServer::Error(503, "busy"), FakeOpenAiServer::Transcription("okay")},
       StatusCode::kOk,
       "",
       2},
      {"5xx_every_attempt",
       {FakeOpenAiServer::Error(500, "down"), FakeOpenAiServer::Error(500, "down")},
       StatusCode::kUnavailable,
       "after 2 attempt(s)",
       2},
      {"rate_limited",
       {FakeOpenAiServer::Error(429, "slow down"), FakeOpenAiServer::Error(429, "slow down")},
       StatusCode::kUnavailable,
       "HTTP 429",
       2},
      {"bad_key", {FakeOpenAiServer::Error(401, "no")}, StatusCode::kUnauthenticated, "API key", 1},
      {"forbidden", {FakeOpenAiServer::Error(403, "no")}, StatusCode::kPermissionDenied, "access denied", 1},
      {"wrong_url",
       {FakeOpenAiServer::Error(404, "no such model")},
       StatusCode::kFailedPrecondition,
       "check base_url and model",
       1},
      {"rejected_upload",
       {FakeOpenAiServer::Error(400, "bad file")},
       StatusCode::kInvalidArgument,
       "rejected",
       1},
      {"not_json",
       {FakeReply{200, "<html>gateway</html>", {}, {}, {}}},
       StatusCode::kUnavailable,
       "has no \"text\"",
       1},
      {"no_words", {FakeOpenAiServer::Transcription("  ...  ")}, StatusCode::kInvalidArgument, "no words", 1},
      {"hang",
       {FakeReply{200, "{}", {}, std::chrono::milliseconds(3000), {}}},
       StatusCode::kDeadlineExceeded,
       "timed out",
       1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    FakeOpenAiServer server;
    for (const FakeReply& r : c.replies) server.Enqueue(r, kTranscriptionsPath);
    const auto t = (*MakeOpenAiTranscriber(Config(server)))->Transcribe(Tone(), {});
    if (c.code == StatusCode::kOk) {
      EXPECT_TRUE(t.ok()) << t.status().ToString();
    } else {
      ASSERT_FALSE(t.ok());
      EXPECT_EQ(t.status().code(), c.code) << t.status().ToString();
      EXPECT_NE(t.status().message().find(c.message), std::string::npos) << t.status().message();
    }
    EXPECT_EQ(server.request_count(), c.requests);
  }
  // Unreachable server.
  TranscriptionConfig dead;
  dead.base_url = "http://127.0.0.1:1/v1";
  dead.max_attempts = 1;
  const auto t = (*MakeOpenAiTranscriber(dead))->Transcribe(Tone(), {});
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kUnavailable);
}

TEST(OpenAiTranscriber, RefusesBadSettings) {
  TranscriptionConfig c;
  c.base_url = "ftp://x";
  EXPECT_EQ(ValidateTranscriptionConfig(c).code(), StatusCode::kInvalidArgument);
  c = {};
  c.max_attempts = 0;
  EXPECT_EQ(ValidateTranscriptionConfig(c).code(), StatusCode::kInvalidArgument);
}

class RecordingObserver final : public FallbackObserver {
 public:
  void OnFallback(std::string_view, std::string_view fallback, std::string_view reason) override {
    std::lock_guard l(mu);
    reasons.push_back(std::string(fallback) + ":" + std::string(reason));
  }
  void OnBreakerState(std::string_view, BreakerState s) override {
    std::lock_guard l(mu);
    states.push_back(s);
  }
  std::mutex mu;
  std::vector<std::string> reasons;
  std::vector<BreakerState> states;
};

TEST(FallbackRecognizer, TheEmbeddedRecognizerAnswersWhenTheServerFailsAndTheBreakerOpens) {
  LOCOMEM_REQUIRE_INSTALLED(synth::SpeechToolsAvailable(),
                            "flite or sox is not installed: no speech to recognise");
  auto embedded = MakePocketSphinxRecognizer({});
  LOCOMEM_REQUIRE_INSTALLED(embedded.ok(),
                            "pocketsphinx-en-us is not installed: " << embedded.status().ToString());
  const auto wav = synth::RenderSpeech("I'm going up the stairs.", {});
  ASSERT_TRUE(wav.ok()) << wav.status().ToString();
  const Audio audio = *DecodeAudio(*wav);

  FakeOpenAiServer server;
  server.SetDefault(FakeOpenAiServer::Error(500, "down"), kTranscriptionsPath);
  FallbackConfig fb;
  fb.circuit_failures = 2;
  fb.circuit_open = std::chrono::minutes(5);
  RecordingObserver observer;
  auto asr = MakeFallbackRecognizer(*MakeOpenAiTranscriber(Config(server)), *embedded, fb, &observer);
  for (int i = 0; i < 3; ++i) {
    const auto t = asr->Transcribe(audio, {});
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    EXPECT_EQ(t->recognizer, "pocketsphinx");
    EXPECT_EQ(t->text, "i'm going up the stairs");
    EXPECT_NE(t->fallback_reason.find(i < 2 ? "openai failed: UNAVAILABLE" : "circuit open"),
              std::string::npos)
        << t->fallback_reason;
  }
  // Two failures opened the breaker: the third call did not reach the server.
  EXPECT_EQ(server.request_count(), 4u);  // 2 calls x 2 attempts
  std::lock_guard l(observer.mu);
  EXPECT_EQ(observer.reasons,
            (std::vector<std::string>{"pocketsphinx:UNAVAILABLE", "pocketsphinx:UNAVAILABLE",
                                      "pocketsphinx:circuit_open"}));
  ASSERT_FALSE(observer.states.empty());
  EXPECT_EQ(observer.states.back(), BreakerState::kOpen);
}

TEST(FallbackRecognizer, AudioTheServerRejectsIsNotRetriedElsewhereAndADeadlineSkipsTheServer) {
  auto embedded = MakePocketSphinxRecognizer({});
  LOCOMEM_REQUIRE_INSTALLED(embedded.ok(), "pocketsphinx-en-us is not installed");
  FakeOpenAiServer server;
  server.Enqueue(FakeOpenAiServer::Error(400, "unsupported file"), kTranscriptionsPath);
  FallbackConfig fb;
  RecordingObserver observer;
  auto asr = MakeFallbackRecognizer(*MakeOpenAiTranscriber(Config(server)), *embedded, fb, &observer);
  const auto t = asr->Transcribe(Tone(), {});
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument);
  // A deadline inside the reserve: the server is not called at all.
  RecognizeOptions late;
  late.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  const auto skipped = asr->Transcribe(Tone(), late);
  EXPECT_EQ(server.request_count(), 1u);
  // (The tone holds no words, so the fallback has nothing to say either.)
  ASSERT_FALSE(skipped.ok());
  EXPECT_NE(skipped.status().message().find("openai skipped"), std::string::npos)
      << skipped.status().message();
}

}  // namespace
}  // namespace locomem::agent::speech
