// Spoken commands through the real locomem-prediction binary: audio over
// gRPC (unary and stream) and REST (JSON base64 and multipart), the
// transcript in the result and in STM, text winning over audio, and every
// bad-audio case with its code, status and message, after which the service
// is up and the session's memory untouched.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "locomem/agent/speech/audio.h"
#include "locomem/synth/speech.h"
#include "locomem/text.h"
#include "prediction_test_util.h"
#include "support/installed.h"
#include "support/opus_writer.h"

namespace locomem::testing {
namespace {

using nlohmann::json;
namespace speech = agent::speech;

constexpr std::size_t kAudioLimit = 400000;  // set in the server's config below

std::vector<std::int16_t> Tone(int rate, double seconds, int channels = 1, double amp = 8000) {
  const auto n = static_cast<std::size_t>(rate * seconds);
  std::vector<std::int16_t> s(n * static_cast<std::size_t>(channels));
  for (std::size_t i = 0; i < s.size(); ++i)
    s[i] = static_cast<std::int16_t>(
        amp * std::sin(2 * 3.14159265 * 440 * static_cast<double>(i / channels) / rate));
  return s;
}

struct BadAudio {
  std::string name;
  std::string bytes;
  grpc::StatusCode code;
  int http;
  std::string message;
};

std::vector<BadAudio> BadAudioCases() {
  const std::string wav = speech::EncodeWav(Tone(16000, 1.0), 16000);
  std::string float_wav = wav;
  float_wav[20] = 3;
  std::string vorbis_like = "OggS" + std::string(60, '\0');
  return {
      {"not_audio", "GIF89a not a sound", grpc::INVALID_ARGUMENT, 400, "unsupported format"},
      {"truncated_wav", wav.substr(0, wav.size() / 3), grpc::INVALID_ARGUMENT, 400, "truncated"},
      {"header_only", wav.substr(0, 30), grpc::INVALID_ARGUMENT, 400, "truncated inside its 'fmt ' chunk"},
      {"float_wav", float_wav, grpc::INVALID_ARGUMENT, 400, "PCM 16-bit only"},
      {"rate_96k", speech::EncodeWav(Tone(96000, 0.5), 96000), grpc::INVALID_ARGUMENT, 400, "96000 Hz"},
      {"silent", speech::EncodeWav(std::vector<std::int16_t>(16000, 0), 16000), grpc::INVALID_ARGUMENT, 400,
       "silent"},
      {"too_short", speech::EncodeWav(Tone(16000, 0.04), 16000), grpc::INVALID_ARGUMENT, 400, "shorter than"},
      {"too_long", speech::EncodeWav(Tone(8000, 11.0), 8000), grpc::INVALID_ARGUMENT, 400,
       "longer than the limit of 10 s"},
      {"broken_ogg", vorbis_like, grpc::INVALID_ARGUMENT, 400, "Ogg/Opus"},
      {"too_large", speech::EncodeWav(Tone(16000, 9.0, 2), 16000, 2), grpc::RESOURCE_EXHAUSTED, 413,
       "larger than the limit of 400000 bytes"},
  };
}

class SpeechServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string dir = MakeTempDir("locomem-speech-svc");
    const std::string cfg = dir + "/prediction.yaml";
    std::ofstream(cfg) << "agent:\n  speech:\n    max_audio_bytes: " << kAudioLimit << "\n";
    PredictionServer::Options o;
    o.extra_args = {"--config", cfg};
    server_ = PredictionServer::Start(o).release();
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(server_, nullptr);
    http_ = std::make_unique<httplib::Client>("127.0.0.1", server_->http_port());
    http_->set_read_timeout(60, 0);
  }

  // The session has no STM entry: the refused request changed nothing.
  void ExpectNoMemory(const std::string& session) {
    auto stub = server_->Stub();
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(10));
    v1::GetSessionRequest req;
    req.set_session_id(session);
    v1::GetSessionResponse resp;
    EXPECT_EQ(stub->GetSession(&ctx, req, &resp).error_code(), grpc::NOT_FOUND) << session;
  }

  static std::string Rendered(const std::string& text) {
    auto wav = synth::RenderSpeech(text, {});
    EXPECT_TRUE(wav.ok()) << wav.status().ToString();
    return wav.ok() ? *wav : std::string();
  }

  static PredictionServer* server_;
  std::unique_ptr<httplib::Client> http_;
};
PredictionServer* SpeechServiceTest::server_ = nullptr;

TEST_F(SpeechServiceTest, EveryBadAudioIsRefusedOverGrpcUnaryAndStream) {
  auto stub = server_->Stub();
  for (const BadAudio& c : BadAudioCases()) {
    SCOPED_TRACE(c.name);
    const std::string session = "bad-grpc-" + c.name;
    auto req = MakeRequest(session, 10.0, "", Mode::kLevelGround);
    req.set_audio(c.bytes);
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    v1::PredictResult out;
    const grpc::Status s = stub->Predict(&ctx, req, &out);
    EXPECT_EQ(s.error_code(), c.code) << s.error_message();
    EXPECT_NE(s.error_message().find(c.message), std::string::npos) << s.error_message();
    ExpectNoMemory(session);
  }
  // A stream reports the bad event and stays open for the next one.
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(60));
  auto stream = stub->StreamPredict(&ctx);
  auto bad = MakeRequest("bad-stream", 10.0, "", Mode::kLevelGround);
  bad.set_audio("definitely not audio");
  ASSERT_TRUE(stream->Write(bad));
  auto good = MakeRequest("bad-stream", 11.0, "I'm walking forward", Mode::kLevelGround);
  ASSERT_TRUE(stream->Write(good));
  stream->WritesDone();
  v1::PredictResult r1, r2;
  ASSERT_TRUE(stream->Read(&r1));
  ASSERT_TRUE(stream->Read(&r2));
  EXPECT_EQ(r1.error().status(), "INVALID_ARGUMENT");
  EXPECT_NE(r1.error().message().find("unsupported format"), std::string::npos) << r1.error().message();
  EXPECT_FALSE(r2.has_error());
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(HealthStatus(server_->grpc_address()), "SERVING");
}

TEST_F(SpeechServiceTest, EveryBadAudioIsRefusedOverRestJsonAndMultipart) {
  for (const BadAudio& c : BadAudioCases()) {
    SCOPED_TRACE(c.name);
    const std::string session = "bad-rest-" + c.name;
    const json body = {{"session_id", session},
                       {"timestamp", 10.0},
                       {"replay", true},
                       {"audio", text::Base64Encode(c.bytes)},
                       {"grid", text::Base64Encode(SyntheticGridJpeg(Mode::kLevelGround))}};
    auto r = http_->Post("/v1/predict", body.dump(), "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, c.http) << r->body;
    EXPECT_NE(r->body.find(c.message), std::string::npos) << r->body;
    httplib::MultipartFormDataItems form = {
        {"session_id", session + "-form", "", ""},
        {"timestamp", "10", "", ""},
        {"grid", SyntheticGridJpeg(Mode::kLevelGround), "g.jpg", "image/jpeg"},
        {"audio", c.bytes, "cmd.wav", "audio/wav"}};
    auto f = http_->Post("/v1/predict", form);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->status, c.http) << f->body;
    EXPECT_NE(f->body.find(c.message), std::string::npos) << f->body;
    ExpectNoMemory(session);
    ExpectNoMemory(session + "-form");
  }
  // Neither text nor audio, and an empty audio part.
  auto none = http_->Post(
      "/v1/predict",
      json{{"session_id", "none"}, {"grid", text::Base64Encode(SyntheticGridJpeg(Mode::kLevelGround))}}
          .dump(),
      "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 400);
  EXPECT_NE(none->body.find("as audio ('audio')"), std::string::npos) << none->body;
  auto bad64 =
      http_->Post("/v1/predict", json{{"session_id", "b64"}, {"audio", "***"}}.dump(), "application/json");
  ASSERT_TRUE(bad64);
  EXPECT_EQ(bad64->status, 400);
  EXPECT_NE(bad64->body.find("audio"), std::string::npos) << bad64->body;
  auto h = http_->Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
}

TEST_F(SpeechServiceTest, AudioBecomesTheCommandAndTheTranscriptIsReportedAndRemembered) {
  LOCOMEM_REQUIRE_INSTALLED(synth::SpeechToolsAvailable(),
                            "flite or sox is not installed: no speech to send");
  auto stub = server_->Stub();
  auto req = MakeRequest("heard-grpc", 10.0, "", Mode::kVerticalLadderDown);
  req.set_audio(Rendered("I'm climbing down the vertical ladder."));
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(60));
  v1::PredictResult out;
  const grpc::Status s = stub->Predict(&ctx, req, &out);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(out.transcript().text(), "i'm climbing down the vertical ladder");
  EXPECT_TRUE(out.transcript().used_as_command());
  EXPECT_EQ(out.transcript().recognizer(), "pocketsphinx");
  EXPECT_GT(out.transcript().confidence(), 0.3);
  EXPECT_NE(out.perception().chain_of_thought().find("heard 'i'm climbing down the vertical ladder' ("),
            std::string::npos)
      << out.perception().chain_of_thought();
  bool asr_timed = false;
  for (const auto& t : out.timings()) asr_timed = asr_timed || t.stage() == "asr";
  EXPECT_TRUE(asr_timed);
  // STM keeps the transcript as the event's command.
  grpc::ClientContext sctx;
  v1::GetSessionRequest sreq;
  sreq.set_session_id("heard-grpc");
  v1::GetSessionResponse session;
  ASSERT_TRUE(stub->GetSession(&sctx, sreq, &session).ok());
  ASSERT_EQ(session.entries_size(), 1);
  EXPECT_EQ(session.entries(0).command(), "i'm climbing down the vertical ladder");

  // REST multipart with text too: the text wins, the transcript is beside it.
  httplib::MultipartFormDataItems form = {
      {"session_id", "heard-rest", "", ""},
      {"timestamp", "10", "", ""},
      {"replay", "true", "", ""},
      {"command", "I'm walking forward", "", ""},
      {"grid", SyntheticGridJpeg(Mode::kLevelGround), "g.jpg", "image/jpeg"},
      {"audio",
       speech::EncodeWav(speech::DecodeAudio(Rendered("Going up the stairs.")).value().samples, 16000),
       "cmd.wav", "audio/wav"}};
  auto r = http_->Post("/v1/predict", form);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json b = json::parse(r->body);
  EXPECT_EQ(b["transcript"]["text"], "going up the stairs");
  EXPECT_EQ(b["transcript"].value("usedAsCommand", false), false);
  EXPECT_NE(b["perception"]["chainOfThought"].get<std::string>().find("the command sent as text was used"),
            std::string::npos);
  // Ogg/Opus as wearables stream it, in JSON base64.
  const auto pcm = speech::DecodeAudio(Rendered("I'm sitting down.")).value().samples;
  const json body = {{"session_id", "heard-opus"},
                     {"timestamp", 10.0},
                     {"audio", text::Base64Encode(EncodeOggOpus(pcm, 16000, 1))},
                     {"grid", text::Base64Encode(SyntheticGridJpeg(Mode::kSittingDown))}};
  auto o = http_->Post("/v1/predict", body.dump(), "application/json");
  ASSERT_TRUE(o);
  ASSERT_EQ(o->status, 200) << o->body;
  EXPECT_EQ(json::parse(o->body)["transcript"]["text"], "i'm sitting down");
  // The metrics count the utterances.
  auto m = http_->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(m->body.find("locomem_asr_duration_seconds_count{recognizer=\"pocketsphinx\"}"),
            std::string::npos);
  EXPECT_NE(m->body.find("locomem_asr_confidence_bucket"), std::string::npos);
  EXPECT_NE(m->body.find("locomem_asr_requests_total{outcome=\"ok\"}"), std::string::npos);
}

}  // namespace
}  // namespace locomem::testing
