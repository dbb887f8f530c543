// LTM handlers.
#include "locomem/service/convert.h"
#include "memory_service.h"

namespace locomem::memory_service {

grpc::Status MemoryServiceImpl::AddLtmEvent(grpc::ServerContext* ctx, const v1::AddLtmEventRequest* req,
                                            v1::AddLtmEventResponse* resp) {
  service::RpcTimer timer(metrics_, "AddLtmEvent");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/AddLtmEvent", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (!req->has_event()) return Finish(timer, InvalidArgument("event is required"));
  auto event = service::FromProto(req->event());
  if (!event.ok()) return Finish(timer, event.status());
  if (req->has_decision()) return Finish(timer, AddEventWithDecision(caller, *event, req->decision(), resp));
  auto id = memory_.AddLtmEvent(*event, OptionsFrom(*ctx));
  if (id.ok()) resp->set_id(*id);
  return Finish(timer, id.status());
}

grpc::Status MemoryServiceImpl::AddLtmEvents(grpc::ServerContext* ctx, const v1::AddLtmEventsRequest* req,
                                             v1::AddLtmEventsResponse* resp) {
  service::RpcTimer timer(metrics_, "AddLtmEvents");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/AddLtmEvents", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  std::vector<LtmEvent> events;
  events.reserve(static_cast<std::size_t>(req->events_size()));
  for (int i = 0; i < req->events_size(); ++i) {
    auto event = service::FromProto(req->events(i));
    if (!event.ok()) return Finish(timer, event.status().WithContext("events[" + std::to_string(i) + "]"));
    events.push_back(std::move(*event));
  }
  auto ids = memory_.AddLtmEvents(events, OptionsFrom(*ctx));
  if (ids.ok()) {
    for (const auto& id : *ids) resp->add_ids(id);
  }
  return Finish(timer, ids.status());
}

grpc::Status MemoryServiceImpl::QueryLtm(grpc::ServerContext* ctx, const v1::QueryLtmRequest* req,
                                         v1::QueryLtmResponse* resp) {
  service::RpcTimer timer(metrics_, "QueryLtm");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/QueryLtm", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  auto hits = memory_.QueryLtm(service::FromProto(*req), OptionsFrom(*ctx));
  if (hits.ok()) {
    for (const auto& h : *hits) service::ToProto(h, resp->add_hits(), /*with_embeddings=*/false);
  }
  return Finish(timer, hits.status());
}

grpc::Status MemoryServiceImpl::RunMaintenance(grpc::ServerContext* ctx, const v1::RunMaintenanceRequest* req,
                                               v1::RunMaintenanceResponse* resp) {
  service::RpcTimer timer(metrics_, "RunMaintenance");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/RunMaintenance", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  std::optional<double> as_of;
  if (req->as_of() != 0.0) as_of = req->as_of();
  auto report = memory_.RunMaintenance(as_of, req->namespace_(), OptionsFrom(*ctx));
  if (report.ok()) {
    resp->set_decayed(report->decayed);
    resp->set_pruned(report->pruned);
  }
  return Finish(timer, report.status());
}

grpc::Status MemoryServiceImpl::GetLtmStats(grpc::ServerContext* ctx, const v1::GetLtmStatsRequest* req,
                                            v1::GetLtmStatsResponse* resp) {
  service::RpcTimer timer(metrics_, "GetLtmStats");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/GetLtmStats", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  auto stats = memory_.GetLtmStats(req->namespace_(), OptionsFrom(*ctx));
  if (stats.ok()) {
    for (const auto& s : *stats) service::ToProto(s, resp->add_namespaces());
    resp->set_index_kind(std::string(memory::IndexKindName(memory_.ltm().index_kind())));
  }
  return Finish(timer, stats.status());
}

grpc::Status MemoryServiceImpl::DeleteLtmEvent(grpc::ServerContext* ctx, const v1::DeleteLtmEventRequest* req,
                                               v1::DeleteLtmEventResponse* /*resp*/) {
  service::RpcTimer timer(metrics_, "DeleteLtmEvent");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/DeleteLtmEvent", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (req->id().empty()) return Finish(timer, InvalidArgument("id is required"));
  return Finish(timer, memory_.DeleteLtmEvent(req->id(), OptionsFrom(*ctx)));
}

grpc::Status MemoryServiceImpl::LabelLtmEvent(grpc::ServerContext* ctx, const v1::LabelLtmEventRequest* req,
                                              v1::LabelLtmEventResponse* resp) {
  service::RpcTimer timer(metrics_, "LabelLtmEvent");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/LabelLtmEvent", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (req->id().empty()) return Finish(timer, InvalidArgument("id is required"));
  auto mode = service::ModeFromProto(req->confirmed_mode(), "confirmed_mode");
  if (!mode.ok()) return Finish(timer, mode.status());
  auto event = memory_.LabelLtmEvent(req->id(), *mode, OptionsFrom(*ctx));
  if (event.ok()) service::ToProto(*event, resp->mutable_event(), /*with_embeddings=*/false);
  return Finish(timer, event.status());
}

grpc::Status MemoryServiceImpl::GetLtmEvent(grpc::ServerContext* ctx, const v1::GetLtmEventRequest* req,
                                            v1::GetLtmEventResponse* resp) {
  service::RpcTimer timer(metrics_, "GetLtmEvent");
  LOCOMEM_ADMIT_GRPC(timer, "/locomem.v1.MemoryService/GetLtmEvent", "");
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (req->id().empty()) return Finish(timer, InvalidArgument("id is required"));
  auto event = memory_.GetLtmEvent(req->id(), OptionsFrom(*ctx));
  if (event.ok()) service::ToProto(*event, resp->mutable_event(), /*with_embeddings=*/true);
  return Finish(timer, event.status());
}

}  // namespace locomem::memory_service
