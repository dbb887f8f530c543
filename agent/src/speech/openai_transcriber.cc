// The OpenAI-compatible transcription client and the fallback pair.
#include "locomem/agent/speech/openai_transcriber.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>

#include "../http_client.h"
#include "locomem/agent/speech/word_errors.h"

namespace locomem::agent::speech {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string Boundary() {
  std::random_device rd;
  char buf[48];
  std::snprintf(buf, sizeof buf, "locomem-%08x%08x", rd(), rd());
  return buf;
}

void AddField(std::string& body, const std::string& boundary, const std::string& name,
              const std::string& value) {
  body +=
      "--" + boundary + "\r\nContent-Disposition: form-data; name=\"" + name + "\"\r\n\r\n" + value + "\r\n";
}

/// exp(mean avg_logprob) x (1 - mean no_speech_prob) over the segments.
std::optional<double> SegmentConfidence(const json& reply) {
  const auto segs = reply.find("segments");
  if (segs == reply.end() || !segs->is_array() || segs->empty()) return std::nullopt;
  double logprob = 0, no_speech = 0;
  int n = 0;
  for (const json& s : *segs) {
    if (!s.is_object() || !s.contains("avg_logprob") || !s["avg_logprob"].is_number()) continue;
    logprob += s["avg_logprob"].get<double>();
    no_speech += s.value("no_speech_prob", 0.0);
    ++n;
  }
  if (n == 0) return std::nullopt;
  const double c = std::exp(logprob / n) * (1.0 - no_speech / n);
  return std::isfinite(c) ? std::clamp(c, 0.0, 1.0) : 0.0;
}

class OpenAiTranscriber final : public SpeechRecognizer {
 public:
  explicit OpenAiTranscriber(TranscriptionConfig cfg) : cfg_(std::move(cfg)) {}

  [[nodiscard]] std::string_view name() const override { return "openai"; }

  Result<Transcript> Transcribe(const Audio& audio, const RecognizeOptions& options) override {
    const auto start = Clock::now();
    const std::string boundary = Boundary();
    std::string body;
    AddField(body, boundary, "model", cfg_.model);
    AddField(body, boundary, "response_format", "verbose_json");
    AddField(body, boundary, "temperature", "0");
    if (!cfg_.language.empty()) AddField(body, boundary, "language", cfg_.language);
    body += "--" + boundary +
            "\r\nContent-Disposition: form-data; name=\"file\"; filename=\"command.wav\"\r\n"
            "Content-Type: audio/wav\r\n\r\n";
    body += EncodeWav(audio.samples, audio.sample_rate);
    body += "\r\n--" + boundary + "--\r\n";

    http::Request req;
    req.url = http::JoinUrl(cfg_.base_url, "audio/transcriptions");
    req.headers = {"Content-Type: multipart/form-data; boundary=" + boundary, "Accept: application/json"};
    if (!cfg_.api_key.empty()) req.headers.push_back("Authorization: Bearer " + cfg_.api_key);
    req.body = std::move(body);
    req.timeout = cfg_.timeout;
    req.connect_timeout = cfg_.connect_timeout;
    req.max_response_bytes = 1u << 20;
    http::RetryPolicy policy;
    policy.max_attempts = cfg_.max_attempts;
    policy.initial_backoff = cfg_.initial_backoff;
    policy.max_backoff = cfg_.max_backoff;
    policy.max_retry_after = cfg_.max_retry_after;
    const http::RetryOutcome out = http::PostWithRetry(std::move(req), policy, options.deadline);
    LOCOMEM_RETURN_IF_ERROR(http::UpstreamStatus(out, {"transcription call", "transcription server"}));
    const http::Response& resp = *out.last;
    const json j = json::parse(resp.body, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("text") || !j["text"].is_string())
      return Unavailable("transcription server reply has no \"text\": " + http::Snippet(resp.body));
    Transcript t;
    t.recognizer = "openai";
    t.text = NormalizeSpeechText(j["text"].get<std::string>());
    if (t.text.empty()) return InvalidArgument("audio: no words were recognised by the transcription server");
    t.confidence = SegmentConfidence(j).value_or(cfg_.default_confidence);
    t.audio_seconds = audio.seconds();
    t.decode_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return t;
  }

 private:
  const TranscriptionConfig cfg_;
};

}  // namespace

Status ValidateTranscriptionConfig(const TranscriptionConfig& cfg) {
  if (cfg.base_url.rfind("http://", 0) != 0 && cfg.base_url.rfind("https://", 0) != 0)
    return InvalidArgument("speech.openai.base_url must start with http:// or https://");
  if (cfg.model.empty()) return InvalidArgument("speech.openai.model is empty");
  if (cfg.timeout.count() < 1) return InvalidArgument("speech.openai.timeout_ms must be positive");
  if (cfg.max_attempts < 1 || cfg.max_attempts > 10)
    return InvalidArgument("speech.openai.max_attempts must be in [1, 10]");
  if (!(cfg.default_confidence >= 0 && cfg.default_confidence <= 1))
    return InvalidArgument("speech.openai.default_confidence must be in [0, 1]");
  return Status::Ok();
}

Result<std::shared_ptr<SpeechRecognizer>> MakeOpenAiTranscriber(const TranscriptionConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(ValidateTranscriptionConfig(cfg));
  return std::shared_ptr<SpeechRecognizer>(std::make_shared<OpenAiTranscriber>(cfg));
}

}  // namespace locomem::agent::speech
