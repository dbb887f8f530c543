#include "locomem/security/server_security.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "grpc_auth_processor.h"
#include "locomem/security/secrets.h"
#include "locomem/security/tls.h"
#include "locomem/text.h"

namespace locomem::security {

int RetryAfterSeconds(double seconds) {
  return std::max(1, static_cast<int>(std::ceil(seconds)));
}

ServerSecurity::ServerSecurity(SecurityConfig config, TokenStore tokens, AccessPolicy grpc, AccessPolicy http)
    : config_(std::move(config)),
      tokens_(std::move(tokens)),
      grpc_policy_(std::move(grpc)),
      http_policy_(std::move(http)),
      client_limiter_(std::make_unique<RateLimiter>(config_.client_rate)),
      session_limiter_(std::make_unique<RateLimiter>(config_.session_rate)) {}

Result<std::shared_ptr<ServerSecurity>> ServerSecurity::Create(SecurityConfig config,
                                                               std::string_view service) {
  TokenStore tokens;
  if (!config.tokens_file.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(tokens, TokenStore::FromFile(config.tokens_file));
  }
  // LOCOMEM_API_TOKENS[_FILE], read by the entry point (ApplySecurityEnv).
  if (config.api_tokens_set) {
    auto parsed = TokenStore::FromEnvString(config.api_tokens);
    if (!parsed.ok()) return parsed.status().WithContext("LOCOMEM_API_TOKENS");
    LOCOMEM_RETURN_IF_ERROR(tokens.Merge(std::move(*parsed)));
  }
  return Create(std::move(config), std::move(tokens), service);
}

Result<std::shared_ptr<ServerSecurity>> ServerSecurity::Create(SecurityConfig config, TokenStore tokens,
                                                               std::string_view service) {
  LOCOMEM_RETURN_IF_ERROR(ValidateTlsServerConfig(config.tls));
  AccessPolicy grpc = AccessPolicy::DefaultGrpc();
  AccessPolicy http = AccessPolicy::DefaultHttp();
  LOCOMEM_RETURN_IF_ERROR(grpc.Override(config.grpc_access));
  LOCOMEM_RETURN_IF_ERROR(http.Override(config.http_access));
  if (tokens.empty()) {
    spdlog::warn(
        "{}: access control is DISABLED (no API tokens configured): every caller is treated as admin; "
        "set security.tokens_file or LOCOMEM_API_TOKENS to enable it",
        service);
  } else {
    spdlog::info("{}: access control enabled with {} API token(s)", service, tokens.token_count());
    if (!config.tls.enabled()) {
      spdlog::warn(
          "{}: API tokens are configured but TLS is off: tokens cross the network in clear text; "
          "configure security.tls",
          service);
    }
  }
  spdlog::info("{}: TLS {}{}", service, config.tls.enabled() ? "on" : "off",
               config.tls.client_ca_file.empty() ? ""
               : config.tls.require_client_cert  ? " (client certificate required)"
                                                 : " (client certificate verified when sent)");
  return std::shared_ptr<ServerSecurity>(
      new ServerSecurity(std::move(config), std::move(tokens), std::move(grpc), std::move(http)));
}

Status ServerSecurity::AddListeningPort(grpc::ServerBuilder& builder, const std::string& address,
                                        int* selected_port) const {
  LOCOMEM_ASSIGN_OR_RETURN(auto creds, MakeGrpcServerCredentials(config_.tls));
  if (config_.tls.enabled() && auth_enabled()) {
    creds->SetAuthMetadataProcessor(std::make_shared<TokenAuthProcessor>(this));
  }
  builder.AddListeningPort(address, creds, selected_port);
  return Status::Ok();
}

Result<Principal> ServerSecurity::Authenticate(std::string_view authorization,
                                               const std::vector<std::string>& cert_identities) const {
  if (!auth_enabled()) {
    return Principal{
        "anonymous", Role::kAdmin, cert_identities.empty() ? "" : cert_identities.front(), {}, {}};
  }
  return tokens_.Authenticate(BearerToken(authorization), cert_identities);
}

Status ServerSecurity::CheckSession(const Principal& principal, std::string_view session_id) {
  if (session_id.empty() || principal.MaySession(session_id)) return Status::Ok();
  std::string allowed;
  for (const auto& p : principal.session_patterns) allowed += (allowed.empty() ? "" : ", ") + p;
  return PermissionDenied("'" + principal.name + "' may not use session '" + std::string(session_id) +
                          "' (allowed: " + allowed + ")");
}

Status ServerSecurity::CheckNamespace(const Principal& principal, std::string_view ns) {
  if (principal.MayNamespace(ns)) return Status::Ok();
  std::string allowed;
  for (const auto& p : principal.namespace_patterns) allowed += (allowed.empty() ? "" : ", ") + p;
  return PermissionDenied("'" + principal.name + "' may not use namespace '" + std::string(ns) +
                          "' (allowed: " + allowed + ")");
}

RateDecision ServerSecurity::LimitClient(const Principal& principal, std::string_view peer_host) const {
  std::string key;
  if (principal.name != "anonymous") {
    key = "p:" + principal.name;
  } else if (!principal.client_identity.empty()) {
    key = "c:" + principal.client_identity;
  } else {
    key = "h:" + std::string(peer_host);
  }
  return client_limiter_->Acquire(key);
}

RateDecision ServerSecurity::LimitSession(std::string_view session_id) const {
  if (session_id.empty()) return {};
  return session_limiter_->Acquire(session_id);
}

std::string ServerSecurity::LimitMessage(std::string_view what, const RateLimitConfig& cfg,
                                         double retry_after) const {
  return "rate limit for " + std::string(what) + " exceeded (" + text::FormatNumber(cfg.rate_per_second, 3) +
         " req/s, burst " + text::FormatNumber(cfg.burst, 3) + "); retry after " +
         std::to_string(RetryAfterSeconds(retry_after)) + " s";
}

Status ServerSecurity::CheckSingleAuthorization(std::size_t count) {
  if (count <= 1) return Status::Ok();
  return Unauthenticated("the request carries " + std::to_string(count) +
                         " Authorization headers; send exactly one credential");
}

Result<Principal> ServerSecurity::CallerOf(grpc::ServerContextBase* context, std::string_view method) const {
  const auto auth = context->auth_context();
  const std::vector<std::string> ids = auth ? GrpcPeerIdentities(*auth) : std::vector<std::string>{};
  Principal principal;
  if (grpc_policy_.Required(method) == Capability::kPublic) {
    principal = Principal{"anonymous", Role::kPublic, ids.empty() ? "" : ids.front(), {}, {}};
  } else {
    const auto& md = context->client_metadata();
    LOCOMEM_RETURN_IF_ERROR(CheckSingleAuthorization(md.count("authorization")));
    std::string authorization;
    if (auto it = md.find("authorization"); it != md.end())
      authorization.assign(it->second.data(), it->second.size());
    LOCOMEM_ASSIGN_OR_RETURN(principal, Authenticate(authorization, ids));
  }
  LOCOMEM_RETURN_IF_ERROR(grpc_policy_.Check(principal, method));
  return principal;
}

Result<Principal> ServerSecurity::Precheck(grpc::ServerContextBase* context, std::string_view method) const {
  return CallerOf(context, method);
}

Result<Principal> ServerSecurity::Admit(grpc::ServerContextBase* context, std::string_view method,
                                        std::string_view session_id) const {
  LOCOMEM_ASSIGN_OR_RETURN(Principal principal, CallerOf(context, method));
  LOCOMEM_RETURN_IF_ERROR(CheckSession(principal, session_id));
  if (RateDecision d = LimitClient(principal, PeerHost(context->peer())); !d.allowed) {
    context->AddTrailingMetadata("retry-after", std::to_string(RetryAfterSeconds(d.retry_after_seconds)));
    return ResourceExhausted(
        LimitMessage("client '" + principal.name + "'", config_.client_rate, d.retry_after_seconds));
  }
  if (RateDecision d = LimitSession(session_id); !d.allowed) {
    context->AddTrailingMetadata("retry-after", std::to_string(RetryAfterSeconds(d.retry_after_seconds)));
    return ResourceExhausted(LimitMessage("session '" + std::string(session_id) + "'", config_.session_rate,
                                          d.retry_after_seconds));
  }
  return principal;
}

}  // namespace locomem::security
