// Prometheus metrics of spoken commands, on the service's registry:
//   locomem_asr_duration_seconds{recognizer}  audio decoding + recognition
//   locomem_asr_confidence{recognizer}        the recogniser's confidence per utterance
//   locomem_asr_requests_total{outcome}       ok | invalid_audio | failed
//   locomem_asr_fallbacks_total{primary, fallback, reason}  utterances the
//       fallback recogniser answered, by the primary's failure reason (a
//       bounded label: a status code name, circuit_open, deadline)
//   locomem_asr_circuit_state{primary}        0 closed, 1 open, 2 half-open
// Thread safety: every method may be called concurrently.
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <optional>

#include "locomem/agent/event.h"
#include "locomem/prediction/fallback_metrics.h"
#include "locomem/status.h"

namespace locomem::prediction {

class SpeechMetrics final {
 public:
  explicit SpeechMetrics(prometheus::Registry& registry);

  /// One utterance: its outcome, and when heard its recogniser and confidence.
  void Observe(const Status& outcome, const std::optional<agent::HeardCommand>& heard, double seconds);
  /// The fallback and breaker of the remote recogniser (locomem_asr_fallbacks_total, _circuit_state).
  agent::FallbackObserver& fallbacks() { return fallbacks_; }

 private:
  prometheus::Family<prometheus::Histogram>* duration_;
  prometheus::Family<prometheus::Histogram>* confidence_;
  prometheus::Family<prometheus::Counter>* requests_;
  FallbackMetrics fallbacks_;
};

}  // namespace locomem::prediction
