// MemoryApp: the one object that owns everything locomem-memory runs —
// EmbeddedMemory, the metrics registry and its GET /metrics listener (behind
// the same tokens and roles as the gRPC port), the gRPC server and the
// housekeeping thread (STM eviction, gauges, periodic LTM maintenance).
//
// Lifecycle: Start() -> serving (health SERVING) -> Shutdown(): health
// NOT_SERVING, stop accepting, let in-flight calls finish (up to
// shutdown_grace, then cancel), stop housekeeping, close the database.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "locomem/memory/embedded_memory.h"
#include "locomem/rest/http_guard.h"
#include "locomem/security/http_connection_guard.h"
#include "locomem/security/server_security.h"
#include "locomem/service/metrics.h"
#include "memory_config.h"
#include "memory_service.h"

namespace locomem::memory_service {

class MemoryApp {
 public:
  explicit MemoryApp(MemoryServiceConfig config);
  ~MemoryApp();
  MemoryApp(const MemoryApp&) = delete;
  MemoryApp& operator=(const MemoryApp&) = delete;

  /// Opens the store, the metrics endpoint and the gRPC server. Errors name
  /// what failed (bad database, address in use...).
  Status Start();
  /// Graceful stop; idempotent. Returns the database close status.
  Status Shutdown();

  /// Address actually bound (resolves port 0).
  const std::string& bound_address() const { return bound_address_; }

 private:
  void Housekeeping();
  /// NOT_SERVING while the PostgreSQL store lags more than ltm.postgres.max_lag_seconds.
  void UpdateLagHealth();
  void RefreshGauges();
  // GET /metrics on metrics_listen behind the access rules (role admin).
  Status ServeMetrics();
  /// Readers of the decision records in the memory's store (the file, or
  /// PostgreSQL); null for a database in memory, which no other connection sees.
  memory::DecisionLogOpener DecisionReaders() const;

  static constexpr std::size_t kMaxNamespaceLabels = 64;

  MemoryServiceConfig config_;
  std::unique_ptr<service::MetricsServer> metrics_server_;
  std::unique_ptr<service::RpcMetrics> rpc_metrics_;
  // Before service_ and server_: both use it until they are gone.
  std::shared_ptr<security::ServerSecurity> security_;
  prometheus::Family<prometheus::Gauge>* events_gauge_ = nullptr;
  prometheus::Gauge* sessions_gauge_ = nullptr;
  prometheus::Counter* maintenance_runs_ = nullptr;
  prometheus::Counter* maintenance_skipped_ = nullptr;
  prometheus::Counter* pruned_total_ = nullptr;
  // PostgreSQL LTM: how far this replica's index trails the shared database.
  prometheus::Gauge* follow_lag_ = nullptr;
  prometheus::Gauge* applied_sequence_ = nullptr;
  prometheus::Gauge* lagging_gauge_ = nullptr;
  std::unique_ptr<memory::EmbeddedMemory> memory_;
  std::unique_ptr<MemoryServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::string bound_address_;
  std::unique_ptr<httplib::Server> metrics_http_;
  std::string metrics_address_;  // bound, "" when off
  std::thread metrics_thread_;

  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  bool lagging_ = false;  // under mu_: health is NOT_SERVING for lag
  bool stopped_ = false;
  std::thread housekeeping_;
};

}  // namespace locomem::memory_service
