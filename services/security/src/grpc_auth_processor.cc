#include "grpc_auth_processor.h"

#include "locomem/security/server_security.h"
#include "locomem/security/tls.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::security {

using transport::ToGrpcStatus;

grpc::Status TokenAuthProcessor::Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                                         OutputMetadata* /*consumed*/, OutputMetadata* /*response*/) {
  // gRPC core hands the processor the request headers including ":path".
  std::string method;
  if (auto it = auth_metadata.find(":path"); it != auth_metadata.end()) {
    method.assign(it->second.data(), it->second.size());
  }
  if (method.empty()) return ToGrpcStatus(Internal("request without :path"));
  if (security_->grpc_policy().Required(method) == Capability::kPublic) return grpc::Status::OK;

  if (Status single = ServerSecurity::CheckSingleAuthorization(auth_metadata.count("authorization"));
      !single.ok())
    return ToGrpcStatus(single);
  std::string authorization;
  if (auto it = auth_metadata.find("authorization"); it != auth_metadata.end()) {
    authorization.assign(it->second.data(), it->second.size());
  }
  // The metadata is deliberately not consumed and nothing is added to the auth
  // context: in gRPC 1.51 that context belongs to the connection (shared by
  // concurrent calls), so Admit() authenticates each call again from its own
  // metadata.
  auto principal = security_->Authenticate(authorization, GrpcPeerIdentities(*context));
  if (!principal.ok()) return ToGrpcStatus(principal.status());
  return ToGrpcStatus(security_->grpc_policy().Check(*principal, method));
}

}  // namespace locomem::security
