// Decision-record handlers (docs/DECISIONS.md, "Records with a remote
// memory"): the answering locomem-prediction sends each record here; this
// service chains it in its store (SQLite or PostgreSQL) in the event's
// transaction and serves the reads back. Besides the role (MemoryService/*
// rules), every record's namespace must be in the caller's scope.
#include <chrono>

#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/service/convert.h"
#include "locomem/service/convert_decision.h"
#include "memory_service.h"

namespace locomem::memory_service {
namespace {

// The identifier limits of the stored data (agent/event.h): longer or empty
// names name no record.
constexpr std::size_t kMaxIdBytes = 128;
constexpr int kMaxListLimit = 1000;

std::string NamespaceOr(const std::string& ns) {
  return ns.empty() ? std::string(memory::kDefaultNamespace) : ns;
}

Status CheckKey(const std::string& ns, const std::string& event_id) {
  if (ns.size() > kMaxIdBytes) return InvalidArgument("namespace: longer than 128 bytes");
  if (event_id.empty()) return InvalidArgument("event_id: empty (name the event whose record to read)");
  if (event_id.size() > kMaxIdBytes) return InvalidArgument("event_id: longer than 128 bytes");
  return Status::Ok();
}

void SetLink(const memory::DecisionRecord& r, v1::DecisionChainLink* out) {
  out->set_namespace_(r.ns);
  out->set_seq(r.seq);
  out->set_prev_sha256(r.prev_sha256);
  out->set_record_sha256(r.record_sha256);
}

}  // namespace

Status MemoryServiceImpl::WithDecisionLog(const std::function<Status(memory::DecisionLog&)>& fn) {
  if (!open_decisions_) {
    return Status(StatusCode::kUnimplemented,
                  "this locomem-memory cannot read its decision records back: its LTM database is in memory "
                  "(--db ':memory:'), where no other connection can read it");
  }
  std::unique_ptr<memory::DecisionLog> log;
  {
    std::lock_guard lock(decision_readers_mu_);
    if (!idle_decision_readers_.empty()) {
      log = std::move(idle_decision_readers_.back());
      idle_decision_readers_.pop_back();
    }
  }
  if (!log) {
    auto opened = open_decisions_();
    if (!opened.ok()) return opened.status().WithContext("decision records");
    log = std::move(*opened);
  }
  const Status status = fn(*log);
  // A reader whose connection failed is not kept (a fresh one reconnects).
  if (status.code() != StatusCode::kUnavailable && status.code() != StatusCode::kInternal) {
    std::lock_guard lock(decision_readers_mu_);
    if (idle_decision_readers_.size() < 4) idle_decision_readers_.push_back(std::move(log));
  }
  return status;
}

Status MemoryServiceImpl::AddEventWithDecision(const security::Principal& caller, const LtmEvent& event,
                                               const v1::DecisionWrite& decision,
                                               v1::AddLtmEventResponse* resp) {
  LOCOMEM_ASSIGN_OR_RETURN(memory::DecisionRecord record, service::FromProto(decision));
  if (record.event_id != event.id)
    return InvalidArgument("decision.body: event_id '" + record.event_id + "' is not the event's ('" +
                           event.id + "')");
  LOCOMEM_RETURN_IF_ERROR(security::ServerSecurity::CheckNamespace(caller, NamespaceOr(event.ns)));
  LOCOMEM_ASSIGN_OR_RETURN(std::string id, memory_.ltm().AddWithDecision(event, record));
  resp->set_id(id);
  SetLink(record, resp->mutable_decision());
  return Status::Ok();
}

grpc::Status MemoryServiceImpl::AddDecision(grpc::ServerContext* ctx, const v1::AddDecisionRequest* req,
                                            v1::AddDecisionResponse* resp) {
  service::RpcTimer timer(metrics_, "AddDecision");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/AddDecision", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (!req->has_decision()) return Finish(timer, InvalidArgument("decision is required"));
  auto record = service::FromProto(req->decision());
  if (!record.ok()) return Finish(timer, record.status());
  record->ns = NamespaceOr(record->ns);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckKey(record->ns, record->event_id));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, record->ns));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, memory_.ltm().AddDecision(*record));
  SetLink(*record, resp->mutable_decision());
  return Finish(timer, Status::Ok());
}

grpc::Status MemoryServiceImpl::GetDecision(grpc::ServerContext* ctx, const v1::GetStoredDecisionRequest* req,
                                            v1::DecisionRecord* resp) {
  service::RpcTimer timer(metrics_, "GetDecision");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/GetDecision", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  const std::string ns = NamespaceOr(req->namespace_());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckKey(ns, req->event_id()));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, ns));
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) -> Status {
                  LOCOMEM_ASSIGN_OR_RETURN(auto record, log.Get(ns, req->event_id()));
                  service::ToProto(record, resp);
                  return Status::Ok();
                }));
}

grpc::Status MemoryServiceImpl::ListStoredDecisions(grpc::ServerContext* ctx,
                                                    const v1::ListStoredDecisionsRequest* req,
                                                    v1::ListStoredDecisionsResponse* resp) {
  service::RpcTimer timer(metrics_, "ListStoredDecisions");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/ListStoredDecisions", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  memory::DecisionQuery q;
  q.ns = NamespaceOr(req->namespace_());
  if (q.ns.size() > kMaxIdBytes) return Finish(timer, InvalidArgument("namespace: longer than 128 bytes"));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, q.ns));
  if (req->limit() < 0 || req->limit() > kMaxListLimit)
    return Finish(timer, InvalidArgument("limit: " + std::to_string(req->limit()) + " is not between 0 and " +
                                         std::to_string(kMaxListLimit)));
  if (req->after_seq() < 0) return Finish(timer, InvalidArgument("after_seq: negative"));
  if (req->has_session_id()) q.session_id = req->session_id();
  if (req->has_from()) q.from = req->from();
  if (req->has_to()) q.to = req->to();
  auto mode = service::OptionalModeFromProto(req->mode(), "mode");
  if (!mode.ok()) return Finish(timer, mode.status());
  q.mode = *mode;
  if (req->has_needs_confirmation()) q.needs_confirmation = req->needs_confirmation();
  if (req->has_principal()) q.principal = req->principal();
  q.limit = req->limit() == 0 ? 100 : req->limit();
  q.after_seq = req->after_seq();
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) -> Status {
                  LOCOMEM_ASSIGN_OR_RETURN(auto page, log.List(q));
                  for (const auto& r : page.records) service::ToProto(r, resp->add_decisions());
                  resp->set_next_seq(page.next_seq);
                  return Status::Ok();
                }));
}

grpc::Status MemoryServiceImpl::GetDecisionInputs(grpc::ServerContext* ctx,
                                                  const v1::GetStoredDecisionRequest* req,
                                                  v1::DecisionInputsBytes* resp) {
  service::RpcTimer timer(metrics_, "GetDecisionInputs");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/GetDecisionInputs", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  const std::string ns = NamespaceOr(req->namespace_());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckKey(ns, req->event_id()));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, ns));
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) -> Status {
                  LOCOMEM_ASSIGN_OR_RETURN(auto inputs, log.Inputs(ns, req->event_id()));
                  service::ToProto(inputs, resp);
                  return Status::Ok();
                }));
}

grpc::Status MemoryServiceImpl::AddDecisionFeedback(grpc::ServerContext* ctx,
                                                    const v1::AddDecisionFeedbackRequest* req,
                                                    v1::DecisionFeedback* resp) {
  service::RpcTimer timer(metrics_, "AddDecisionFeedback");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/AddDecisionFeedback", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  memory::DecisionFeedback f;
  f.ns = NamespaceOr(req->namespace_());
  f.event_id = req->event_id();
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckKey(f.ns, f.event_id));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, f.ns));
  auto mode = service::ModeFromProto(req->confirmed_mode(), "confirmed_mode");
  if (!mode.ok()) return Finish(timer, mode.status());
  f.confirmed_mode = *mode;
  if (req->principal().size() > kMaxIdBytes)
    return Finish(timer, InvalidArgument("principal: longer than 128 bytes"));
  f.principal = req->principal();
  f.at = req->at() > 0
             ? req->at()
             : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) -> Status {
                  LOCOMEM_RETURN_IF_ERROR(log.AddFeedback(f));
                  service::ToProto(f, resp);
                  return Status::Ok();
                }));
}

grpc::Status MemoryServiceImpl::ListDecisionFeedback(grpc::ServerContext* ctx,
                                                     const v1::GetStoredDecisionRequest* req,
                                                     v1::ListDecisionFeedbackResponse* resp) {
  service::RpcTimer timer(metrics_, "ListDecisionFeedback");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/ListDecisionFeedback", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  const std::string ns = NamespaceOr(req->namespace_());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckKey(ns, req->event_id()));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, ns));
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) -> Status {
                  LOCOMEM_ASSIGN_OR_RETURN(auto all, log.FeedbackOf(ns, req->event_id()));
                  for (const auto& f : all) service::ToProto(f, resp->add_feedback());
                  return Status::Ok();
                }));
}

grpc::Status MemoryServiceImpl::PutDecisionConfig(grpc::ServerContext* ctx,
                                                  const v1::PutDecisionConfigRequest* req,
                                                  v1::PutDecisionConfigResponse* /*resp*/) {
  service::RpcTimer timer(metrics_, "PutDecisionConfig");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/PutDecisionConfig", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (req->sha256().size() != 64 || req->sha256().find_first_not_of("0123456789abcdef") != std::string::npos)
    return Finish(timer, InvalidArgument("sha256: not 64 lowercase hex digits"));
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) {
                  return log.PutConfig(req->sha256(), req->body());
                }));
}

grpc::Status MemoryServiceImpl::GetDecisionConfig(grpc::ServerContext* ctx,
                                                  const v1::GetDecisionConfigRequest* req,
                                                  v1::PutDecisionConfigRequest* resp) {
  service::RpcTimer timer(metrics_, "GetDecisionConfig");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/GetDecisionConfig", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) -> Status {
                  LOCOMEM_ASSIGN_OR_RETURN(auto body, log.Config(req->sha256()));
                  resp->set_sha256(req->sha256());
                  resp->set_body(std::move(body));
                  return Status::Ok();
                }));
}

grpc::Status MemoryServiceImpl::PruneDecisionInputs(grpc::ServerContext* ctx,
                                                    const v1::PruneDecisionInputsRequest* req,
                                                    v1::PruneDecisionInputsResponse* resp) {
  service::RpcTimer timer(metrics_, "PruneDecisionInputs");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/PruneDecisionInputs", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (!(req->retention_days() >= 0) || req->max_bytes() < 0)
    return Finish(timer, InvalidArgument("retention_days and max_bytes: must not be negative"));
  memory::InputRetention retention;
  retention.retention_days = req->retention_days();
  retention.max_bytes = req->max_bytes();
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  return Finish(timer, WithDecisionLog([&](memory::DecisionLog& log) -> Status {
                  LOCOMEM_ASSIGN_OR_RETURN(auto pruned, log.PruneInputs(retention, now));
                  resp->set_by_age(pruned.by_age);
                  resp->set_by_size(pruned.by_size);
                  resp->set_bytes(pruned.bytes);
                  resp->set_kept(pruned.kept);
                  resp->set_kept_bytes(pruned.kept_bytes);
                  return Status::Ok();
                }));
}

}  // namespace locomem::memory_service
