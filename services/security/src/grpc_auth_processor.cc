#include "grpc_auth_processor.h"

#include "locomem/security/server_security.h"
#include "locomem/security/tls.h"

namespace locomem::security {

grpc::Status TokenAuthProcessor::Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                                         OutputMetadata* consumed_auth_metadata,
                                         OutputMetadata* /*response*/) {
  // gRPC core hands the processor the request headers including ":path".
  std::string method;
  if (auto it = auth_metadata.find(":path"); it != auth_metadata.end()) {
    method.assign(it->second.data(), it->second.size());
  }
  if (method.empty()) return {grpc::StatusCode::INTERNAL, "request without :path"};
  if (security_->grpc_policy().Required(method) == Role::kPublic) return grpc::Status::OK;

  std::string authorization;
  if (auto it = auth_metadata.find("authorization"); it != auth_metadata.end()) {
    authorization.assign(it->second.data(), it->second.size());
    // Consumed: the token never reaches handler-visible metadata (or its logs).
    consumed_auth_metadata->insert({"authorization", authorization});
  }
  auto principal = security_->Authenticate(authorization, GrpcPeerIdentities(*context));
  if (!principal.ok()) return ToGrpcStatus(principal.status());
  if (Status allowed = security_->grpc_policy().Check(*principal, method); !allowed.ok())
    return ToGrpcStatus(allowed);

  context->AddProperty(kPrincipalProperty, principal->name);
  context->AddProperty(kRoleProperty, std::string(RoleName(principal->role)));
  if (!principal->client_identity.empty())
    context->AddProperty(kClientIdentityProperty, principal->client_identity);
  for (const auto& p : principal->session_patterns) context->AddProperty(kSessionPatternProperty, p);
  return grpc::Status::OK;
}

}  // namespace locomem::security
