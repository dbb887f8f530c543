// locomem::Status -> HTTP: the status code and the one JSON error body that
// every REST error of locomem is answered with (the gateway's own errors, the
// errors httplib raises, the security guard's refusals, the connection
// guard's canned 408/503).
//
// The HTTP status is the code's, refined by the reason (docs/API.md, REST):
//   OK 200 | INVALID_ARGUMENT, FAILED_PRECONDITION, OUT_OF_RANGE 400
//   INVALID_ARGUMENT + kUriTooLong 414 | + kUnsupportedMediaType 415 | + kRangeNotSatisfiable 416
//   UNAUTHENTICATED 401 | PERMISSION_DENIED 403 | NOT_FOUND 404
//   ALREADY_EXISTS, ABORTED 409 | RESOURCE_EXHAUSTED 429 | + kPayloadTooLarge 413 | + kOverloaded 503
//   CANCELLED 499 | UNKNOWN, INTERNAL, DATA_LOSS 500 | UNIMPLEMENTED 501
//   UNAVAILABLE 503 | DEADLINE_EXCEEDED 504 | + kRequestTimeout 408
// There is deliberately no HTTP -> Status direction: a Status is built where
// the cause is known, never guessed from a status number.
#pragma once

#include <string>

#include "locomem/status.h"

namespace locomem::transport {

/// Response header that carries the canonical code name of an error response
/// (the access log counts errors by it).
inline constexpr const char* kStatusHeader = "X-Locomem-Status";

/// HTTP status code for a Status (table above).
int HttpStatusFor(const Status& status);

/// {"error":{"code":<http>,"status":"<CODE NAME>","message":"..."}}, with
/// "reason":"<REASON NAME>" inside "error" when the Status has a reason.
std::string ErrorJson(const Status& status);

/// Everything a REST error response is made of.
struct HttpError {
  int status = 500;       ///< HttpStatusFor(status)
  std::string code_name;  ///< StatusCodeName(code), for kStatusHeader
  std::string body;       ///< ErrorJson(status), application/json
};
HttpError ToHttpError(const Status& status);

}  // namespace locomem::transport
