// The one mapping from locomem::Status to transports: gRPC status (1:1, the
// codes are gRPC's canonical codes) and HTTP status + JSON error body.
//
// HTTP table (documented in docs/API.md, REST):
//   OK 200 | INVALID_ARGUMENT 400 | FAILED_PRECONDITION 400 | OUT_OF_RANGE 400
//   UNAUTHENTICATED 401 | PERMISSION_DENIED 403 | NOT_FOUND 404
//   ALREADY_EXISTS 409 | ABORTED 409 | RESOURCE_EXHAUSTED 429
//   RESOURCE_EXHAUSTED with reason kPayloadTooLarge 413
//   CANCELLED 499 | UNKNOWN/INTERNAL/DATA_LOSS 500 | UNIMPLEMENTED 501
//   UNAVAILABLE 503 | DEADLINE_EXCEEDED 504
// gRPC has no such distinction: a payload too large is RESOURCE_EXHAUSTED there.
#pragma once

#include <grpcpp/support/status.h>

#include <string>

#include "locomem/status.h"

namespace locomem::service {

grpc::Status ToGrpcStatus(const Status& status);
Status FromGrpcStatus(const grpc::Status& status);

/// HTTP status code for a Status code (table above, without reasons).
int HttpStatusFor(StatusCode code);
/// HTTP status code for a Status: its code, refined by its reason (413 for a payload too large).
int HttpStatusFor(const Status& status);

/// {"error":{"code":<http>,"status":"<NAME>","message":"..."}}
std::string ErrorJson(const Status& status);

}  // namespace locomem::service
