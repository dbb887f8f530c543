// The locomem-prediction process: one App object owns every component
// (memory, backends, logic, gRPC server, REST gateway) and their lifetimes.
//
// Server construction lives in BuildGrpcServer() only, so that credentials
// (TLS), interceptors and further services are added in one place.
//
// States: Start() -> health NOT_SERVING until the memory store is reachable
// (embedded: once open) -> SERVING, and NOT_SERVING again while an admitted
// event waits past its decision budget (overloaded); Shutdown() -> NOT_SERVING (draining),
// REST stops, gRPC stops accepting and in-flight calls and streams get
// `drain_timeout` to finish, queued events run, memory closes.
//
// Thread safety: Start() and Shutdown() from one controlling thread;
// Shutdown() is idempotent.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "locomem/prediction/cascade_metrics.h"
#include "locomem/prediction/fallback_metrics.h"
#include "locomem/prediction/http_gateway.h"
#include "locomem/prediction/inputs_pruner.h"
#include "locomem/prediction/memory_link.h"
#include "locomem/prediction/prediction_config.h"
#include "locomem/prediction/prediction_logic.h"
#include "locomem/prediction/prediction_metrics.h"
#include "locomem/security/server_security.h"

namespace locomem::prediction {

class PredictionGrpcService;
class DecisionGrpcService;

class App {
 public:
  explicit App(PredictionConfig cfg);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  /// Opens memory, builds the backends, binds both listeners. Errors name the
  /// failing part (UNAVAILABLE for a port in use, INVALID_ARGUMENT for config).
  Status Start();
  /// Graceful shutdown (see above). Idempotent.
  void Shutdown();

  [[nodiscard]] int grpc_port() const { return grpc_port_; }
  [[nodiscard]] int http_port() const { return gateway_ ? gateway_->port() : 0; }
  /// The service's metrics (what GET /metrics serves).
  [[nodiscard]] const PredictionMetrics& metrics() const { return metrics_; }
  [[nodiscard]] const PredictionConfig& config() const { return cfg_; }

 private:
  Result<std::shared_ptr<memory::MemoryBackend>> OpenMemory();
  /// The agent over memory_, reporting to the service's metrics.
  Result<std::unique_ptr<agent::Agent>> MakeAgent();
  /// Where answers are recorded (decisions.enabled): the embedded memory's
  /// LTM store, or the remote memory service; null: nowhere, and `why_none`
  /// says why.
  std::shared_ptr<memory::DecisionRecorder> DecisionRecorderOf(
      const std::shared_ptr<memory::MemoryBackend>& store, std::string* why_none) const;
  /// What the decision routes and RPCs read: the records `store` keeps, or none and why.
  std::shared_ptr<DecisionAccess> DecisionAccessOf(const std::shared_ptr<memory::MemoryBackend>& store,
                                                   bool recording, const std::string& why_none) const;
  Status BuildGrpcServer();
  void OnMemoryReachable(bool reachable);
  void SetServing(bool serving);
  // Health = serving and not overloaded; the caller holds health_mu_.
  void PublishHealthLocked();
  // Follows logic_->Overloaded() until Shutdown (health_thread_).
  void WatchLoad();
  [[nodiscard]] HealthView Health() const;

  PredictionConfig cfg_;
  PredictionMetrics metrics_;
  std::unique_ptr<CascadeMetrics> cascade_metrics_;    // backend "cascade"; outlives logic_
  std::unique_ptr<FallbackMetrics> fallback_metrics_;  // the openai backend's fallback; outlives logic_
  std::unique_ptr<MemoryLink> memory_;
  std::unique_ptr<InputsPruner> pruner_;  // with decision records; uses metrics_
  std::unique_ptr<PredictionLogic> logic_;
  // TLS, tokens, rate limits of both listeners; used by service_ and gateway_.
  std::shared_ptr<security::ServerSecurity> security_;
  std::unique_ptr<PredictionGrpcService> service_;
  std::shared_ptr<DecisionAccess> decision_access_;  // read by decision_service_ and gateway_
  std::unique_ptr<DecisionGrpcService> decision_service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<HttpGateway> gateway_;
  int grpc_port_ = 0;

  std::mutex health_mu_;  // orders health updates
  std::atomic<bool> serving_{false};
  std::atomic<bool> draining_{false};
  std::atomic<bool> overloaded_{false};  // an admitted event waits past its budget
  std::mutex stop_mu_;
  std::condition_variable stop_cv_;
  bool stop_watching_ = false;  // guarded by stop_mu_
  std::thread health_thread_;
  std::once_flag shutdown_once_;
};

}  // namespace locomem::prediction
