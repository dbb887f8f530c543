#include "locomem/rest/http_error.h"

#include <string>

#include "locomem/transport/http_status.h"

namespace locomem::rest {

void WriteHttpError(httplib::Response& res, const Status& status, double retry_after_seconds) {
  const transport::HttpError e = transport::ToHttpError(status);
  res.status = e.status;
  res.set_header(transport::kStatusHeader, e.code_name);
  if (status.code() == StatusCode::kUnauthenticated)
    res.set_header("WWW-Authenticate", "Bearer realm=\"locomem\"");
  if (retry_after_seconds > 0)
    res.set_header("Retry-After", std::to_string(security::RetryAfterSeconds(retry_after_seconds)));
  res.set_content(e.body, "application/json");
}

void WriteRefusal(httplib::Response& res, const security::Admission& refusal) {
  WriteHttpError(res, refusal.status, refusal.retry_after_seconds);
}

}  // namespace locomem::rest
