// Prometheus metrics of a primary/fallback pair with a circuit breaker (the
// LLM backend's, agent/fallback_backend.h, and the remote recogniser's),
// registered on the service's registry and fed by the FallbackObserver hooks:
//   locomem_<subsystem>_fallbacks_total{primary, fallback, reason}  fallback
//       answers; reason is a bounded label (a status code name,
//       circuit_open, circuit_half_open, deadline)
//   locomem_<subsystem>_circuit_state{primary}  0 closed, 1 open, 2 half-open
// Thread safety: the hooks may be called concurrently (prometheus-cpp
// families and metrics are internally synchronised).
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/registry.h>

#include <string>

#include "locomem/agent/fallback_backend.h"

namespace locomem::prediction {

class FallbackMetrics final : public agent::FallbackObserver {
 public:
  struct Names {
    std::string subsystem;       ///< "llm" -> locomem_llm_fallbacks_total, locomem_llm_circuit_state
    std::string fallbacks_help;  ///< what the fallback answered
    std::string circuit_help;    ///< whose breaker the gauge shows
    /// A primary whose gauge exists (closed) before its first transition; empty: none.
    std::string primary_at_start;
  };
  /// The LLM backend's: locomem_llm_*, primary "openai" shown closed at start.
  static Names Llm();
  /// The remote recogniser's: locomem_asr_*.
  static Names Asr();

  FallbackMetrics(prometheus::Registry& registry, const Names& names);
  void OnFallback(std::string_view primary, std::string_view fallback, std::string_view reason) override;
  void OnBreakerState(std::string_view primary, agent::BreakerState state) override;

 private:
  prometheus::Family<prometheus::Counter>* fallbacks_;
  prometheus::Family<prometheus::Gauge>* circuit_state_;
};

}  // namespace locomem::prediction
