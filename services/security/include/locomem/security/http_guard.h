// REST adapters of ServerSecurity for cpp-httplib servers.
//
// Integration (exact calls):
//
//   LOCOMEM_ASSIGN_OR_RETURN(auto http, security::MakeHttpServer(cfg.security.tls));  // TLS-aware factory
//   security::InstallHttpGuard(*http, sec);  // pre-routing: 401/403/429 before any body is read
//   http->Post("/v1/predict", [&](const httplib::Request& req, httplib::Response& res) {
//     ... parse the body to get session_id ...
//     if (!security::AdmitHttpSession(*sec, req, res, session_id)) return;  // 403/429 filled in
//     ...
//   });
//
// An application that needs its own pre-routing handler passes it as `next`
// to InstallHttpGuard (it runs only for admitted requests). Route keys are "METHOD /path" (see
// access_policy.h). Errors use the project's JSON shape
// {"error":{"code":401,"status":"UNAUTHENTICATED","message":"..."}}; 401 adds
// "WWW-Authenticate: Bearer", 429 adds "Retry-After: <seconds>".
//
// Thread safety: the functions are safe to call from httplib's worker threads.
#pragma once

#include <httplib.h>

#include <memory>
#include <string_view>

#include "locomem/security/server_security.h"

namespace locomem::security {

/// Authenticates the request, checks its route's role and the per-client
/// rate limit. Handled (response filled) when refused, Unhandled otherwise.
httplib::Server::HandlerResponse CheckHttpRequest(const ServerSecurity& security, const httplib::Request& req,
                                                  httplib::Response& res);

/// True when the request has a body (Content-Length > 0 or chunked).
bool RequestCarriesBody(const httplib::Request& req);

/// Sets the server's pre-routing handler to CheckHttpRequest followed by
/// `next`: every request is authenticated from its headers before its body
/// is read, and a refused one gets its 401/403/429 at once (with
/// `Connection: close` when a body was announced: its bytes are never read).
/// The same check answers "Expect: 100-continue". Handlers then only need
/// AdmitHttpSession() once they know the session. `security` is kept alive
/// by the handlers.
void InstallHttpGuard(httplib::Server& server, std::shared_ptr<const ServerSecurity> security,
                      httplib::Server::HandlerWithResponse next = nullptr);

/// Session checks for a request already admitted by the guard: the session
/// must match the caller's patterns (403) and its bucket must have a token
/// (429). Returns false with the response filled when refused. On success
/// and when `principal` is non-null it receives the caller (its namespace
/// patterns are checked by the handler once it knows the namespace).
bool AdmitHttpSession(const ServerSecurity& security, const httplib::Request& req, httplib::Response& res,
                      std::string_view session_id, Principal* principal = nullptr);

/// Writes the REST error response for `status`: HTTP code, JSON body and the
/// X-Locomem-Status header from the one mapping (locomem/transport/http_status.h),
/// WWW-Authenticate for UNAUTHENTICATED and Retry-After when `retry_after_seconds` > 0.
/// Every REST error of locomem is written by this function.
void WriteHttpError(httplib::Response& res, const Status& status, double retry_after_seconds = 0);

}  // namespace locomem::security
