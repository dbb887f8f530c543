// Small real servers guarded by locomem_security for the deploy tests:
// a gRPC server with a trivial PredictionService (records what it stores),
// the unimplemented MemoryService base (a call that passes auth gets
// UNIMPLEMENTED) and the default health service; and an httplib server with
// the REST routes of the prediction service.
#pragma once

#include <httplib.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "locomem/security/server_security.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "locomem/v1/prediction.grpc.pb.h"

namespace locomem::testing {

inline constexpr char kGatewayToken[] = "gw-token-0123456789abcdef";
inline constexpr char kAdminToken[] = "admin-token-0123456789abcdef";
inline constexpr char kSiteBToken[] = "siteb-token-0123456789abcdef";

/// gateway "gw-a" (any session), admin "ops", gateway "gw-b" limited to "site-b-*".
security::TokenStore TestTokens();

/// Stores session ids of admitted Predict/Feedback calls; counts handler entries.
class GuardedPrediction final : public v1::PredictionService::Service {
 public:
  explicit GuardedPrediction(const security::ServerSecurity* security) : security_(security) {}
  grpc::Status Predict(grpc::ServerContext* ctx, const v1::PredictRequest* req,
                       v1::PredictResult* out) override;
  grpc::Status StreamPredict(
      grpc::ServerContext* ctx,
      grpc::ServerReaderWriter<v1::PredictResult, v1::PredictRequest>* stream) override;
  grpc::Status GetSession(grpc::ServerContext* ctx, const v1::GetSessionRequest* req,
                          v1::GetSessionResponse* out) override;
  grpc::Status EndSession(grpc::ServerContext* ctx, const v1::EndSessionRequest* req,
                          v1::EndSessionResponse* out) override;
  grpc::Status SubmitFeedback(grpc::ServerContext* ctx, const v1::FeedbackRequest* req,
                              v1::FeedbackResponse* out) override;

  int handler_calls() const { return handler_calls_.load(); }
  std::vector<std::string> stored() const;

 private:
  void Store(const std::string& what);
  const security::ServerSecurity* security_;
  std::atomic<int> handler_calls_{0};
  mutable std::mutex mu_;
  std::vector<std::string> stored_;
};

struct TestGrpcServer {
  std::shared_ptr<security::ServerSecurity> security;
  std::unique_ptr<GuardedPrediction> prediction;
  std::unique_ptr<v1::MemoryService::Service> memory;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  std::string address() const { return "127.0.0.1:" + std::to_string(port); }
  ~TestGrpcServer();

  /// nullptr (with ADD_FAILURE) when the server cannot start.
  static std::unique_ptr<TestGrpcServer> Start(security::SecurityConfig config, security::TokenStore tokens);
};

/// REST: POST /v1/predict (JSON body {"session_id": ...} read naively),
/// GET/DELETE /v1/sessions/<id>, GET /healthz, GET /metrics.
struct TestHttpServer {
  std::shared_ptr<security::ServerSecurity> security;
  std::unique_ptr<httplib::Server> server;
  std::thread thread;
  int port = 0;
  mutable std::mutex mu;
  std::vector<std::string> stored;
  std::vector<std::string> callers;  ///< the admitted caller of each POST /v1/predict, as its handler got it
  std::atomic<int> handler_calls{0};
  ~TestHttpServer();
  std::vector<std::string> Stored() const;
  std::vector<std::string> Callers() const;

  static std::unique_ptr<TestHttpServer> Start(security::SecurityConfig config, security::TokenStore tokens);
};

}  // namespace locomem::testing
