// What a spoken command was heard as, and the interface every recogniser
// (the embedded PocketSphinx, an OpenAI-compatible transcription server, a
// fallback pair of both) implements.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/agent/speech/audio.h"
#include "locomem/status.h"

namespace locomem::agent::speech {

struct Transcript {
  std::string text;         ///< the words heard, lower case, single spaces
  double confidence = 0.0;  ///< in [0,1]: how sure the recogniser is of `text`
  std::string recognizer;   ///< who answered: "pocketsphinx", "openai"
  double audio_seconds = 0.0;
  double decode_ms = 0.0;  ///< recognition time, wall clock (a wait for a free decoder excluded)
  /// Set when a fallback recogniser answered: why the first one did not.
  std::string fallback_reason;
};

struct RecognizeOptions {
  std::optional<std::chrono::steady_clock::time_point> deadline;
};

class SpeechRecognizer {
 public:
  virtual ~SpeechRecognizer() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Recognises one decoded utterance (DecodeAudio). INVALID_ARGUMENT when no
  /// word was heard; a remote recogniser's transport errors as the LLM
  /// client's (UNAVAILABLE, DEADLINE_EXCEEDED, ...). Thread-safe.
  virtual Result<Transcript> Transcribe(const Audio& audio, const RecognizeOptions& options) = 0;
};

}  // namespace locomem::agent::speech
