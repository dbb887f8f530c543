// Configuration of spoken commands (the `speech:` mapping of the agent
// config, docs/SPEECH.md) and the factory of the configured recogniser.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/agent/fallback_config.h"
#include "locomem/agent/speech/audio.h"
#include "locomem/agent/speech/pocketsphinx_config.h"
#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/agent/speech/transcription_config.h"
#include "locomem/status.h"

namespace locomem::agent::speech {

/// Which recogniser hears spoken commands (`speech.recognizer`).
enum class RecognizerKind {
  kPocketSphinx,  ///< "pocketsphinx": embedded, offline
  kOpenAi,        ///< "openai": a transcription server, PocketSphinx its fallback when fallback.enabled
  kNone,          ///< "none": audio requests are refused with FAILED_PRECONDITION
};

/// Every recogniser kind by its one spelling, in enum order: the table the
/// config reader (`speech.recognizer`) reads.
const std::vector<std::pair<std::string, RecognizerKind>>& RecognizerKindNames();
/// The config spelling of a kind ("pocketsphinx", "openai", "none").
std::string_view RecognizerKindName(RecognizerKind kind);

struct SpeechConfig {
  RecognizerKind recognizer = RecognizerKind::kPocketSphinx;
  PocketSphinxConfig pocketsphinx;
  TranscriptionConfig openai;
  /// The `openai` recogniser's fallback to PocketSphinx: enabled, circuit
  /// breaker (circuit_failures, circuit_open) and the time kept for the
  /// fallback before the deadline (reserve; default 300 ms).
  FallbackConfig fallback = DefaultFallback();
  static FallbackConfig DefaultFallback() {
    FallbackConfig f;
    f.reserve = std::chrono::milliseconds(300);
    return f;
  }
  AudioLimits limits;
  /// Load the models when the recogniser is made (a service's start) rather
  /// than on the first utterance; either way they are loaded once.
  bool preload = false;
};

/// INVALID_ARGUMENT naming the setting that is out of range.
Status ValidateSpeechConfig(const SpeechConfig& cfg);

/// The configured recogniser; null for "none". Loads the models now with
/// `preload`, else on the first utterance (a failure to load is then that
/// and every later call's error). Keep and share the result.
/// `observer` (borrowed, may be null) receives the openai recogniser's fallbacks.
Result<std::shared_ptr<SpeechRecognizer>> MakeSpeechRecognizer(const SpeechConfig& cfg,
                                                               FallbackObserver* observer = nullptr);

}  // namespace locomem::agent::speech
