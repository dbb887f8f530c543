// Human-readable notes of the cascade: why the LLM was asked, and what a
// revision changed and why. Internal to agent/src/cascade; pure functions.
#pragma once

#include <optional>
#include <string>

#include "locomem/agent/cascade/cascade_coordinator.h"

namespace locomem::agent::cascade {

/// Why the policy asked the LLM for this provisional answer, e.g.
/// "clarity 0.41 <= threshold 0.37".
std::string AskReason(LlmPolicy policy, const PredictionResult& provisional);

/// The note of a revision: the LLM's change (or confirmation) and its reason,
/// the guard's intervention, and which record memory keeps; or why no LLM
/// answer came.
std::string RevisionNote(const Revision& r, const PredictionResult& provisional,
                         const std::string& ask_reason, CommitPolicy commit);

}  // namespace locomem::agent::cascade
