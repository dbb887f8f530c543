// Fitted-model handlers: a model per namespace and kind, versioned by the store.
#include "locomem/service/convert.h"
#include "memory_service.h"

namespace locomem::memory_service {

grpc::Status MemoryServiceImpl::PutModel(grpc::ServerContext* ctx, const v1::PutModelRequest* req,
                                         v1::PutModelResponse* resp) {
  service::RpcTimer timer(metrics_, "PutModel");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/PutModel", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  if (!req->has_model()) return Finish(timer, InvalidArgument("model is required"));
  auto model = service::FromProto(req->model());
  if (!model.ok()) return Finish(timer, model.status());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, ValidateModelForPut(*model));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, model->ns));
  auto stored = memory_.PutModel(*model, OptionsFrom(*ctx));
  if (stored.ok()) service::ToProto(*stored, resp->mutable_model(), /*with_body=*/false);
  return Finish(timer, stored.status());
}

grpc::Status MemoryServiceImpl::GetModel(grpc::ServerContext* ctx, const v1::GetModelRequest* req,
                                         v1::GetModelResponse* resp) {
  service::RpcTimer timer(metrics_, "GetModel");
  security::Principal caller;
  LOCOMEM_ADMIT_GRPC_AS(timer, "/locomem.v1.MemoryService/GetModel", "", &caller);
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, CheckCall(*ctx));
  auto kind = service::ModelKindFromProto(req->kind());
  if (!kind.ok()) return Finish(timer, kind.status());
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, ValidateModelKey(req->namespace_(), *kind));
  LOCOMEM_RETURN_IF_ERROR_GRPC(timer, security::ServerSecurity::CheckNamespace(caller, req->namespace_()));
  auto model = memory_.GetModel(req->namespace_(), *kind, OptionsFrom(*ctx));
  if (model.ok()) service::ToProto(*model, resp->mutable_model(), /*with_body=*/true);
  return Finish(timer, model.status());
}

}  // namespace locomem::memory_service
