// The `openai` recogniser: any OpenAI-compatible transcription server
// (POST {base_url}/audio/transcriptions, multipart/form-data, as served by
// OpenAI, whisper.cpp's server, faster-whisper servers, LocalAI and vLLM),
// with the LLM client's retries and deadlines (agent/src/http_client.h). The
// embedded recogniser may stand behind it (fallback_recognizer.h).
//
// The utterance is sent as the 16 kHz mono WAV it was decoded to, with
// response_format=verbose_json. Confidence: exp(mean segment avg_logprob) x
// (1 - mean no_speech_prob) when the server returns segments, else
// `default_confidence` (a plain {"text"} reply says nothing about it).
// The API key and the audio are never logged. Thread-safe.
#pragma once

#include <memory>

#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/agent/speech/transcription_config.h"
#include "locomem/status.h"

namespace locomem::agent::speech {

/// Errors as the LLM client's: UNAVAILABLE (unreachable, or 429/5xx after the
/// retries, or a reply that is not a transcription), DEADLINE_EXCEEDED,
/// UNAUTHENTICATED / PERMISSION_DENIED (401/403), INVALID_ARGUMENT (400/422,
/// or no words heard), FAILED_PRECONDITION (404 and other 4xx).
Result<std::shared_ptr<SpeechRecognizer>> MakeOpenAiTranscriber(const TranscriptionConfig& cfg);

}  // namespace locomem::agent::speech
