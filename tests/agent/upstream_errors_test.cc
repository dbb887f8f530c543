// One upstream failure, one code: the LLM backend, the remote text embedder
// and the transcriber map the same OpenAI-compatible failure (an HTTP status,
// a timeout, a refused connection, a malformed 200 reply) to the same Status
// code, through the HTTP client's one mapping (http::UpstreamStatus).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "locomem/agent/embedders.h"
#include "locomem/agent/openai_backend.h"
#include "locomem/agent/speech/openai_transcriber.h"
#include "support/fake_openai_server.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using locomem::testing::FakeOpenAiServer;
using locomem::testing::FakeReply;

constexpr std::chrono::milliseconds kTimeout{400};

struct Failure {
  std::string name;
  std::optional<FakeReply> reply;  // unset: nothing listens (connection refused)
  StatusCode code;
};

std::vector<Failure> Matrix() {
  FakeReply hang = FakeOpenAiServer::Error(200, "late");
  hang.delay = std::chrono::milliseconds(3000);
  return {
      {"400", FakeOpenAiServer::Error(400, "bad request"), StatusCode::kInvalidArgument},
      {"401", FakeOpenAiServer::Error(401, "bad key"), StatusCode::kUnauthenticated},
      {"403", FakeOpenAiServer::Error(403, "forbidden"), StatusCode::kPermissionDenied},
      {"404", FakeOpenAiServer::Error(404, "no such model"), StatusCode::kFailedPrecondition},
      {"408", FakeOpenAiServer::Error(408, "request timeout"), StatusCode::kUnavailable},
      {"422", FakeOpenAiServer::Error(422, "unprocessable"), StatusCode::kInvalidArgument},
      {"429", FakeOpenAiServer::Error(429, "slow down"), StatusCode::kUnavailable},
      {"500", FakeOpenAiServer::Error(500, "oops"), StatusCode::kUnavailable},
      {"503", FakeOpenAiServer::Error(503, "down"), StatusCode::kUnavailable},
      {"timeout", hang, StatusCode::kDeadlineExceeded},
      {"connection refused", std::nullopt, StatusCode::kUnavailable},
      {"malformed body", FakeReply{200, "this is not json", {}, {}, {}}, StatusCode::kUnavailable},
  };
}

speech::Audio Tone() {
  speech::Audio a;
  for (int i = 0; i < 16000; ++i)
    a.samples.push_back(static_cast<std::int16_t>(6000 * std::sin(2 * 3.14159265 * 300 * i / 16000.0)));
  return a;
}

// Each client with one attempt (no retry hides the mapping) and a short timeout.
Status CallLlm(const std::string& base_url) {
  OpenAiConfig c;
  c.base_url = base_url;
  c.model = "gpt-4o-test";
  c.api_key = "sk-test";
  c.timeout = kTimeout;
  c.max_attempts = 1;
  auto backend = MakeOpenAiBackend(c);
  if (!backend.ok()) return backend.status().WithContext("test setup");
  Event e;
  e.session_id = "worker-1";
  e.timestamp = 1;
  e.command = "I'm walking";
  e.frames = testing::SyntheticFrames(1);
  return (*backend)->Perceive(e, {}).status();
}

Status CallEmbedder(const std::string& base_url) {
  OpenAiEmbedderConfig c;
  c.base_url = base_url;
  c.api_key = "sk-test";
  c.dim = 16;
  c.timeout = kTimeout;
  c.max_attempts = 1;
  return OpenAiTextEmbedder(c).Embed("I'm walking").status();
}

Status CallTranscriber(const std::string& base_url) {
  speech::TranscriptionConfig c;
  c.base_url = base_url;
  c.api_key = "sk-test";
  c.model = "whisper-small";
  c.timeout = kTimeout;
  c.max_attempts = 1;
  auto asr = speech::MakeOpenAiTranscriber(c);
  if (!asr.ok()) return asr.status().WithContext("test setup");
  return (*asr)->Transcribe(Tone(), {}).status();
}

TEST(UpstreamErrors, LlmEmbedderAndTranscriberMapEveryFailureToTheSameCode) {
  const std::map<std::string, std::function<Status(const std::string&)>> clients = {
      {"llm", CallLlm}, {"embedder", CallEmbedder}, {"transcriber", CallTranscriber}};
  for (const Failure& f : Matrix()) {
    FakeOpenAiServer server;
    std::string base_url = server.base_url();
    if (f.reply) {
      for (const char* path : {locomem::testing::kChatPath, locomem::testing::kEmbeddingsPath,
                               locomem::testing::kTranscriptionsPath})
        server.SetDefault(*f.reply, path);
    } else {
      base_url = "http://127.0.0.1:" + std::to_string(locomem::testing::ClosedLoopbackPort()) + "/v1";
    }
    for (const auto& [client, call] : clients) {
      const Status s = call(base_url);
      EXPECT_EQ(s.code(), f.code) << f.name << " via " << client << ": " << s.ToString();
      EXPECT_FALSE(s.message().empty()) << f.name << " via " << client;
    }
  }
}

}  // namespace
}  // namespace locomem::agent
