// ServerSecurity: one object per server process that owns the TLS settings,
// the API tokens, the access tables and the rate limiters, and adapts them to
// gRPC (here) and REST (http_admission.h; locomem/rest/http_guard.h writes the answers).
//
// gRPC integration (exact calls):
//
//   LOCOMEM_ASSIGN_OR_RETURN(auto sec, security::ServerSecurity::Create(cfg.security, "memory"));
//   grpc::ServerBuilder builder;
//   LOCOMEM_RETURN_IF_ERROR(sec->AddListeningPort(builder, listen_addr, &port));
//   ... builder.RegisterService(&service); auto server = builder.BuildAndStart();
//
//   // first statement of every handler (before anything is read or stored):
//   grpc::Status Predict(grpc::ServerContext* ctx, const PredictRequest* req, PredictResult* out) override {
//     auto caller = sec_->Admit(ctx, "/locomem.v1.PredictionService/Predict", req->session_id());
//     if (!caller.ok()) return transport::ToGrpcStatus(caller.status());
//     ...
//   }
//   // StreamPredict: call Admit per received message with that message's session_id
//   // and answer that event with the error (the stream stays open).
//
// What happens where:
//  * With TLS and tokens, AddListeningPort installs an AuthMetadataProcessor:
//    calls without a valid token (or accepted client certificate) fail with
//    UNAUTHENTICATED, calls of a method above the caller's role with
//    PERMISSION_DENIED, before any handler runs.
//  * Admit() authenticates the call again from its own metadata and repeats
//    the role check (it is the enforcement point on plaintext, where gRPC
//    cannot run an auth processor), checks the session id against
//    the principal's session patterns (PERMISSION_DENIED), then takes a token
//    from the per-client and per-session buckets (RESOURCE_EXHAUSTED with
//    trailing metadata "retry-after: <seconds>").
//  * Without tokens access control is disabled (every caller is "anonymous"
//    admin) and a warning is logged; rate limits still apply.
//
// Thread safety: all const methods may be called concurrently.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/security/access_policy.h"
#include "locomem/security/rate_limiter.h"
#include "locomem/security/security_config.h"
#include "locomem/security/token_store.h"
#include "locomem/status.h"

namespace locomem::security {

class ServerSecurity {
 public:
  /// Validates TLS files, loads the token file and config.api_tokens (LOCOMEM_API_TOKENS[_FILE]),
  /// builds the access tables. `service` only names the server in log lines.
  static Result<std::shared_ptr<ServerSecurity>> Create(SecurityConfig config, std::string_view service);
  /// Same, with an explicit token store (tests, embedding).
  static Result<std::shared_ptr<ServerSecurity>> Create(SecurityConfig config, TokenStore tokens,
                                                        std::string_view service);

  [[nodiscard]] bool auth_enabled() const { return !tokens_.empty(); }
  [[nodiscard]] const SecurityConfig& config() const { return config_; }
  [[nodiscard]] const AccessPolicy& grpc_policy() const { return grpc_policy_; }
  [[nodiscard]] const AccessPolicy& http_policy() const { return http_policy_; }

  /// Adds `address` to `builder` with TLS credentials (or plaintext) and, when
  /// TLS and tokens are both configured, the token auth processor.
  /// `selected_port` receives the bound port after BuildAndStart (may be null).
  /// This object must outlive the server.
  Status AddListeningPort(grpc::ServerBuilder& builder, const std::string& address,
                          int* selected_port = nullptr) const;

  /// The per-handler check described above. `method` is the full method path;
  /// `session_id` may be empty for calls without a session. Returns the
  /// caller, or the refusal as a Status (UNAUTHENTICATED, PERMISSION_DENIED,
  /// RESOURCE_EXHAUSTED) for the transport to map (transport/grpc_status.h).
  Result<Principal> Admit(grpc::ServerContextBase* context, std::string_view method,
                          std::string_view session_id) const;
  /// The checks of Admit() that need only the call's headers (token, role),
  /// without the rate limits: handlers run it before they read the request
  /// message, so that a caller without a valid token holds no thread while
  /// its message arrives.
  Result<Principal> Precheck(grpc::ServerContextBase* context, std::string_view method) const;
  /// UNAUTHENTICATED when a request carries more than one Authorization
  /// header (`count` of them): which credential counts would be ambiguous.
  [[nodiscard]] static Status CheckSingleAuthorization(std::size_t count);

  // Transport-independent steps (used by the gRPC and REST adapters).

  /// The caller from an Authorization value and verified certificate
  /// identities; the anonymous admin when access control is disabled.
  [[nodiscard]] Result<Principal> Authenticate(std::string_view authorization,
                                               const std::vector<std::string>& cert_identities) const;
  /// PERMISSION_DENIED when `session_id` is outside the principal's patterns.
  [[nodiscard]] static Status CheckSession(const Principal& principal, std::string_view session_id);
  /// PERMISSION_DENIED when the LTM namespace `ns` is outside the principal's
  /// namespace patterns (handlers call it with the effective namespace).
  [[nodiscard]] static Status CheckNamespace(const Principal& principal, std::string_view ns);
  /// Per-client bucket; key = principal name, else certificate identity, else peer host.
  [[nodiscard]] RateDecision LimitClient(const Principal& principal, std::string_view peer_host) const;
  /// Per-session bucket (no-op for an empty id).
  [[nodiscard]] RateDecision LimitSession(std::string_view session_id) const;
  /// "rate limit for client 'x' exceeded (2 req/s, burst 4); retry after 1 s".
  [[nodiscard]] std::string LimitMessage(std::string_view what, const RateLimitConfig& cfg,
                                         double retry_after) const;

 private:
  ServerSecurity(SecurityConfig config, TokenStore tokens, AccessPolicy grpc, AccessPolicy http);
  // Token and role of a gRPC call (no session, no rate limit).
  Result<Principal> CallerOf(grpc::ServerContextBase* context, std::string_view method) const;

  SecurityConfig config_;
  TokenStore tokens_;
  AccessPolicy grpc_policy_;
  AccessPolicy http_policy_;
  std::unique_ptr<RateLimiter> client_limiter_;
  std::unique_ptr<RateLimiter> session_limiter_;
};

/// Whole seconds a client should wait (at least 1), for Retry-After headers.
int RetryAfterSeconds(double seconds);

}  // namespace locomem::security
