// FallbackRecognizer: a primary recogniser (the `openai` transcriber) with the
// embedded one behind it, under the circuit breaker and deadline reserve of
// the perception fallback (fallback_config.h).
#pragma once

#include <memory>

#include "locomem/agent/fallback_config.h"
#include "locomem/agent/speech/speech_recognizer.h"

namespace locomem::agent::speech {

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
