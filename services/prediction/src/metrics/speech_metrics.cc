#include "locomem/prediction/speech_metrics.h"

#include <string>

#include "locomem/service/metrics.h"

namespace locomem::prediction {

SpeechMetrics::SpeechMetrics(prometheus::Registry& registry) {
  duration_ = &prometheus::BuildHistogram()
                   .Name("locomem_asr_duration_seconds")
                   .Help("Audio decoding and speech recognition per utterance, by recogniser")
                   .Register(registry);
  confidence_ = &prometheus::BuildHistogram()
                     .Name("locomem_asr_confidence")
                     .Help("Recogniser confidence per heard utterance, by recogniser")
                     .Register(registry);
  requests_ = &prometheus::BuildCounter()
                   .Name("locomem_asr_requests_total")
                   .Help("Utterances received, by outcome (ok, invalid_audio, failed)")
                   .Register(registry);
  fallbacks_ = &prometheus::BuildCounter()
                    .Name("locomem_asr_fallbacks_total")
                    .Help("Utterances answered by the fallback recogniser, by the primary's failure reason")
                    .Register(registry);
  circuit_state_ = &prometheus::BuildGauge()
                        .Name("locomem_asr_circuit_state")
                        .Help("Circuit breaker of the remote recogniser: 0 closed, 1 open, 2 half-open")
                        .Register(registry);
}

void SpeechMetrics::Observe(const Status& outcome, const std::optional<agent::HeardCommand>& heard,
                            double seconds) {
  const char* label =
      outcome.ok() ? "ok"
      : outcome.code() == StatusCode::kInvalidArgument || outcome.reason() == StatusReason::kPayloadTooLarge
          ? "invalid_audio"
          : "failed";
  requests_->Add({{"outcome", label}}).Increment();
  if (!outcome.ok() || !heard) return;
  const std::string who = heard->recognizer;
  duration_->Add({{"recognizer", who}}, service::LatencyBuckets()).Observe(seconds);
  static const prometheus::Histogram::BucketBoundaries kConfidence = {0.1, 0.2, 0.3, 0.4, 0.5,
                                                                      0.6, 0.7, 0.8, 0.9, 0.95};
  confidence_->Add({{"recognizer", who}}, kConfidence).Observe(heard->confidence);
}

void SpeechMetrics::OnFallback(std::string_view primary, std::string_view fallback, std::string_view reason) {
  fallbacks_
      ->Add({{"primary", std::string(primary)},
             {"fallback", std::string(fallback)},
             {"reason", std::string(reason)}})
      .Increment();
}

void SpeechMetrics::OnBreakerState(std::string_view primary, agent::BreakerState state) {
  double v = 0;
  if (state == agent::BreakerState::kOpen) v = 1;
  if (state == agent::BreakerState::kHalfOpen) v = 2;
  circuit_state_->Add({{"primary", std::string(primary)}}).Set(v);
}

}  // namespace locomem::prediction
