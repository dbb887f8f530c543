// Prometheus metrics of locomem-prediction (served as text on GET /metrics).
//
// Names follow Prometheus conventions: `locomem_` prefix, base units
// (seconds), counters end in `_total`. Label values are bounded sets (route
// templates, RPC names, stage names, backend names, status codes); session
// ids, event ids and request ids are never labels.
//
// Thread safety: every method may be called concurrently.
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "locomem/agent/pipeline.h"
#include "locomem/prediction/speech_metrics.h"
#include "locomem/status.h"

namespace locomem::prediction {

class PredictionMetrics {
 public:
  PredictionMetrics();

  /// One REST request: `route` is the route template (e.g. "/v1/sessions/{id}").
  void ObserveHttp(std::string_view route, std::string_view method, int http_status, double seconds);
  /// One gRPC call (for streams: one event of the stream).
  void ObserveGrpc(std::string_view rpc, StatusCode code, double seconds);
  /// A failure of any transport, by canonical code.
  void CountError(std::string_view transport, StatusCode code);
  /// The same by the code's name (an error response's X-Locomem-Status); "" counts as UNKNOWN.
  void CountErrorNamed(std::string_view transport, std::string_view code_name);
  /// A successful prediction: stage timings, refinement, guard, degraded.
  void ObservePrediction(const agent::PredictionResult& result);
  void SetMemoryReachable(bool reachable);
  void SetPendingEvents(double pending);
  /// Size of a per-session table (`table`: "pipeline").
  void SetSessions(std::string_view table, double sessions);
  /// A REST connection the connection guard closed (`reason`: a bounded set,
  /// see security::HttpShedReason).
  void CountShedConnection(std::string_view reason);
  /// Spoken commands (speech_metrics.h).
  SpeechMetrics& speech() { return *speech_; }
  void StreamOpened();
  void StreamClosed();
  /// A stream the server cancelled (`reason`: StreamCancelReasonName()).
  void CountStreamCancelled(std::string_view reason);
  /// An event shed before it ran (`reason`: ShedReasonName()).
  void CountShedEvent(std::string_view reason);
  /// An event answered by the NoMem fast path instead of being shed.
  void CountFastPath();
  /// `n` kept decision inputs pruned (`reason`: "age" or "size").
  void CountInputsPruned(std::string_view reason, std::int64_t n);
  /// Whether an admitted event waits past its budget.
  void SetOverloaded(bool overloaded);

  /// Prometheus text exposition format (version 0.0.4).
  [[nodiscard]] std::string Serialize() const;
  [[nodiscard]] std::shared_ptr<prometheus::Registry> registry() const { return registry_; }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Histogram>* http_latency_;
  prometheus::Family<prometheus::Histogram>* grpc_latency_;
  prometheus::Family<prometheus::Histogram>* stage_latency_;
  prometheus::Family<prometheus::Counter>* errors_;
  prometheus::Family<prometheus::Counter>* predictions_;
  prometheus::Family<prometheus::Counter>* refinements_;
  prometheus::Family<prometheus::Counter>* guard_overrides_;
  prometheus::Counter* degraded_;
  prometheus::Gauge* memory_reachable_;
  prometheus::Gauge* pending_events_;
  prometheus::Gauge* open_streams_;
  prometheus::Family<prometheus::Gauge>* sessions_;
  prometheus::Family<prometheus::Counter>* http_shed_;
  prometheus::Family<prometheus::Counter>* streams_cancelled_;
  prometheus::Family<prometheus::Counter>* events_shed_;
  prometheus::Counter* fast_path_;
  prometheus::Family<prometheus::Counter>* inputs_pruned_;
  prometheus::Gauge* overloaded_;
  std::unique_ptr<SpeechMetrics> speech_;
};

}  // namespace locomem::prediction
