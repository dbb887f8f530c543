// The `openai` recogniser's settings (`agent.speech.openai`), beside
// openai_transcriber.h so that the config reader needs the settings only.
#pragma once

#include <chrono>
#include <string>

#include "locomem/status.h"

namespace locomem::agent::speech {

/// A transcription server (OpenAI-compatible POST /audio/transcriptions).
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

}  // namespace locomem::agent::speech
