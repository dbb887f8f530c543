// gRPC adapter: locomem.v1.DecisionService (decisions.proto) on top of
// DecisionAccess, served by locomem-prediction beside PredictionService.
//
// Each call passes security->Admit() first (token, the method's capability,
// rate limits): UNAUTHENTICATED without a valid token, PERMISSION_DENIED for
// a role that reads no records. DecisionAccess then decides what the caller
// sees (INVALID_ARGUMENT, NOT_FOUND, UNIMPLEMENTED as documented there).
//
// Thread safety: gRPC calls the methods concurrently; the class only holds
// thread-safe collaborators.
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string_view>

#include "locomem/prediction/decision_access.h"
#include "locomem/prediction/prediction_metrics.h"
#include "locomem/security/server_security.h"
#include "locomem/v1/decisions.grpc.pb.h"

namespace locomem::prediction {

/// The list request of a ListDecisionsRequest; INVALID_ARGUMENT for a mode
/// outside the enum.
Result<DecisionListRequest> FromProto(const v1::ListDecisionsRequest& in);

class DecisionGrpcService final : public v1::DecisionService::Service {
 public:
  /// `security` and `metrics` must outlive the service.
  DecisionGrpcService(std::shared_ptr<DecisionAccess> access, PredictionMetrics& metrics,
                      std::shared_ptr<const security::ServerSecurity> security);

  grpc::Status GetDecision(grpc::ServerContext* ctx, const v1::GetDecisionRequest* request,
                           v1::DecisionRecord* reply) override;
  grpc::Status ListDecisions(grpc::ServerContext* ctx, const v1::ListDecisionsRequest* request,
                             v1::ListDecisionsResponse* reply) override;

 private:
  /// The caller of `rpc` when admitted (null without access control), else the refusal.
  Result<std::shared_ptr<const security::Principal>> Admit(grpc::ServerContext* ctx, std::string_view rpc);
  /// Counts the call in the metrics and returns its gRPC status.
  grpc::Status Finish(std::string_view rpc, const Status& status,
                      std::chrono::steady_clock::time_point start);

  std::shared_ptr<DecisionAccess> access_;
  PredictionMetrics& metrics_;
  std::shared_ptr<const security::ServerSecurity> security_;
};

}  // namespace locomem::prediction
