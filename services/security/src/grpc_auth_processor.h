// Internal: the AuthMetadataProcessor that rejects unauthenticated and
// under-privileged gRPC calls before the server dispatches them.
#pragma once

#include <grpcpp/security/auth_metadata_processor.h>

#include <memory>

namespace locomem::security {

class ServerSecurity;

/// Non-blocking (runs inline on the gRPC thread; work is a hash and a map
/// lookup). Holds a non-owning pointer: the ServerSecurity outlives the server.
class TokenAuthProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit TokenAuthProcessor(const ServerSecurity* security) : security_(security) {}
  bool IsBlocking() const override { return false; }
  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed_auth_metadata, OutputMetadata* response_metadata) override;

 private:
  const ServerSecurity* security_;
};

}  // namespace locomem::security
