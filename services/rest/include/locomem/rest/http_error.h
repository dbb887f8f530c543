// The one writer of locomem's REST error responses.
#pragma once

#include <httplib.h>

#include "locomem/security/http_admission.h"
#include "locomem/status.h"

namespace locomem::rest {

/// Writes the REST error response for `status`: HTTP code, JSON body
/// {"error":{"code":401,"status":"UNAUTHENTICATED","message":"..."}} and the
/// X-Locomem-Status header from the one mapping (locomem/transport/http_status.h),
/// WWW-Authenticate for UNAUTHENTICATED and Retry-After when
/// `retry_after_seconds` > 0. Every REST error of locomem is written by this function.
void WriteHttpError(httplib::Response& res, const Status& status, double retry_after_seconds = 0);

/// The refusal of a security decision (401, 403, or 429 with Retry-After).
void WriteRefusal(httplib::Response& res, const security::Admission& refusal);

}  // namespace locomem::rest
