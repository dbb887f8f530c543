// Configuration of spoken commands (the `speech:` mapping of the agent
// config, docs/SPEECH.md) and the factory of the configured recogniser.
#pragma once

#include <memory>
#include <string>

#include "locomem/agent/speech/audio.h"
#include "locomem/agent/speech/pocketsphinx_recognizer.h"
#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/status.h"

namespace locomem::agent::speech {

struct SpeechConfig {
  /// "pocketsphinx" (embedded, offline) or "none" (audio requests are
  /// refused with FAILED_PRECONDITION).
  std::string recognizer = "pocketsphinx";
  PocketSphinxConfig pocketsphinx;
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
Result<std::shared_ptr<SpeechRecognizer>> MakeSpeechRecognizer(const SpeechConfig& cfg);

}  // namespace locomem::agent::speech
