#include "locomem/prediction/decision_grpc_service.h"

#include <chrono>

#include "locomem/service/convert.h"
#include "locomem/service/convert_decision.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::prediction {
namespace {

using transport::FromGrpcStatus;
using transport::ToGrpcStatus;

constexpr std::string_view kService = "/locomem.v1.DecisionService/";

}  // namespace

Result<DecisionListRequest> FromProto(const v1::ListDecisionsRequest& in) {
  DecisionListRequest r;
  r.ns = in.namespace_();
  if (in.has_session_id()) r.session_id = in.session_id();
  if (in.has_from()) r.from = in.from();
  if (in.has_to()) r.to = in.to();
  LOCOMEM_ASSIGN_OR_RETURN(r.mode, service::OptionalModeFromProto(in.mode(), "mode"));
  if (in.has_needs_confirmation()) r.needs_confirmation = in.needs_confirmation();
  r.page_token = in.page_token();
  r.page_size = in.page_size();
  return r;
}

DecisionGrpcService::DecisionGrpcService(std::shared_ptr<DecisionAccess> access, PredictionMetrics& metrics,
                                         std::shared_ptr<const security::ServerSecurity> security)
    : access_(std::move(access)), metrics_(metrics), security_(std::move(security)) {}

Result<std::shared_ptr<const security::Principal>> DecisionGrpcService::Admit(grpc::ServerContext* ctx,
                                                                              std::string_view rpc) {
  if (!security_) return std::shared_ptr<const security::Principal>();
  LOCOMEM_ASSIGN_OR_RETURN(security::Principal principal,
                           security_->Admit(ctx, std::string(kService) + std::string(rpc), ""));
  return std::make_shared<const security::Principal>(std::move(principal));
}

grpc::Status DecisionGrpcService::Finish(std::string_view rpc, const Status& status,
                                         std::chrono::steady_clock::time_point start) {
  metrics_.ObserveGrpc(rpc, status.code(),
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (!status.ok()) metrics_.CountError("grpc", status.code());
  return ToGrpcStatus(status);
}

grpc::Status DecisionGrpcService::GetDecision(grpc::ServerContext* ctx, const v1::GetDecisionRequest* request,
                                              v1::DecisionRecord* reply) {
  const auto start = std::chrono::steady_clock::now();
  Status status;
  if (auto caller = Admit(ctx, "GetDecision"); !caller.ok()) {
    status = caller.status();
  } else {
    auto record = access_->Get(caller->get(), request->namespace_(), request->event_id());
    status = record.status();
    if (record.ok()) {
      service::ToProto(*record, reply);
      // Who may see the record may see what was said about it.
      auto feedback = access_->FeedbackOf(record->ns, record->event_id);
      status = feedback.status();
      if (feedback.ok()) {
        for (const auto& f : *feedback) {
          service::ToProto(f, reply->add_feedback());
        }
      }
    }
  }
  return Finish("GetDecision", status, start);
}

grpc::Status DecisionGrpcService::ListDecisions(grpc::ServerContext* ctx,
                                                const v1::ListDecisionsRequest* request,
                                                v1::ListDecisionsResponse* reply) {
  const auto start = std::chrono::steady_clock::now();
  Status status;
  if (auto caller = Admit(ctx, "ListDecisions"); !caller.ok()) {
    status = caller.status();
  } else if (auto parsed = FromProto(*request); !parsed.ok()) {
    status = parsed.status();
  } else {
    auto page = access_->List(caller->get(), *parsed);
    if (page.ok()) {
      for (const auto& r : page->records) service::ToProto(r, reply->add_decisions());
      reply->set_next_page_token(page->next_page_token);
    }
    status = page.status();
  }
  return Finish("ListDecisions", status, start);
}

}  // namespace locomem::prediction
