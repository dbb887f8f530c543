// locomem::Status <-> grpc::Status: the codes are gRPC's canonical codes, so
// the mapping is 1:1 on the code and keeps the message. A StatusReason has no
// gRPC form (a payload too large is RESOURCE_EXHAUSTED there) and is dropped.
//
// Every gRPC server, client and security check of locomem builds and reads
// grpc::Status through these two functions only.
#pragma once

#include <grpcpp/support/status.h>

#include "locomem/status.h"

namespace locomem::transport {

/// The grpc::Status with the same code and message (grpc::Status::OK for OK).
grpc::Status ToGrpcStatus(const Status& status);
/// The Status with the same code and message; a code outside gRPC's canonical
/// range (a non-conforming peer) becomes UNKNOWN.
Status FromGrpcStatus(const grpc::Status& status);

}  // namespace locomem::transport
