#include "locomem/prediction/prediction_metrics.h"

#include <prometheus/text_serializer.h>

#include <sstream>

#include "locomem/service/metrics.h"

namespace locomem::prediction {
namespace {

const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  static const prometheus::Histogram::BucketBoundaries kBuckets = service::LatencyBuckets();
  return kBuckets;
}

std::string S(std::string_view v) {
  return std::string(v);
}

}  // namespace

PredictionMetrics::PredictionMetrics()
    : registry_(std::make_shared<prometheus::Registry>()),
      speech_(std::make_unique<SpeechMetrics>(*registry_)) {
  http_latency_ = &prometheus::BuildHistogram()
                       .Name("locomem_http_request_duration_seconds")
                       .Help("REST request latency by route template, method and HTTP status")
                       .Register(*registry_);
  grpc_latency_ = &prometheus::BuildHistogram()
                       .Name("locomem_grpc_request_duration_seconds")
                       .Help("gRPC latency by method and status code (one observation per streamed event)")
                       .Register(*registry_);
  stage_latency_ = &prometheus::BuildHistogram()
                        .Name("locomem_pipeline_stage_duration_seconds")
                        .Help("Time spent in each pipeline stage, by backend")
                        .Register(*registry_);
  errors_ = &prometheus::BuildCounter()
                 .Name("locomem_errors_total")
                 .Help("Failed requests by transport and canonical status code")
                 .Register(*registry_);
  predictions_ = &prometheus::BuildCounter()
                      .Name("locomem_predictions_total")
                      .Help("Successful predictions by backend and memory condition")
                      .Register(*registry_);
  refinements_ = &prometheus::BuildCounter()
                      .Name("locomem_refinements_total")
                      .Help("Predictions whose clarity was below the threshold and were refined with LTM")
                      .Register(*registry_);
  guard_overrides_ = &prometheus::BuildCounter()
                          .Name("locomem_guard_overrides_total")
                          .Help("Predictions whose mode the safety guard replaced")
                          .Register(*registry_);
  degraded_ = &prometheus::BuildCounter()
                   .Name("locomem_degraded_predictions_total")
                   .Help("Predictions answered in NoMem because the memory service was unreachable")
                   .Register(*registry_)
                   .Add({});
  memory_reachable_ = &prometheus::BuildGauge()
                           .Name("locomem_memory_reachable")
                           .Help("1 when the memory store answers, 0 otherwise")
                           .Register(*registry_)
                           .Add({});
  pending_events_ = &prometheus::BuildGauge()
                         .Name("locomem_pending_events")
                         .Help("Events accepted and not yet answered")
                         .Register(*registry_)
                         .Add({});
  open_streams_ = &prometheus::BuildGauge()
                       .Name("locomem_open_streams")
                       .Help("StreamPredict streams currently open")
                       .Register(*registry_)
                       .Add({});
  sessions_ = &prometheus::BuildGauge()
                   .Name("locomem_sessions")
                   .Help(
                       "Worker sessions with per-session state in this process, by table (idle ones are "
                       "evicted after the STM idle-eviction time)")
                   .Register(*registry_);
  http_shed_ = &prometheus::BuildCounter()
                    .Name("locomem_http_shed_connections_total")
                    .Help("REST connections closed by the connection guard, by reason")
                    .Register(*registry_);
  streams_cancelled_ = &prometheus::BuildCounter()
                            .Name("locomem_streams_cancelled_total")
                            .Help(
                                "StreamPredict streams the server cancelled because the client did not read "
                                "its results, by reason (stalled, queue_full)")
                            .Register(*registry_);
  events_shed_ = &prometheus::BuildCounter()
                      .Name("locomem_events_shed_total")
                      .Help(
                          "Events refused at admission or before they started because they could not be "
                          "answered in time or a cap was reached, by reason")
                      .Register(*registry_);
  inputs_pruned_ =
      &prometheus::BuildCounter()
           .Name("locomem_decision_inputs_pruned_total")
           .Help(
               "Decision inputs (grid and audio bytes kept beside their records) pruned, by "
               "reason (age: past decisions.retention_days, size: beyond decisions.inputs_max_mb)")
           .Register(*registry_);
  fast_path_ = &prometheus::BuildCounter()
                    .Name("locomem_events_fast_path_total")
                    .Help(
                        "Events that could not start within their decision budget and were answered at "
                        "once without memory (server.overload_action: fast_path)")
                    .Register(*registry_)
                    .Add({});
  overloaded_ = &prometheus::BuildGauge()
                     .Name("locomem_overloaded")
                     .Help("1 while an admitted event waits past its decision budget (health NOT_SERVING)")
                     .Register(*registry_)
                     .Add({});
}

void PredictionMetrics::ObserveHttp(std::string_view route, std::string_view method, int http_status,
                                    double seconds) {
  http_latency_
      ->Add({{"route", S(route)}, {"method", S(method)}, {"status", std::to_string(http_status)}},
            LatencyBuckets())
      .Observe(seconds);
}

void PredictionMetrics::ObserveGrpc(std::string_view rpc, StatusCode code, double seconds) {
  grpc_latency_->Add({{"method", S(rpc)}, {"code", S(StatusCodeName(code))}}, LatencyBuckets())
      .Observe(seconds);
}

void PredictionMetrics::CountError(std::string_view transport, StatusCode code) {
  CountErrorNamed(transport, StatusCodeName(code));
}

void PredictionMetrics::CountErrorNamed(std::string_view transport, std::string_view code_name) {
  const std::string_view code = code_name.empty() ? StatusCodeName(StatusCode::kUnknown) : code_name;
  errors_->Add({{"transport", S(transport)}, {"code", S(code)}}).Increment();
}

void PredictionMetrics::ObservePrediction(const agent::PredictionResult& result) {
  const std::string backend = result.backend.empty() ? "unknown" : result.backend;
  for (const auto& t : result.timings) {
    stage_latency_->Add({{"stage", t.stage}, {"backend", backend}}, LatencyBuckets()).Observe(t.ms / 1000.0);
  }
  predictions_->Add({{"backend", backend}, {"condition", S(agent::ConditionName(result.condition))}})
      .Increment();
  if (result.refined) refinements_->Add({{"backend", backend}}).Increment();
  if (result.guard.overridden) guard_overrides_->Add({{"backend", backend}}).Increment();
  if (result.degraded) degraded_->Increment();
}

void PredictionMetrics::SetMemoryReachable(bool reachable) {
  memory_reachable_->Set(reachable ? 1 : 0);
}
void PredictionMetrics::SetPendingEvents(double pending) {
  pending_events_->Set(pending);
}
void PredictionMetrics::SetSessions(std::string_view table, double sessions) {
  sessions_->Add({{"table", std::string(table)}}).Set(sessions);
}
void PredictionMetrics::CountShedConnection(std::string_view reason) {
  http_shed_->Add({{"reason", std::string(reason)}}).Increment();
}
void PredictionMetrics::CountStreamCancelled(std::string_view reason) {
  streams_cancelled_->Add({{"reason", std::string(reason)}}).Increment();
}
void PredictionMetrics::CountShedEvent(std::string_view reason) {
  events_shed_->Add({{"reason", std::string(reason)}}).Increment();
}
void PredictionMetrics::CountInputsPruned(std::string_view reason, std::int64_t n) {
  if (n > 0) inputs_pruned_->Add({{"reason", std::string(reason)}}).Increment(static_cast<double>(n));
}
void PredictionMetrics::CountFastPath() {
  fast_path_->Increment();
}
void PredictionMetrics::SetOverloaded(bool overloaded) {
  overloaded_->Set(overloaded ? 1 : 0);
}
void PredictionMetrics::StreamOpened() {
  open_streams_->Increment();
}
void PredictionMetrics::StreamClosed() {
  open_streams_->Decrement();
}

std::string PredictionMetrics::Serialize() const {
  std::ostringstream out;
  prometheus::TextSerializer().Serialize(out, registry_->Collect());
  return out.str();
}

}  // namespace locomem::prediction
