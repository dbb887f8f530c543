// REST gateway (cpp-httplib) in the prediction process: JSON and multipart
// predictions, sessions, feedback, health and Prometheus metrics. Every
// handler translates the HTTP request into the gRPC request message, calls
// PredictionLogic, and prints the answer with protobuf's JSON mapping, so REST
// and gRPC return the same fields. Every failure has the one JSON error shape
// of locomem/transport/http_status.h.
//
// Thread safety: httplib runs handlers on its own thread pool; the gateway
// only holds references to thread-safe collaborators.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "locomem/prediction/decision_access.h"
#include "locomem/prediction/prediction_logic.h"
#include "locomem/prediction/prediction_metrics.h"
#include "locomem/security/http_connection_guard.h"
#include "locomem/security/server_security.h"
#include "locomem/security/tls.h"
#include "locomem/status.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace locomem::rest {
class HttpGuard;
}  // namespace locomem::rest

namespace locomem::prediction {

/// What /readyz and /healthz report.
struct HealthView {
  bool serving = false;  ///< grpc.health SERVING
  bool memory_reachable = false;
  bool memory_remote = false;
  bool draining = false;
  bool overloaded = false;  ///< an admitted event waits past its decision budget
};

class HttpGateway {
 public:
  struct Options {
    std::size_t max_body_bytes = 32u << 20;      ///< larger bodies: 413 (Content-Length or chunked)
    security::HttpConnectionLimits connections;  ///< threads, timeouts, caps (http_connection_guard.h)
    security::TlsServerConfig tls;               ///< cert set: HTTPS (same files as the gRPC port)
    /// What GET /v1/decisions[/{event_id}] read; null: they answer UNIMPLEMENTED.
    std::shared_ptr<DecisionAccess> decisions;
  };

  /// `security` guards every route (rest::HttpGuard: 401/403/429 before the
  /// body is read, then the session checks in the handlers that know the
  /// session id, for the caller admitted once); null means no guard
  /// (embedding tests only).
  HttpGateway(PredictionLogic& logic, PredictionMetrics& metrics, std::function<HealthView()> health,
              Options options, std::shared_ptr<const security::ServerSecurity> security);
  ~HttpGateway();
  HttpGateway(const HttpGateway&) = delete;
  HttpGateway& operator=(const HttpGateway&) = delete;

  /// Binds `host:port` (port 0 picks a free one). UNAVAILABLE when it cannot;
  /// the TLS setup error when the HTTPS server could not be made.
  Status Bind(const std::string& host, int port);
  [[nodiscard]] int port() const { return port_; }
  /// Serves on a background thread until Stop().
  void Start();
  /// Stops accepting, lets in-flight requests finish, joins. Idempotent.
  void Stop();

 private:
  void Routes();
  /// GET /v1/decisions and GET /v1/decisions/{event_id} (http_decision_routes.cc).
  void DecisionRoutes(rest::HttpGuard& guard);
  PredictionLogic& logic_;
  PredictionMetrics& metrics_;
  std::function<HealthView()> health_;
  Options options_;
  std::shared_ptr<const security::ServerSecurity> security_;
  Status init_status_;  // failure of the TLS-aware server factory, reported by Bind()
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace locomem::prediction
