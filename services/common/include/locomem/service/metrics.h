// Prometheus helpers (prometheus-cpp): a registry with an optional HTTP
// exposer, and per-RPC request counters + latency histograms.
//
// Naming follows the Prometheus conventions: `locomem_` prefix, base units, counters
// ending in `_total`, no worker or session ids as label values.
//
// Thread safety: prometheus-cpp families and metrics are thread-safe; so are
// these wrappers.
#pragma once

#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include "locomem/status.h"

namespace locomem::service {

class MetricsServer {
 public:
  /// Creates a registry; when `listen_address` ("host:port") is non-empty also
  /// serves it at http://listen_address/metrics. UNAVAILABLE when the address
  /// cannot be bound.
  static Result<std::unique_ptr<MetricsServer>> Start(const std::string& listen_address);

  prometheus::Registry& registry() { return *registry_; }
  const std::shared_ptr<prometheus::Registry>& shared_registry() const { return registry_; }
  /// Bound port (useful with port 0), or 0 without an exposer.
  int port() const;
  /// The registry in the Prometheus text format.
  std::string Serialize() const;

 private:
  MetricsServer() = default;
  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<prometheus::Exposer> exposer_;
};

/// `<prefix>_requests_total{rpc,code}` and `<prefix>_request_duration_seconds{rpc}`.
class RpcMetrics {
 public:
  RpcMetrics(prometheus::Registry& registry, const std::string& prefix);
  void Observe(std::string_view rpc, StatusCode code, double seconds);

 private:
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Family<prometheus::Histogram>& latency_;
};

/// Measures one call and reports it to RpcMetrics when destroyed.
class RpcTimer {
 public:
  RpcTimer(RpcMetrics& metrics, std::string_view rpc)
      : metrics_(metrics), rpc_(rpc), start_(std::chrono::steady_clock::now()) {}
  ~RpcTimer();
  RpcTimer(const RpcTimer&) = delete;
  RpcTimer& operator=(const RpcTimer&) = delete;
  void set_code(StatusCode code) { code_ = code; }

 private:
  RpcMetrics& metrics_;
  std::string_view rpc_;
  std::chrono::steady_clock::time_point start_;
  StatusCode code_ = StatusCode::kOk;
};

/// Latency buckets (seconds) from 0.1 ms to 10 s.
prometheus::Histogram::BucketBoundaries LatencyBuckets();

}  // namespace locomem::service
