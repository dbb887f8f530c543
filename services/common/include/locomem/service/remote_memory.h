// RemoteMemory: the MemoryBackend over locomem-memory's gRPC MemoryService.
//
// Every call carries a deadline: CallOptions::deadline when given, otherwise
// now + default_timeout. Transport errors come back as Status with the gRPC
// code (UNAVAILABLE when the service is down, DEADLINE_EXCEEDED on timeout).
// Message size limits are raised on the channel (embeddings of large batches
// exceed gRPC's 4 MiB default). With a bearer token every call carries
// "authorization: Bearer <token>" (the memory service's access control, see
// docs/SECURITY.md); TLS comes with the credentials. ConnectRemoteMemory()
// (remote_memory_config.h) builds both from the prediction config.
//
// Several memory replicas: `target` is any gRPC target. A plain "host:port"
// connects as gRPC does by default (pick_first over what the name resolves
// to). A target URI -- "dns:///memory:50051" (every A/AAAA record),
// "ipv4:10.0.0.1:50051,10.0.0.2:50051", "ipv6:[::1]:50051", "unix:/path" --
// gets gRPC's round_robin policy through the channel's service config, with
// client-side health checking of locomem.v1.MemoryService: a replica whose
// health says NOT_SERVING (e.g. LTM behind PostgreSQL past
// ltm.postgres.max_lag_seconds) or whose connection fails gets no calls until
// it is SERVING again. `load_balancing` overrides the policy for either form.
//
// Thread safety: all methods may be called concurrently (gRPC stubs are).
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

#include "locomem/memory/memory_backend.h"
#include "locomem/v1/memory.grpc.pb.h"

namespace locomem::service {

struct RemoteMemoryOptions {
  std::string target;  ///< "host:port" or a gRPC target URI (see above)
  /// "round_robin", "pick_first", or "" = round_robin for a target URI,
  /// gRPC's default (pick_first, no service config) for "host:port".
  std::string load_balancing;
  std::chrono::milliseconds default_timeout{2000};
  int max_message_bytes = 64 * 1024 * 1024;
  /// Credentials for the channel; null = insecure (loopback / trusted network).
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  /// TLS: the name to verify in the server certificate instead of the host of `target` ("" = host).
  std::string ssl_target_name;
  /// API token sent with every call ("" = none). Never logged.
  std::string bearer_token;
};

class RemoteMemory final : public memory::MemoryBackend {
 public:
  explicit RemoteMemory(const RemoteMemoryOptions& options);
  /// Uses an existing channel (shared with other stubs); `bearer_token` as in the options.
  RemoteMemory(std::shared_ptr<grpc::Channel> channel, std::chrono::milliseconds default_timeout,
               std::string bearer_token = {});

  Status AppendStm(const std::string& session_id, const StmEntry& entry,
                   const memory::CallOptions& opts = {}) override;
  Result<StmContext> GetStmContext(const std::string& session_id, std::optional<double> as_of,
                                   const memory::CallOptions& opts = {}) override;
  Result<bool> ClearSession(const std::string& session_id, const memory::CallOptions& opts = {}) override;
  Result<std::vector<memory::SessionSummary>> ListSessions(const memory::CallOptions& opts = {}) override;

  Result<std::string> AddLtmEvent(const LtmEvent& event, const memory::CallOptions& opts = {}) override;
  Result<std::vector<std::string>> AddLtmEvents(const std::vector<LtmEvent>& events,
                                                const memory::CallOptions& opts = {}) override;
  Result<std::vector<LtmHit>> QueryLtm(const LtmQuery& query, const memory::CallOptions& opts = {}) override;
  Result<memory::MaintenanceReport> RunMaintenance(std::optional<double> as_of, const std::string& ns,
                                                   const memory::CallOptions& opts = {}) override;
  Result<std::vector<memory::NamespaceStats>> GetLtmStats(const std::string& ns,
                                                          const memory::CallOptions& opts = {}) override;
  Status DeleteLtmEvent(const std::string& id, const memory::CallOptions& opts = {}) override;
  Result<LtmEvent> LabelLtmEvent(const std::string& id, Mode confirmed_mode,
                                 const memory::CallOptions& opts = {}) override;
  Result<LtmEvent> GetLtmEvent(const std::string& id, const memory::CallOptions& opts = {}) override;
  /// The body is sent once: the service's answer does not echo it, the
  /// returned model carries the caller's.
  Result<StoredModel> PutModel(const StoredModel& model, const memory::CallOptions& opts = {}) override;
  Result<StoredModel> GetModel(const std::string& ns, ModelKind kind,
                               const memory::CallOptions& opts = {}) override;

  /// True when the channel is READY, or a health check answers SERVING within 300 ms.
  bool Reachable() override;

  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  /// The stub and the per-call setup (deadline, token) the other clients of
  /// this memory service share (remote_decisions.h).
  v1::MemoryService::Stub& stub() const { return *stub_; }
  void Prepare(grpc::ClientContext* ctx, const memory::CallOptions& opts) const;

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::MemoryService::Stub> stub_;
  std::chrono::milliseconds default_timeout_;
  std::string bearer_token_;
};

/// A channel to options.target with raised message limits, the credentials
/// (null = insecure), the TLS name override and the load-balancing service
/// config of MemoryChannelServiceConfig().
std::shared_ptr<grpc::Channel> MakeMemoryChannel(const RemoteMemoryOptions& options);

/// True when `target` starts with a gRPC resolver scheme this build knows
/// (dns:, ipv4:, ipv6:, unix:, unix-abstract:), i.e. it is not "host:port".
bool IsGrpcTargetUri(const std::string& target);

/// Checks `load_balancing` ("", "round_robin", "pick_first") and the shape of
/// `target`: a target URI needs something after its scheme, anything else
/// must be HOST:PORT with a port in [1, 65535]. INVALID_ARGUMENT otherwise.
Status ValidateMemoryTarget(const std::string& target, const std::string& load_balancing);

/// The service config JSON for the channel ("" = none: gRPC's defaults):
/// round_robin with health checking of locomem.v1.MemoryService, or pick_first.
std::string MemoryChannelServiceConfig(const std::string& target, const std::string& load_balancing);

}  // namespace locomem::service
