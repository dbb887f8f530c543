// Internal: whether a call may go to the primary of a primary/fallback pair
// (the LLM backend, the remote recogniser), shared by FallbackBackend and
// the speech FallbackRecognizer: the primary is skipped when the deadline
// leaves no more than the fallback's reserve, or when the circuit breaker
// refuses it.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "locomem/agent/circuit_breaker.h"
#include "locomem/agent/fallback_backend.h"

namespace locomem::agent {

struct FallbackGate {
  bool skip = false;
  std::string label;  ///< bounded metric label of the skip: "deadline", "circuit_open", "circuit_half_open"
  std::string text;   ///< why, for fallback_reason
  CircuitBreaker::Permit permit;
  /// The deadline the primary must meet (the caller's minus the reserve).
  std::optional<std::chrono::steady_clock::time_point> primary_deadline;
};

/// Takes a breaker permit unless the deadline already rules the primary out.
FallbackGate OpenFallbackGate(CircuitBreaker& breaker, const std::string& primary,
                              std::optional<std::chrono::steady_clock::time_point> deadline,
                              std::chrono::milliseconds reserve);

/// Logs the breaker's transitions and reports them to `observer` (may be null).
void WatchBreaker(CircuitBreaker& breaker, const std::string& primary, FallbackObserver* observer);

}  // namespace locomem::agent
