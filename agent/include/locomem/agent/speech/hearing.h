// An event's audio turned into its command, and what the rest of the
// pipeline does with how well it was heard.
//
// Hear: decodes the utterance (DecodeAudio), recognises it, and records the
// transcript in Event::heard. The transcript becomes the command when the
// event has none; when the caller sent the command as text too, the text
// wins and the transcript is only reported.
// ApplyHearing (heard_perception.h): a heard command's perception says what
// was heard and how sure the recogniser was (chain of thought and summary, so
// STM and LTM keep the transcript), and its vagueness is raised to HeardVagueness.
// Pure functions apart from the recogniser call; thread-safe.
#pragma once

#include <optional>
#include <string_view>

#include "locomem/agent/event.h"
#include "locomem/agent/speech/audio.h"
#include "locomem/agent/speech/heard_perception.h"
#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/status.h"
#include "locomem/types.h"

namespace locomem::agent::speech {

/// Decodes and recognises `audio` into `event.heard` (and `event.command`
/// when empty). Errors: those of DecodeAudio and the recogniser.
Status Hear(Event& event, std::string_view audio, SpeechRecognizer& recognizer, const AudioLimits& limits,
            const RecognizeOptions& options);

}  // namespace locomem::agent::speech
