// The `openai` recogniser: any OpenAI-compatible transcription server
// (POST {base_url}/audio/transcriptions, multipart/form-data, as served by
// OpenAI, whisper.cpp's server, faster-whisper servers, LocalAI and vLLM),
// with the LLM client's retries and deadlines (agent/src/http_client.h), and
// a FallbackRecognizer that puts the embedded recogniser behind it with the
// LLM fallback's circuit breaker.
//
// The utterance is sent as the 16 kHz mono WAV it was decoded to, with
// response_format=verbose_json. Confidence: exp(mean segment avg_logprob) x
// (1 - mean no_speech_prob) when the server returns segments, else
// `default_confidence` (a plain {"text"} reply says nothing about it).
// The API key and the audio are never logged. Thread-safe.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "locomem/agent/fallback_backend.h"
#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/status.h"

namespace locomem::agent::speech {

struct TranscriptionConfig {
  std::string base_url = "https://api.openai.com/v1";  ///< env LOCOMEM_ASR_BASE_URL
  std::string model = "whisper-1";                     ///< env LOCOMEM_ASR_MODEL
  std::string api_key;  ///< env LOCOMEM_ASR_API_KEY, else OPENAI_API_KEY; may stay empty for local servers
  std::string language = "en";              ///< ISO-639-1 hint; empty = let the server detect it
  std::chrono::milliseconds timeout{5000};  ///< per attempt; also capped by the request deadline
  std::chrono::milliseconds connect_timeout{1000};
  int max_attempts = 2;  ///< total attempts (429/5xx/connection errors)
  std::chrono::milliseconds initial_backoff{200};
  std::chrono::milliseconds max_backoff{2000};
  std::chrono::milliseconds max_retry_after{5000};  ///< longer Retry-After: give up at once
  double default_confidence = 0.8;
};

/// INVALID_ARGUMENT naming the setting (speech.openai.*).
Status ValidateTranscriptionConfig(const TranscriptionConfig& cfg);

/// Errors as the LLM client's: UNAVAILABLE (unreachable, or 429/5xx after the
/// retries, or a reply that is not a transcription), DEADLINE_EXCEEDED,
/// UNAUTHENTICATED / PERMISSION_DENIED (401/403), INVALID_ARGUMENT (400/422,
/// or no words heard), FAILED_PRECONDITION (404 and other 4xx).
Result<std::shared_ptr<SpeechRecognizer>> MakeOpenAiTranscriber(const TranscriptionConfig& cfg);

/// `primary` first; when it fails (any error but INVALID_ARGUMENT, which is
/// about the audio and would fail the fallback too), is skipped by the open
/// circuit breaker, or the deadline leaves at most `reserve`, `fallback`
/// answers with Transcript::fallback_reason set. `observer` (borrowed, may be
/// null) receives the fallbacks by reason and the breaker's states; `cfg`
/// uses the circuit_failures, circuit_open and reserve fields.
std::shared_ptr<SpeechRecognizer> MakeFallbackRecognizer(std::shared_ptr<SpeechRecognizer> primary,
                                                         std::shared_ptr<SpeechRecognizer> fallback,
                                                         const FallbackConfig& cfg,
                                                         FallbackObserver* observer);

}  // namespace locomem::agent::speech
