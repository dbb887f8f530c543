// The REST guard (http_guard.h).
#include "locomem/rest/http_guard.h"

#include <cstdlib>
#include <regex>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/rest/http_error.h"

namespace locomem::rest {

struct HttpGuard::State {
  struct Route {
    std::string method;
    std::regex pattern;  // matched as httplib matches it (the whole path)
  };
  std::shared_ptr<const security::ServerSecurity> security;
  std::vector<Route> routes;  // written while routes are registered, before the server listens

  /// Whether a registered route's wrapper admits this request.
  [[nodiscard]] bool Guarded(const httplib::Request& req) const {
    // httplib answers HEAD with the GET handler.
    const std::string_view method = req.method == "HEAD" ? std::string_view("GET") : req.method;
    for (const Route& r : routes)
      if (r.method == method && std::regex_match(req.path, r.pattern)) return true;
    return false;
  }

  /// The header check: the caller, or null with the refusal written.
  std::shared_ptr<const security::Principal> Admit(const httplib::Request& req,
                                                   httplib::Response& res) const {
    security::Admission a = security::AdmitHttpRequest(*security, req);
    if (!a.admitted()) {
      WriteRefusal(res, a);
      if (RequestCarriesBody(req)) res.set_header("Connection", "close");
      return nullptr;
    }
    return std::make_shared<const security::Principal>(std::move(a.principal));
  }
};

bool Caller::AdmitSession(std::string_view session_id, httplib::Response& res) const {
  if (!security_ || !principal_) return true;
  const security::Admission a = security::AdmitSession(*security_, *principal_, session_id);
  if (a.admitted()) return true;
  WriteRefusal(res, a);
  return false;
}

bool RequestCarriesBody(const httplib::Request& req) {
  if (req.has_header("Transfer-Encoding")) return true;
  const std::string length = req.get_header_value("Content-Length");
  return !length.empty() && std::strtoull(length.c_str(), nullptr, 10) > 0;
}

HttpGuard::HttpGuard(httplib::Server& server, std::shared_ptr<const security::ServerSecurity> security)
    : server_(server), state_(std::make_shared<State>()) {
  state_->security = std::move(security);
  if (!state_->security) return;
  // A client that announces its body with "Expect: 100-continue" learns of
  // a refusal instead of being asked for the body.
  server_.set_expect_100_continue_handler(
      [state = state_](const httplib::Request& req, httplib::Response& res) {
        if (!state->Admit(req, res)) {
          res.set_header("Connection", "close");
          return res.status;
        }
        return 100;
      });
  server_.set_pre_routing_handler([state = state_](const httplib::Request& req, httplib::Response& res) {
    // Only the headers have been read. A guarded route admits the request
    // itself (once, with the caller handed to its handler); every other one
    // is admitted here.
    if (state->Guarded(req) || state->Admit(req, res)) return httplib::Server::HandlerResponse::Unhandled;
    return httplib::Server::HandlerResponse::Handled;
  });
}

HttpGuard& HttpGuard::Get(const std::string& pattern, GuardedHandler handler) {
  if (state_->security) state_->routes.push_back({"GET", std::regex(pattern)});
  server_.Get(pattern, [state = state_, handler = std::move(handler)](const httplib::Request& req,
                                                                      httplib::Response& res) {
    if (!state->security) return handler(req, res, Caller(nullptr, nullptr));
    if (auto principal = state->Admit(req, res))
      handler(req, res, Caller(state->security, std::move(principal)));
  });
  return *this;
}

HttpGuard& HttpGuard::Delete(const std::string& pattern, GuardedHandler handler) {
  if (state_->security) state_->routes.push_back({"DELETE", std::regex(pattern)});
  server_.Delete(pattern, [state = state_, handler = std::move(handler)](
                              const httplib::Request& req, httplib::Response& res,
                              const httplib::ContentReader& reader) {
    std::shared_ptr<const security::Principal> principal;
    if (state->security) {
      principal = state->Admit(req, res);
      if (!principal) return;  // refused before any body byte is read
    }
    // An admitted request's body (unused by a DELETE) is read and dropped,
    // as httplib does for a plain handler, so the connection stays usable.
    reader([](const char*, std::size_t) { return true; });
    handler(req, res, Caller(state->security, std::move(principal)));
  });
  return *this;
}

HttpGuard& HttpGuard::Post(const std::string& pattern, GuardedBodyHandler handler) {
  if (state_->security) state_->routes.push_back({"POST", std::regex(pattern)});
  server_.Post(pattern, [state = state_, handler = std::move(handler)](const httplib::Request& req,
                                                                       httplib::Response& res,
                                                                       const httplib::ContentReader& reader) {
    std::shared_ptr<const security::Principal> principal;
    if (state->security) {
      principal = state->Admit(req, res);
      if (!principal) return;  // refused before any body byte is read
    }
    handler(req, res, reader, Caller(state->security, std::move(principal)));
  });
  return *this;
}

}  // namespace locomem::rest
