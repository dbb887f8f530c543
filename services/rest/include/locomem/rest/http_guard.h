// HttpGuard: admits the requests of a cpp-httplib server through
// ServerSecurity's decisions (locomem/security/http_admission.h) and writes
// their refusals (http_error.h). Each request is authenticated once.
//
//   LOCOMEM_ASSIGN_OR_RETURN(auto http, security::MakeGuardedHttpServer(cfg.tls, limits));
//   rest::HttpGuard guard(*http, sec);
//   guard.Post("/v1/predict", [](const httplib::Request& req, httplib::Response& res,
//                                const httplib::ContentReader& body, const rest::Caller& caller) {
//     ... read `body`, parse the session_id ...
//     if (!caller.AdmitSession(session_id, res)) return;  // 403/429 written
//     ... caller.principal() ...
//   });
//   http->Get("/healthz", ...);  // a plain route: admitted by the guard's pre-routing check
//
// Where the check runs:
//  * a route registered here: its wrapper admits the request from the
//    headers (security::AdmitHttpRequest) before the body is read (POST and
//    DELETE routes take a ContentReader), then calls the handler with the
//    caller;
//  * every other request (plain routes, unknown paths): the pre-routing
//    handler admits it from the headers, before routing;
//  * "Expect: 100-continue": the same header check answers it, so that the
//    client learns of a refusal instead of being asked for the body.
// A refused request with a body gets `Connection: close`: its bytes are
// never read (the guarded listeners drain what was sent meanwhile).
//
// Register every route before the server listens. The guard object may go
// out of scope once the routes are registered: the server's handlers share
// its state. Without a ServerSecurity (null) nothing is checked and the
// handlers get a caller without a principal.
#pragma once

#include <httplib.h>

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "locomem/security/http_admission.h"
#include "locomem/security/server_security.h"

namespace locomem::rest {

/// The admitted caller of a guarded route.
class Caller {
 public:
  Caller(std::shared_ptr<const security::ServerSecurity> security,
         std::shared_ptr<const security::Principal> principal)
      : security_(std::move(security)), principal_(std::move(principal)) {}

  /// Who called; null when the server runs without security.
  [[nodiscard]] const std::shared_ptr<const security::Principal>& principal() const { return principal_; }

  /// The session step (security::AdmitSession) once the handler knows the
  /// session: false with the refusal (403/429) written to `res`.
  bool AdmitSession(std::string_view session_id, httplib::Response& res) const;

 private:
  std::shared_ptr<const security::ServerSecurity> security_;
  std::shared_ptr<const security::Principal> principal_;
};

/// A guarded route without a body (GET).
using GuardedHandler = std::function<void(const httplib::Request&, httplib::Response&, const Caller&)>;
/// A guarded route whose body is read by the handler, after admission.
using GuardedBodyHandler = std::function<void(const httplib::Request&, httplib::Response&,
                                              const httplib::ContentReader&, const Caller&)>;

class HttpGuard {
 public:
  /// Installs the pre-routing and "Expect: 100-continue" checks on `server`.
  HttpGuard(httplib::Server& server, std::shared_ptr<const security::ServerSecurity> security);

  HttpGuard& Get(const std::string& pattern, GuardedHandler handler);
  /// A body the handler does not read is drained, so the connection can carry the next request.
  HttpGuard& Delete(const std::string& pattern, GuardedHandler handler);
  HttpGuard& Post(const std::string& pattern, GuardedBodyHandler handler);

  struct State;  ///< shared with the server's handlers

 private:
  httplib::Server& server_;
  std::shared_ptr<State> state_;
};

/// True when the request has a body (Content-Length > 0 or chunked).
bool RequestCarriesBody(const httplib::Request& req);

}  // namespace locomem::rest
