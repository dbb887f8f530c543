#include "locomem/agent/speech/hearing.h"

#include <algorithm>
#include <chrono>

namespace locomem::agent::speech {

Status Hear(Event& event, std::string_view audio, SpeechRecognizer& recognizer, const AudioLimits& limits,
            const RecognizeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  LOCOMEM_ASSIGN_OR_RETURN(const Audio decoded, DecodeAudio(audio, limits));
  LOCOMEM_ASSIGN_OR_RETURN(const Transcript t, recognizer.Transcribe(decoded, options));
  HeardCommand h;
  h.transcript = t.text;
  h.confidence = std::clamp(t.confidence, 0.0, 1.0);
  h.recognizer = t.recognizer;
  h.audio_seconds = decoded.seconds();
  h.decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  h.fallback_reason = t.fallback_reason;
  h.is_command = event.command.find_first_not_of(" \t\r\n") == std::string::npos;
  if (h.is_command) event.command = t.text;
  event.heard = std::move(h);
  return Status::Ok();
}

}  // namespace locomem::agent::speech
