// The fallback settings (`agent.fallback`, `agent.speech.fallback`) and the
// observer of fallbacks, shared by the perception fallback
// (fallback_backend.h) and the speech recogniser's (speech_config.h), which
// need these and not each other's classes.
#pragma once

#include <chrono>
#include <string_view>

#include "locomem/agent/backend_kind.h"
#include "locomem/agent/circuit_breaker.h"
#include "locomem/status.h"

namespace locomem::agent {

/// The `agent.fallback` section. Applies when the configured backend is
/// `openai`; on by default.
struct FallbackConfig {
  bool enabled = true;
  BackendKind backend = BackendKind::kLocal;  ///< the answering fallback; only kLocal exists
  int circuit_failures = 3;                   ///< consecutive failures that open the breaker; 0 = no breaker
  std::chrono::milliseconds circuit_open{30000};  ///< cool-down before the half-open probe
  /// Time kept before the request deadline for the fallback to answer.
  std::chrono::milliseconds reserve{500};
};

/// INVALID_ARGUMENT naming the key (unknown fallback backend, negative
/// values, circuit_open 0 with a breaker on).
Status ValidateFallbackConfig(const FallbackConfig& cfg);

/// Receives fallback events (e.g. Prometheus counters). Called on the
/// calling thread; must be thread-safe and cheap.
class FallbackObserver {
 public:
  virtual ~FallbackObserver() = default;
  /// The fallback answered. `reason` is a bounded label: a status code name
  /// of the primary's failure ("UNAVAILABLE", "DEADLINE_EXCEEDED",
  /// "INVALID_ARGUMENT", ...), "circuit_open", "circuit_half_open" (a probe
  /// is in flight) or "deadline" (too little time left for the primary).
  virtual void OnFallback(std::string_view primary, std::string_view fallback, std::string_view reason) = 0;
  /// The primary's breaker changed state.
  virtual void OnBreakerState(std::string_view primary, BreakerState state) = 0;
};

}  // namespace locomem::agent
