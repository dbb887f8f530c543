#include "locomem/service/metrics.h"

#include <prometheus/text_serializer.h>

#include <exception>

namespace locomem::service {

Result<std::unique_ptr<MetricsServer>> MetricsServer::Start(const std::string& listen_address) {
  std::unique_ptr<MetricsServer> server(new MetricsServer());
  server->registry_ = std::make_shared<prometheus::Registry>();
  if (!listen_address.empty()) {
    try {
      server->exposer_ = std::make_unique<prometheus::Exposer>(listen_address);
    } catch (const std::exception& e) {
      return Unavailable("cannot serve metrics on '" + listen_address + "': " + e.what());
    }
    server->exposer_->RegisterCollectable(server->registry_);
  }
  return server;
}

int MetricsServer::port() const {
  if (!exposer_) return 0;
  const auto ports = exposer_->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

std::string MetricsServer::Serialize() const {
  prometheus::TextSerializer serializer;
  return serializer.Serialize(registry_->Collect());
}

prometheus::Histogram::BucketBoundaries LatencyBuckets() {
  return {0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10};
}

RpcMetrics::RpcMetrics(prometheus::Registry& registry, const std::string& prefix)
    : requests_(prometheus::BuildCounter()
                    .Name(prefix + "_requests_total")
                    .Help("Requests handled, by RPC and status code")
                    .Register(registry)),
      latency_(prometheus::BuildHistogram()
                   .Name(prefix + "_request_duration_seconds")
                   .Help("Request latency by RPC")
                   .Register(registry)) {}

void RpcMetrics::Observe(std::string_view rpc, StatusCode code, double seconds) {
  const std::string name(rpc);
  requests_.Add({{"rpc", name}, {"code", std::string(StatusCodeName(code))}}).Increment();
  latency_.Add({{"rpc", name}}, LatencyBuckets()).Observe(seconds);
}

RpcTimer::~RpcTimer() {
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
  metrics_.Observe(rpc_, code_, elapsed.count());
}

}  // namespace locomem::service
