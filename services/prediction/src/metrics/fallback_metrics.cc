#include "locomem/prediction/fallback_metrics.h"

#include <string>

namespace locomem::prediction {

FallbackMetrics::FallbackMetrics(prometheus::Registry& registry) {
  fallbacks_ =
      &prometheus::BuildCounter()
           .Name("locomem_llm_fallbacks_total")
           .Help("Perception calls answered by the fallback backend, by the primary's failure reason")
           .Register(registry);
  circuit_state_ = &prometheus::BuildGauge()
                        .Name("locomem_llm_circuit_state")
                        .Help("Circuit breaker of the primary (LLM) backend: 0 closed, 1 open, 2 half-open")
                        .Register(registry);
  // The gauge exists (closed) before the first transition.
  circuit_state_->Add({{"primary", "openai"}}).Set(0);
}

void FallbackMetrics::OnFallback(std::string_view primary, std::string_view fallback,
                                 std::string_view reason) {
  fallbacks_
      ->Add({{"primary", std::string(primary)},
             {"fallback", std::string(fallback)},
             {"reason", std::string(reason)}})
      .Increment();
}

void FallbackMetrics::OnBreakerState(std::string_view primary, agent::BreakerState state) {
  double v = 0;
  if (state == agent::BreakerState::kOpen) v = 1;
  if (state == agent::BreakerState::kHalfOpen) v = 2;
  circuit_state_->Add({{"primary", std::string(primary)}}).Set(v);
}

}  // namespace locomem::prediction
