// What a heard command does to a perception: the pipeline's part of hearing.
// It needs no recogniser (hearing.h recognises the audio), so the pipeline
// uses it without the speech recognisers' libraries.
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>

#include "locomem/agent/event.h"
#include "locomem/types.h"

namespace locomem::agent::speech {

/// "heard 'i'm climbing down the ladder' (0.62)" (with the recogniser's name
/// and, when text won, that the text was used).
std::string DescribeHearing(const HeardCommand& heard);

/// Adds the hearing to the chain of thought and the summary, and raises the
/// vagueness (HeardVagueness). Nothing when `heard` is empty. Idempotent.
void ApplyHearing(Perception& perception, const std::optional<HeardCommand>& heard);

}  // namespace locomem::agent::speech
