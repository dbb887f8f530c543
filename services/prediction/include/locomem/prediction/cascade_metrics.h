// Prometheus metrics of the cascade backend (docs/CASCADE.md), registered on
// the service's registry and fed by the coordinator's observer hooks:
// provisional and revision latency, agreement between the local and the LLM
// answer, revisions that changed the mode, skips by reason, tokens, and the
// LLM queue. Label values are bounded sets (skip reasons, true/false).
//
// Thread safety: the hooks may be called concurrently (prometheus-cpp
// metrics are atomic).
#pragma once

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <array>

#include "locomem/agent/cascade/cascade_coordinator.h"

namespace locomem::prediction {

class CascadeMetrics final : public agent::cascade::CascadeObserver {
 public:
  explicit CascadeMetrics(prometheus::Registry& registry);

  void OnProvisional(const agent::cascade::ProvisionalAnswer& answer) override;
  void OnRevision(const agent::cascade::Revision& revision) override;
  void OnSkip(agent::cascade::SkipReason reason) override;
  void OnTokens(std::int64_t tokens) override;
  void OnQueue(int queued, int running) override;

 private:
  prometheus::Histogram* provisional_latency_;
  prometheus::Counter* provisional_over_deadline_;
  prometheus::Histogram* revision_latency_;
  prometheus::Counter* revisions_agreed_;
  prometheus::Counter* revisions_disagreed_;
  prometheus::Counter* mode_changes_;
  prometheus::Counter* revisions_late_;
  std::array<prometheus::Counter*, agent::cascade::kSkipReasonCount> skips_{};
  prometheus::Counter* tokens_;
  prometheus::Gauge* queued_;
  prometheus::Gauge* running_;
};

}  // namespace locomem::prediction
