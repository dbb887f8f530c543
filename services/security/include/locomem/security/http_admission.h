// The REST checks of ServerSecurity as decisions: security says who the
// caller is, or why the request is refused and when it may come back; the
// REST transport (locomem/rest/http_guard.h) writes the answer.
//
// A request is admitted in two steps, each done once:
//  1. AdmitHttpRequest, from the headers alone (before any body is read):
//     the route's capability (access_policy.h; route keys are
//     "METHOD /path"), the token or client certificate, the role, and the
//     per-client rate limit;
//  2. AdmitSession, for the caller of step 1 once the handler knows the
//     session: the principal's session patterns and the per-session limit.
//
// Thread safety: the functions are safe to call from httplib's worker threads.
#pragma once

#include <httplib.h>

#include <string_view>
#include <utility>

#include "locomem/security/server_security.h"
#include "locomem/status.h"

namespace locomem::security {

/// A security decision on one request: the admitted caller, or the refusal.
struct Admission {
  /// OK when admitted; else UNAUTHENTICATED, PERMISSION_DENIED or
  /// RESOURCE_EXHAUSTED (a rate limit) saying why.
  Status status;
  Principal principal;             ///< the caller (admitted only)
  double retry_after_seconds = 0;  ///< > 0 for a rate limit: when a retry may pass

  [[nodiscard]] bool admitted() const { return status.ok(); }
  static Admission Of(Principal principal) { return {Status::Ok(), std::move(principal), 0}; }
  static Admission Refused(Status status, double retry_after_seconds = 0) {
    return {std::move(status), Principal{}, retry_after_seconds};
  }
};

/// Step 1: the caller of a request from its headers, its route's role and
/// the per-client rate limit. A public route admits the anonymous caller.
Admission AdmitHttpRequest(const ServerSecurity& security, const httplib::Request& req);

/// Step 2: `caller` (admitted by step 1) may use `session_id` (its session
/// patterns) and the session's bucket has a token. An empty id passes.
/// Returns the caller when admitted. Transport-independent.
Admission AdmitSession(const ServerSecurity& security, Principal caller, std::string_view session_id);

}  // namespace locomem::security
