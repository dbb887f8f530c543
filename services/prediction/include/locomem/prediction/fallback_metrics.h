// Prometheus metrics of the LLM fallback (agent/fallback_backend.h),
// registered on the service's registry and fed by the FallbackBackend's
// observer hooks:
//   locomem_llm_fallbacks_total{primary, fallback, reason}  fallback answers;
//       reason is a bounded label (a status code name, circuit_open,
//       circuit_half_open, deadline)
//   locomem_llm_circuit_state{primary}  0 closed, 1 open, 2 half-open
// Thread safety: the hooks may be called concurrently (prometheus-cpp
// families and metrics are internally synchronised).
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/registry.h>

#include "locomem/agent/fallback_backend.h"

namespace locomem::prediction {

class FallbackMetrics final : public agent::FallbackObserver {
 public:
  explicit FallbackMetrics(prometheus::Registry& registry);

  void OnFallback(std::string_view primary, std::string_view fallback, std::string_view reason) override;
  void OnBreakerState(std::string_view primary, agent::BreakerState state) override;

 private:
  prometheus::Family<prometheus::Counter>* fallbacks_;
  prometheus::Family<prometheus::Gauge>* circuit_state_;
};

}  // namespace locomem::prediction
