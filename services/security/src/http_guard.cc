#include "locomem/security/http_guard.h"

#include <cstdlib>
#include <string>

#include "locomem/security/tls.h"
#include "locomem/transport/http_status.h"

namespace locomem::security {
namespace {

Result<Principal> HttpPrincipal(const ServerSecurity& security, const httplib::Request& req) {
  LOCOMEM_RETURN_IF_ERROR(
      ServerSecurity::CheckSingleAuthorization(req.get_header_value_count("Authorization")));
  return security.Authenticate(req.get_header_value("Authorization"), HttpPeerIdentities(req));
}

}  // namespace

void WriteHttpError(httplib::Response& res, const Status& status, double retry_after_seconds) {
  const transport::HttpError e = transport::ToHttpError(status);
  res.status = e.status;
  res.set_header(transport::kStatusHeader, e.code_name);
  if (status.code() == StatusCode::kUnauthenticated)
    res.set_header("WWW-Authenticate", "Bearer realm=\"locomem\"");
  if (retry_after_seconds > 0)
    res.set_header("Retry-After", std::to_string(RetryAfterSeconds(retry_after_seconds)));
  res.set_content(e.body, "application/json");
}

httplib::Server::HandlerResponse CheckHttpRequest(const ServerSecurity& security, const httplib::Request& req,
                                                  httplib::Response& res) {
  const std::string route = req.method + " " + req.path;
  const Capability need = security.http_policy().Required(route);
  Principal principal;
  if (need == Capability::kPublic) {
    const auto ids = HttpPeerIdentities(req);
    principal = Principal{"anonymous", Role::kPublic, ids.empty() ? "" : ids.front(), {}, {}};
  } else {
    auto authenticated = HttpPrincipal(security, req);
    if (!authenticated.ok()) {
      WriteHttpError(res, authenticated.status());
      return httplib::Server::HandlerResponse::Handled;
    }
    principal = std::move(*authenticated);
    if (Status s = security.http_policy().Check(principal, route); !s.ok()) {
      WriteHttpError(res, s);
      return httplib::Server::HandlerResponse::Handled;
    }
  }
  if (RateDecision d = security.LimitClient(principal, req.remote_addr); !d.allowed) {
    WriteHttpError(
        res,
        ResourceExhausted(security.LimitMessage("client '" + principal.name + "'",
                                                security.config().client_rate, d.retry_after_seconds)),
        d.retry_after_seconds);
    return httplib::Server::HandlerResponse::Handled;
  }
  return httplib::Server::HandlerResponse::Unhandled;
}

bool RequestCarriesBody(const httplib::Request& req) {
  if (req.has_header("Transfer-Encoding")) return true;
  const std::string length = req.get_header_value("Content-Length");
  return !length.empty() && std::strtoull(length.c_str(), nullptr, 10) > 0;
}

void InstallHttpGuard(httplib::Server& server, std::shared_ptr<const ServerSecurity> security,
                      httplib::Server::HandlerWithResponse next) {
  // A client that announces its body with "Expect: 100-continue" learns of
  // a refusal instead of being asked for the body.
  server.set_expect_100_continue_handler([security](const httplib::Request& req, httplib::Response& res) {
    if (CheckHttpRequest(*security, req, res) == httplib::Server::HandlerResponse::Handled) {
      res.set_header("Connection", "close");
      return res.status;
    }
    return 100;
  });
  server.set_pre_routing_handler([security = std::move(security), next = std::move(next)](
                                     const httplib::Request& req, httplib::Response& res) {
    // Only the headers have been read: a refused request's body is never
    // read. Its bytes may still arrive, so the connection closes after the
    // refusal (the guarded listeners drain what was sent meanwhile before
    // they close, so that the refusal is not destroyed by a reset).
    if (CheckHttpRequest(*security, req, res) == httplib::Server::HandlerResponse::Handled) {
      if (RequestCarriesBody(req)) res.set_header("Connection", "close");
      return httplib::Server::HandlerResponse::Handled;
    }
    return next ? next(req, res) : httplib::Server::HandlerResponse::Unhandled;
  });
}

bool AdmitHttpSession(const ServerSecurity& security, const httplib::Request& req, httplib::Response& res,
                      std::string_view session_id, Principal* out) {
  auto principal = HttpPrincipal(security, req);
  if (!principal.ok()) {
    WriteHttpError(res, principal.status());
    return false;
  }
  if (Status s = ServerSecurity::CheckSession(*principal, session_id); !s.ok()) {
    WriteHttpError(res, s);
    return false;
  }
  if (RateDecision d = security.LimitSession(session_id); !d.allowed) {
    WriteHttpError(
        res,
        ResourceExhausted(security.LimitMessage("session '" + std::string(session_id) + "'",
                                                security.config().session_rate, d.retry_after_seconds)),
        d.retry_after_seconds);
    return false;
  }
  if (out != nullptr) *out = std::move(*principal);
  return true;
}

}  // namespace locomem::security
