// The gRPC MemoryService: thin handlers over EmbeddedMemory. Each handler
// converts the request (rejecting malformed input with INVALID_ARGUMENT and
// changing nothing), passes the call's deadline on, maps the Status back and
// records request count + latency.
//
// Thread safety: gRPC calls handlers concurrently; EmbeddedMemory is thread-safe.
#pragma once

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/memory/decision.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/security/server_security.h"
#include "locomem/service/metrics.h"
#include "locomem/v1/memory.grpc.pb.h"

namespace locomem::memory_service {

class MemoryServiceImpl final : public v1::MemoryService::Service {
 public:
  /// `memory`, `metrics` and `security` must outlive the service. Every
  /// handler first passes the call through security.Admit() (token, role,
  /// session patterns, rate limits) and touches nothing when it is refused.
  /// `decisions` opens readers of the decision records in the memory's
  /// store (a SQLite file, PostgreSQL); null: the store cannot be read by
  /// another connection (":memory:"), and the decision reads are UNIMPLEMENTED.
  MemoryServiceImpl(memory::EmbeddedMemory& memory, service::RpcMetrics& metrics,
                    const security::ServerSecurity& security, memory::DecisionLogOpener decisions = nullptr)
      : memory_(memory), metrics_(metrics), security_(security), open_decisions_(std::move(decisions)) {}

  grpc::Status AppendStm(grpc::ServerContext* ctx, const v1::AppendStmRequest* req,
                         v1::AppendStmResponse* resp) override;
  grpc::Status GetStmContext(grpc::ServerContext* ctx, const v1::GetStmContextRequest* req,
                             v1::GetStmContextResponse* resp) override;
  grpc::Status ClearSession(grpc::ServerContext* ctx, const v1::ClearSessionRequest* req,
                            v1::ClearSessionResponse* resp) override;
  grpc::Status ListSessions(grpc::ServerContext* ctx, const v1::ListSessionsRequest* req,
                            v1::ListSessionsResponse* resp) override;

  grpc::Status AddLtmEvent(grpc::ServerContext* ctx, const v1::AddLtmEventRequest* req,
                           v1::AddLtmEventResponse* resp) override;
  grpc::Status AddLtmEvents(grpc::ServerContext* ctx, const v1::AddLtmEventsRequest* req,
                            v1::AddLtmEventsResponse* resp) override;
  grpc::Status QueryLtm(grpc::ServerContext* ctx, const v1::QueryLtmRequest* req,
                        v1::QueryLtmResponse* resp) override;
  grpc::Status RunMaintenance(grpc::ServerContext* ctx, const v1::RunMaintenanceRequest* req,
                              v1::RunMaintenanceResponse* resp) override;
  grpc::Status GetLtmStats(grpc::ServerContext* ctx, const v1::GetLtmStatsRequest* req,
                           v1::GetLtmStatsResponse* resp) override;
  grpc::Status DeleteLtmEvent(grpc::ServerContext* ctx, const v1::DeleteLtmEventRequest* req,
                              v1::DeleteLtmEventResponse* resp) override;
  grpc::Status LabelLtmEvent(grpc::ServerContext* ctx, const v1::LabelLtmEventRequest* req,
                             v1::LabelLtmEventResponse* resp) override;
  grpc::Status GetLtmEvent(grpc::ServerContext* ctx, const v1::GetLtmEventRequest* req,
                           v1::GetLtmEventResponse* resp) override;

  /// Fitted models: besides the role, the namespace must be in the caller's
  /// `namespaces:` scope (PERMISSION_DENIED otherwise).
  grpc::Status PutModel(grpc::ServerContext* ctx, const v1::PutModelRequest* req,
                        v1::PutModelResponse* resp) override;
  grpc::Status GetModel(grpc::ServerContext* ctx, const v1::GetModelRequest* req,
                        v1::GetModelResponse* resp) override;

  /// Decision records (memory_service_decisions.cc). The chain is the
  /// store's: AddLtmEvent with a decision and AddDecision write through the
  /// LTM's group commit; the reads go through pooled readers of their own.
  grpc::Status AddDecision(grpc::ServerContext* ctx, const v1::AddDecisionRequest* req,
                           v1::AddDecisionResponse* resp) override;
  grpc::Status GetDecision(grpc::ServerContext* ctx, const v1::GetStoredDecisionRequest* req,
                           v1::DecisionRecord* resp) override;
  grpc::Status ListStoredDecisions(grpc::ServerContext* ctx, const v1::ListStoredDecisionsRequest* req,
                                   v1::ListStoredDecisionsResponse* resp) override;
  grpc::Status GetDecisionInputs(grpc::ServerContext* ctx, const v1::GetStoredDecisionRequest* req,
                                 v1::DecisionInputsBytes* resp) override;
  grpc::Status AddDecisionFeedback(grpc::ServerContext* ctx, const v1::AddDecisionFeedbackRequest* req,
                                   v1::DecisionFeedback* resp) override;
  grpc::Status ListDecisionFeedback(grpc::ServerContext* ctx, const v1::GetStoredDecisionRequest* req,
                                    v1::ListDecisionFeedbackResponse* resp) override;
  grpc::Status PutDecisionConfig(grpc::ServerContext* ctx, const v1::PutDecisionConfigRequest* req,
                                 v1::PutDecisionConfigResponse* resp) override;
  grpc::Status GetDecisionConfig(grpc::ServerContext* ctx, const v1::GetDecisionConfigRequest* req,
                                 v1::PutDecisionConfigRequest* resp) override;
  grpc::Status PruneDecisionInputs(grpc::ServerContext* ctx, const v1::PruneDecisionInputsRequest* req,
                                   v1::PruneDecisionInputsResponse* resp) override;

 private:
  /// AddLtmEvent with a decision record: both in one transaction.
  Status AddEventWithDecision(const security::Principal& caller, const LtmEvent& event,
                              const v1::DecisionWrite& decision, v1::AddLtmEventResponse* resp);
  /// Runs `fn` on a pooled reader of the decision records.
  Status WithDecisionLog(const std::function<Status(memory::DecisionLog&)>& fn);
  /// security_.Admit() for "/locomem.v1.MemoryService/<method>"; records a
  /// refusal on `timer`. `principal` (may be null) receives the caller.
  grpc::Status Admit(grpc::ServerContext* ctx, std::string_view method, std::string_view session_id,
                     service::RpcTimer& timer, security::Principal* principal = nullptr) const;

  memory::EmbeddedMemory& memory_;
  service::RpcMetrics& metrics_;
  const security::ServerSecurity& security_;
  const memory::DecisionLogOpener open_decisions_;
  std::mutex decision_readers_mu_;
  std::vector<std::unique_ptr<memory::DecisionLog>>
      idle_decision_readers_;  // guarded by decision_readers_mu_
};

/// Call options carrying the client's deadline (none when the client set none).
memory::CallOptions OptionsFrom(const grpc::ServerContext& ctx);
/// CANCELLED / DEADLINE_EXCEEDED when the call is already over; OK otherwise.
Status CheckCall(grpc::ServerContext& ctx);
/// Maps `status` to gRPC and records it on `timer`.
grpc::Status Finish(service::RpcTimer& timer, const Status& status);

}  // namespace locomem::memory_service

/// Returns the mapped gRPC status from a handler when `expr` is not OK.
/// Returns the refusal from a handler when the call is not admitted.
#define LOCOMEM_ADMIT_GRPC(timer, method, session_id)                             \
  do {                                                                            \
    ::grpc::Status locomem_admit_status_ = Admit(ctx, method, session_id, timer); \
    if (!locomem_admit_status_.ok()) return locomem_admit_status_;                \
  } while (false)

/// Same, storing the admitted caller in `principal`.
#define LOCOMEM_ADMIT_GRPC_AS(timer, method, session_id, principal)                          \
  do {                                                                                       \
    ::grpc::Status locomem_admit_status_ = Admit(ctx, method, session_id, timer, principal); \
    if (!locomem_admit_status_.ok()) return locomem_admit_status_;                           \
  } while (false)

#define LOCOMEM_RETURN_IF_ERROR_GRPC(timer, expr)                                                          \
  do {                                                                                                     \
    ::locomem::Status locomem_grpc_status_ = (expr);                                                       \
    if (!locomem_grpc_status_.ok()) return ::locomem::memory_service::Finish(timer, locomem_grpc_status_); \
  } while (false)

namespace locomem::memory_service {}  // namespace locomem::memory_service
