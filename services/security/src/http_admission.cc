// The REST checks of ServerSecurity (http_admission.h).
#include "locomem/security/http_admission.h"

#include <string>

#include "locomem/security/tls.h"

namespace locomem::security {
namespace {

Result<Principal> HttpPrincipal(const ServerSecurity& security, const httplib::Request& req) {
  LOCOMEM_RETURN_IF_ERROR(
      ServerSecurity::CheckSingleAuthorization(req.get_header_value_count("Authorization")));
  return security.Authenticate(req.get_header_value("Authorization"), HttpPeerIdentities(req));
}

}  // namespace

Admission AdmitHttpRequest(const ServerSecurity& security, const httplib::Request& req) {
  const std::string route = req.method + " " + req.path;
  const Capability need = security.http_policy().Required(route);
  Principal principal;
  if (need == Capability::kPublic) {
    const auto ids = HttpPeerIdentities(req);
    principal = Principal{"anonymous", Role::kPublic, ids.empty() ? "" : ids.front(), {}, {}};
  } else {
    auto authenticated = HttpPrincipal(security, req);
    if (!authenticated.ok()) return Admission::Refused(authenticated.status());
    principal = std::move(*authenticated);
    if (Status s = security.http_policy().Check(principal, route); !s.ok()) return Admission::Refused(s);
  }
  if (RateDecision d = security.LimitClient(principal, req.remote_addr); !d.allowed) {
    return Admission::Refused(
        ResourceExhausted(security.LimitMessage("client '" + principal.name + "'",
                                                security.config().client_rate, d.retry_after_seconds)),
        d.retry_after_seconds);
  }
  return Admission::Of(std::move(principal));
}

Admission AdmitSession(const ServerSecurity& security, Principal caller, std::string_view session_id) {
  if (Status s = ServerSecurity::CheckSession(caller, session_id); !s.ok()) return Admission::Refused(s);
  if (RateDecision d = security.LimitSession(session_id); !d.allowed) {
    return Admission::Refused(
        ResourceExhausted(security.LimitMessage("session '" + std::string(session_id) + "'",
                                                security.config().session_rate, d.retry_after_seconds)),
        d.retry_after_seconds);
  }
  return Admission::Of(std::move(caller));
}

}  // namespace locomem::security
