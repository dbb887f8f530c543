#include "locomem/transport/http_status.h"

#include <nlohmann/json.hpp>

namespace locomem::transport {
namespace {

int HttpStatusForCode(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return 200;
    case StatusCode::kInvalidArgument:
    case StatusCode::kFailedPrecondition:
    case StatusCode::kOutOfRange:
      return 400;
    case StatusCode::kUnauthenticated:
      return 401;
    case StatusCode::kPermissionDenied:
      return 403;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kAlreadyExists:
    case StatusCode::kAborted:
      return 409;
    case StatusCode::kResourceExhausted:
      return 429;
    case StatusCode::kCancelled:
      return 499;
    case StatusCode::kUnimplemented:
      return 501;
    case StatusCode::kUnavailable:
      return 503;
    case StatusCode::kDeadlineExceeded:
      return 504;
    case StatusCode::kUnknown:
    case StatusCode::kInternal:
    case StatusCode::kDataLoss:
      return 500;
  }
  return 500;
}

}  // namespace

int HttpStatusFor(const Status& status) {
  // A reason refines its own code only: under another code it is ignored.
  switch (status.reason()) {
    case StatusReason::kPayloadTooLarge:
      if (status.code() == StatusCode::kResourceExhausted) return 413;
      break;
    case StatusReason::kUnsupportedMediaType:
      if (status.code() == StatusCode::kInvalidArgument) return 415;
      break;
    case StatusReason::kUriTooLong:
      if (status.code() == StatusCode::kInvalidArgument) return 414;
      break;
    case StatusReason::kRangeNotSatisfiable:
      if (status.code() == StatusCode::kInvalidArgument) return 416;
      break;
    case StatusReason::kRequestTimeout:
      if (status.code() == StatusCode::kDeadlineExceeded) return 408;
      break;
    case StatusReason::kOverloaded:
      if (status.code() == StatusCode::kResourceExhausted) return 503;
      break;
    case StatusReason::kNone:
      break;
  }
  return HttpStatusForCode(status.code());
}

std::string ErrorJson(const Status& status) {
  nlohmann::json j;
  j["error"]["code"] = HttpStatusFor(status);
  j["error"]["status"] = std::string(StatusCodeName(status.code()));
  j["error"]["message"] = status.message();
  if (status.reason() != StatusReason::kNone)
    j["error"]["reason"] = std::string(StatusReasonName(status.reason()));
  // Messages may echo client input (a field name, a value): invalid UTF-8 in
  // it must not turn the error response itself into an exception.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

HttpError ToHttpError(const Status& status) {
  return {HttpStatusFor(status), std::string(StatusCodeName(status.code())), ErrorJson(status)};
}

}  // namespace locomem::transport
