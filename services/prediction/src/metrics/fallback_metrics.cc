#include "locomem/prediction/fallback_metrics.h"

namespace locomem::prediction {

FallbackMetrics::Names FallbackMetrics::Llm() {
  return {"llm", "Perception calls answered by the fallback backend, by the primary's failure reason",
          "Circuit breaker of the primary (LLM) backend: 0 closed, 1 open, 2 half-open", "openai"};
}

FallbackMetrics::Names FallbackMetrics::Asr() {
  return {"asr", "Utterances answered by the fallback recogniser, by the primary's failure reason",
          "Circuit breaker of the remote recogniser: 0 closed, 1 open, 2 half-open", ""};
}

FallbackMetrics::FallbackMetrics(prometheus::Registry& registry, const Names& names) {
  fallbacks_ = &prometheus::BuildCounter()
                    .Name("locomem_" + names.subsystem + "_fallbacks_total")
                    .Help(names.fallbacks_help)
                    .Register(registry);
  circuit_state_ = &prometheus::BuildGauge()
                        .Name("locomem_" + names.subsystem + "_circuit_state")
                        .Help(names.circuit_help)
                        .Register(registry);
  if (!names.primary_at_start.empty()) circuit_state_->Add({{"primary", names.primary_at_start}}).Set(0);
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
