#include "locomem/service/remote_memory.h"

#include "grpc/health/v1/health.grpc.pb.h"
#include "locomem/service/convert.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::service {
namespace {

using transport::FromGrpcStatus;

/// Converts a steady-clock deadline to the system clock gRPC expects.
std::chrono::system_clock::time_point ToSystem(memory::Deadline deadline) {
  const auto left = deadline - std::chrono::steady_clock::now();
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(left);
}

}  // namespace

bool IsGrpcTargetUri(const std::string& target) {
  // The schemes of the resolvers built into gRPC 1.51 (dns is the default
  // one gRPC puts before a plain "host:port"). "localhost:50051" is not a URI:
  // its "scheme" is no resolver's.
  for (const char* scheme : {"dns:", "ipv4:", "ipv6:", "unix:", "unix-abstract:"})
    if (target.rfind(scheme, 0) == 0) return true;
  return false;
}

Status ValidateMemoryTarget(const std::string& target, const std::string& load_balancing) {
  if (!load_balancing.empty() && load_balancing != "round_robin" && load_balancing != "pick_first")
    return InvalidArgument("load_balancing: '" + load_balancing + "' is not round_robin or pick_first");
  if (IsGrpcTargetUri(target)) {
    const auto colon = target.find(':');
    if (target.find_first_not_of('/', colon + 1) == std::string::npos)
      return InvalidArgument("'" + target + "': nothing after the scheme");
    return Status::Ok();
  }
  const auto colon = target.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == target.size())
    return InvalidArgument("'" + target +
                           "' is not HOST:PORT nor a gRPC target URI (dns:///HOST:PORT, ipv4:...)");
  const std::string port = target.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) < 1 ||
      std::stoi(port) > 65535)
    return InvalidArgument("'" + target + "': port is not a number in [1, 65535]");
  return Status::Ok();
}

std::string MemoryChannelServiceConfig(const std::string& target, const std::string& load_balancing) {
  const std::string policy =
      !load_balancing.empty() ? load_balancing : (IsGrpcTargetUri(target) ? "round_robin" : "");
  if (policy == "pick_first") return R"({"loadBalancingConfig":[{"pick_first":{}}]})";
  if (policy != "round_robin") return {};
  // Client-side health checking (grpc.health.v1 Watch on each subchannel):
  // round_robin only picks replicas that report the memory service SERVING.
  return R"({"loadBalancingConfig":[{"round_robin":{}}],)"
         R"("healthCheckConfig":{"serviceName":"locomem.v1.MemoryService"}})";
}

std::shared_ptr<grpc::Channel> MakeMemoryChannel(const RemoteMemoryOptions& options) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options.max_message_bytes);
  args.SetMaxSendMessageSize(options.max_message_bytes);
  if (!options.ssl_target_name.empty()) args.SetSslTargetNameOverride(options.ssl_target_name);
  const std::string service_config = MemoryChannelServiceConfig(options.target, options.load_balancing);
  if (!service_config.empty()) {
    args.SetServiceConfigJSON(service_config);
    // The resolver returns no service config of its own (no DNS TXT lookups):
    // the one above is the channel's.
    args.SetInt(GRPC_ARG_SERVICE_CONFIG_DISABLE_RESOLUTION, 1);
  }
  auto credentials = options.credentials ? options.credentials : grpc::InsecureChannelCredentials();
  return grpc::CreateCustomChannel(options.target, credentials, args);
}

RemoteMemory::RemoteMemory(const RemoteMemoryOptions& options)
    : RemoteMemory(MakeMemoryChannel(options), options.default_timeout, options.bearer_token) {}

RemoteMemory::RemoteMemory(std::shared_ptr<grpc::Channel> channel, std::chrono::milliseconds default_timeout,
                           std::string bearer_token)
    : channel_(std::move(channel)),
      stub_(v1::MemoryService::NewStub(channel_)),
      default_timeout_(default_timeout),
      bearer_token_(std::move(bearer_token)) {}

void RemoteMemory::Prepare(grpc::ClientContext* ctx, const memory::CallOptions& opts) const {
  if (opts.deadline) {
    ctx->set_deadline(ToSystem(*opts.deadline));
  } else {
    ctx->set_deadline(std::chrono::system_clock::now() + default_timeout_);
  }
  // Per-call metadata, not call credentials: gRPC drops call credentials on
  // plaintext channels, and the memory service also checks tokens there.
  if (!bearer_token_.empty()) ctx->AddMetadata("authorization", "Bearer " + bearer_token_);
}

Status RemoteMemory::AppendStm(const std::string& session_id, const StmEntry& entry,
                               const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::AppendStmRequest req;
  req.set_session_id(session_id);
  ToProto(entry, req.mutable_entry());
  v1::AppendStmResponse resp;
  return FromGrpcStatus(stub_->AppendStm(&ctx, req, &resp));
}

Result<StmContext> RemoteMemory::GetStmContext(const std::string& session_id, std::optional<double> as_of,
                                               const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::GetStmContextRequest req;
  req.set_session_id(session_id);
  req.set_as_of(as_of.value_or(0.0));
  v1::GetStmContextResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetStmContext(&ctx, req, &resp)));
  return FromProto(resp);
}

Result<bool> RemoteMemory::ClearSession(const std::string& session_id, const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::ClearSessionRequest req;
  req.set_session_id(session_id);
  v1::ClearSessionResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->ClearSession(&ctx, req, &resp)));
  return resp.existed();
}

Result<std::vector<memory::SessionSummary>> RemoteMemory::ListSessions(const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::ListSessionsRequest req;
  v1::ListSessionsResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->ListSessions(&ctx, req, &resp)));
  std::vector<memory::SessionSummary> out;
  for (const auto& s : resp.sessions()) out.push_back(FromProto(s));
  return out;
}

Result<std::string> RemoteMemory::AddLtmEvent(const LtmEvent& event, const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::AddLtmEventRequest req;
  ToProto(event, req.mutable_event());
  v1::AddLtmEventResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->AddLtmEvent(&ctx, req, &resp)));
  return resp.id();
}

Result<std::vector<std::string>> RemoteMemory::AddLtmEvents(const std::vector<LtmEvent>& events,
                                                            const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::AddLtmEventsRequest req;
  for (const auto& e : events) ToProto(e, req.add_events());
  v1::AddLtmEventsResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->AddLtmEvents(&ctx, req, &resp)));
  return std::vector<std::string>(resp.ids().begin(), resp.ids().end());
}

Result<std::vector<LtmHit>> RemoteMemory::QueryLtm(const LtmQuery& query, const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::QueryLtmRequest req;
  ToProto(query, &req);
  v1::QueryLtmResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->QueryLtm(&ctx, req, &resp)));
  std::vector<LtmHit> hits;
  for (const auto& h : resp.hits()) {
    LOCOMEM_ASSIGN_OR_RETURN(auto hit, FromProto(h));
    hits.push_back(std::move(hit));
  }
  return hits;
}

Result<memory::MaintenanceReport> RemoteMemory::RunMaintenance(std::optional<double> as_of,
                                                               const std::string& ns,
                                                               const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::RunMaintenanceRequest req;
  req.set_as_of(as_of.value_or(0.0));
  req.set_namespace_(ns);
  v1::RunMaintenanceResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->RunMaintenance(&ctx, req, &resp)));
  return memory::MaintenanceReport{resp.decayed(), resp.pruned()};
}

Result<std::vector<memory::NamespaceStats>> RemoteMemory::GetLtmStats(const std::string& ns,
                                                                      const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::GetLtmStatsRequest req;
  req.set_namespace_(ns);
  v1::GetLtmStatsResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetLtmStats(&ctx, req, &resp)));
  std::vector<memory::NamespaceStats> out;
  for (const auto& s : resp.namespaces()) out.push_back(FromProto(s));
  return out;
}

Status RemoteMemory::DeleteLtmEvent(const std::string& id, const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::DeleteLtmEventRequest req;
  req.set_id(id);
  v1::DeleteLtmEventResponse resp;
  return FromGrpcStatus(stub_->DeleteLtmEvent(&ctx, req, &resp));
}

Result<LtmEvent> RemoteMemory::LabelLtmEvent(const std::string& id, Mode confirmed_mode,
                                             const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::LabelLtmEventRequest req;
  req.set_id(id);
  req.set_confirmed_mode(ToProto(confirmed_mode));
  v1::LabelLtmEventResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->LabelLtmEvent(&ctx, req, &resp)));
  return FromProto(resp.event());
}

Result<LtmEvent> RemoteMemory::GetLtmEvent(const std::string& id, const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::GetLtmEventRequest req;
  req.set_id(id);
  v1::GetLtmEventResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetLtmEvent(&ctx, req, &resp)));
  return FromProto(resp.event());
}

Result<StoredModel> RemoteMemory::PutModel(const StoredModel& model, const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::PutModelRequest req;
  ToProto(model, req.mutable_model());
  v1::PutModelResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->PutModel(&ctx, req, &resp)));
  LOCOMEM_ASSIGN_OR_RETURN(StoredModel stored, FromProto(resp.model()));
  stored.body = model.body;
  return stored;
}

Result<StoredModel> RemoteMemory::GetModel(const std::string& ns, ModelKind kind,
                                           const memory::CallOptions& opts) {
  grpc::ClientContext ctx;
  Prepare(&ctx, opts);
  v1::GetModelRequest req;
  req.set_namespace_(ns);
  req.set_kind(ToProto(kind));
  v1::GetModelResponse resp;
  LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetModel(&ctx, req, &resp)));
  return FromProto(resp.model());
}

bool RemoteMemory::Reachable() {
  // A READY channel is not proof: a hung (e.g. SIGSTOP'd) server keeps its
  // TCP connection, so only an answered health check counts.
  (void)channel_->GetState(/*try_to_connect=*/true);
  auto health = grpc::health::v1::Health::NewStub(channel_);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  const grpc::Status s = health->Check(&ctx, req, &resp);
  return s.ok() && resp.status() == grpc::health::v1::HealthCheckResponse::SERVING;
}

}  // namespace locomem::service
