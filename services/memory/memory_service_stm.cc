// STM handlers and the helpers shared by all handlers.
#include <cmath>

#include "locomem/service/convert.h"
#include "locomem/transport/grpc_status.h"
#include "memory_service.h"

namespace locomem::memory_service {

memory::CallOptions OptionsFrom(const grpc::ServerContext& ctx) {
  memory::CallOptions opts;
  const auto deadline = ctx.deadline();
  const auto now = std::chrono::system_clock::now();
  // gRPC reports "no deadline" as a time far in the future.
  if (deadline < now + std::chrono::hours(24 * 365)) {
    opts.deadline = std::chrono::steady_clock::now() +
                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(deadline - now);
  }
  return opts;
}

Status CheckCall(grpc::ServerContext& ctx) {
  if (ctx.IsCancelled()) return Cancelled("the call was cancelled by the client");
  if (ctx.deadline() <= std::chrono::system_clock::now()) return DeadlineExceeded("deadline expired");
  return Status::Ok();
}

grpc::Status Finish(service::RpcTimer& timer, const Status& status) {
  timer.set_code(status.code());
  return transport::ToGrpcStatus(status);
}

grpc::Status MemoryServiceImpl::Admit(grpc::ServerContext* ctx, std::string_view method,
                                      std::string_view session_id, service::RpcTimer& timer,
                                      security::Principal* principal) const {
  auto caller = security_.Admit(ctx, method, session_id);
  if (!caller.ok()) {
    timer.set_code(caller.status().code());
    return transport::ToGrpcStatus(caller.status());
  }
  if (principal != nullptr) *principal = std::move(caller).value();
  return grpc::Status::OK;
}

grpc::Status MemoryServiceImpl::AppendStm(grpc::ServerContext* ctx, const v1::AppendStmRequest* req,
                                          v1::AppendStmResponse* resp) {
  service::RpcTimer timer(metrics_, "AppendStm");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/AppendStm", req->session_id());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (!req->has_entry()) return Finish(timer, InvalidArgument("entry is required"));
  auto entry = service::FromProto(req->entry());
  if (!entry.ok()) return Finish(timer, entry.status());
  // Straight to the STM (EmbeddedMemory::AppendStm drops the entry count the
  // response carries); the deadline was checked by CheckCall.
  auto entries = memory_.stm().Append(req->session_id(), *entry);
  if (entries.ok()) resp->set_entries(*entries);
  return Finish(timer, entries.status());
}

grpc::Status MemoryServiceImpl::GetStmContext(grpc::ServerContext* ctx, const v1::GetStmContextRequest* req,
                                              v1::GetStmContextResponse* resp) {
  service::RpcTimer timer(metrics_, "GetStmContext");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/GetStmContext", req->session_id());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  std::optional<double> as_of;
  if (req->as_of() != 0.0) as_of = req->as_of();
  auto context = memory_.GetStmContext(req->session_id(), as_of, OptionsFrom(*ctx));
  if (context.ok()) service::ToProto(*context, resp);
  return Finish(timer, context.status());
}

grpc::Status MemoryServiceImpl::ClearSession(grpc::ServerContext* ctx, const v1::ClearSessionRequest* req,
                                             v1::ClearSessionResponse* resp) {
  service::RpcTimer timer(metrics_, "ClearSession");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/ClearSession", req->session_id());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  auto existed = memory_.ClearSession(req->session_id(), OptionsFrom(*ctx));
  if (existed.ok()) resp->set_existed(*existed);
  return Finish(timer, existed.status());
}

grpc::Status MemoryServiceImpl::ListSessions(grpc::ServerContext* ctx, const v1::ListSessionsRequest* /*req*/,
                                             v1::ListSessionsResponse* resp) {
  service::RpcTimer timer(metrics_, "ListSessions");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/ListSessions", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  auto sessions = memory_.ListSessions(OptionsFrom(*ctx));
  if (sessions.ok()) {
    for (const auto& s : *sessions) service::ToProto(s, resp->add_sessions());
  }
  return Finish(timer, sessions.status());
}

}  // namespace locomem::memory_service
