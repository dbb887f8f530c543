#include "locomem/prediction/speech_metrics.h"

#include <string>

#include "locomem/service/metrics.h"

namespace locomem::prediction {

SpeechMetrics::SpeechMetrics(prometheus::Registry& registry) : fallbacks_(registry, FallbackMetrics::Asr()) {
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

}  // namespace locomem::prediction
