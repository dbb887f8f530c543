#include "locomem/prediction/cascade_metrics.h"

#include <string>

#include "locomem/service/metrics.h"

namespace locomem::prediction {

CascadeMetrics::CascadeMetrics(prometheus::Registry& registry) {
  const auto buckets = service::LatencyBuckets();
  provisional_latency_ = &prometheus::BuildHistogram()
                              .Name("locomem_cascade_provisional_duration_seconds")
                              .Help("Time to the cascade's provisional (local) answer")
                              .Register(registry)
                              .Add({}, buckets);
  provisional_over_deadline_ = &prometheus::BuildCounter()
                                    .Name("locomem_cascade_provisional_over_deadline_total")
                                    .Help("Provisional answers slower than the local deadline")
                                    .Register(registry)
                                    .Add({});
  revision_latency_ =
      &prometheus::BuildHistogram()
           .Name("locomem_cascade_revision_duration_seconds")
           .Help("Time from the provisional answer to the LLM's revision")
           .Register(registry)
           .Add({}, prometheus::Histogram::BucketBoundaries{0.1, 0.25, 0.5, 1, 2, 4, 8, 16, 32, 64});
  auto& revisions = prometheus::BuildCounter()
                        .Name("locomem_cascade_revisions_total")
                        .Help("LLM revisions by whether the LLM agreed with the local model")
                        .Register(registry);
  revisions_agreed_ = &revisions.Add({{"agreed", "true"}});
  revisions_disagreed_ = &revisions.Add({{"agreed", "false"}});
  mode_changes_ = &prometheus::BuildCounter()
                       .Name("locomem_cascade_mode_changes_total")
                       .Help("LLM revisions whose final mode differs from the provisional one")
                       .Register(registry)
                       .Add({});
  revisions_late_ = &prometheus::BuildCounter()
                         .Name("locomem_cascade_late_revisions_total")
                         .Help("LLM revisions that came too late for memory (it kept the provisional answer)")
                         .Register(registry)
                         .Add({});
  auto& skips = prometheus::BuildCounter()
                    .Name("locomem_cascade_llm_skips_total")
                    .Help("Events that got no LLM revision, by reason")
                    .Register(registry);
  for (int i = 0; i < agent::cascade::kSkipReasonCount; ++i) {
    const auto reason = static_cast<agent::cascade::SkipReason>(i);
    skips_[static_cast<std::size_t>(i)] =
        &skips.Add({{"reason", std::string(agent::cascade::SkipReasonName(reason))}});
  }
  tokens_ = &prometheus::BuildCounter()
                 .Name("locomem_cascade_llm_tokens_total")
                 .Help("LLM tokens spent by the cascade (prompt + completion)")
                 .Register(registry)
                 .Add({});
  queued_ = &prometheus::BuildGauge()
                 .Name("locomem_cascade_llm_queue_depth")
                 .Help("LLM jobs waiting")
                 .Register(registry)
                 .Add({});
  running_ = &prometheus::BuildGauge()
                  .Name("locomem_cascade_llm_running")
                  .Help("LLM calls in flight")
                  .Register(registry)
                  .Add({});
}

void CascadeMetrics::OnProvisional(const agent::cascade::ProvisionalAnswer& a) {
  provisional_latency_->Observe(a.latency_ms / 1000.0);
  if (!a.within_deadline) provisional_over_deadline_->Increment();
}

void CascadeMetrics::OnRevision(const agent::cascade::Revision& r) {
  if (!r.from_llm) return;  // counted as a skip
  revision_latency_->Observe(r.latency_ms / 1000.0);
  (r.agreed ? revisions_agreed_ : revisions_disagreed_)->Increment();
  if (r.mode_changed) mode_changes_->Increment();
  if (!r.remembered) revisions_late_->Increment();
}

void CascadeMetrics::OnSkip(agent::cascade::SkipReason reason) {
  skips_[static_cast<std::size_t>(reason)]->Increment();
}

void CascadeMetrics::OnTokens(std::int64_t tokens) {
  tokens_->Increment(static_cast<double>(tokens));
}

void CascadeMetrics::OnQueue(int queued, int running) {
  queued_->Set(queued);
  running_->Set(running);
}

}  // namespace locomem::prediction
