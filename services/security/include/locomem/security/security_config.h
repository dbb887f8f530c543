// The `security:` section of a locomem service config, with environment
// overrides. Every field is optional; the defaults are: plaintext, access
// control disabled (no tokens), no rate limits.
//
//   security:
//     tls:
//       cert_file: /etc/locomem/tls/server.crt
//       key_file: /etc/locomem/tls/server.key
//       client_ca_file: /etc/locomem/tls/clients-ca.crt   # enables mTLS
//       require_client_cert: true                          # refuse clients without one
//     tokens_file: /etc/locomem/tokens.yaml                # see token_store.h
//     grpc_access: {"/locomem.v1.PredictionService/GetSession": gateway}  # overrides
//     http_access: {"GET /metrics": public}
//     rate_limit:
//       client: {rate_per_second: 200, burst: 400}   # per authenticated client / peer host
//       session: {rate_per_second: 10, burst: 20}    # per worker session
//       max_keys: 100000
//
// Environment (wins over the file): LOCOMEM_TLS_CERT_FILE, LOCOMEM_TLS_KEY_FILE,
// LOCOMEM_TLS_CLIENT_CA_FILE, LOCOMEM_TLS_REQUIRE_CLIENT_CERT (true/false),
// LOCOMEM_TOKENS_FILE; tokens themselves: LOCOMEM_API_TOKENS or
// LOCOMEM_API_TOKENS_FILE ("name:role:token" entries, see TokenStore).
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>

#include "locomem/config/environment.h"
#include "locomem/config/section.h"
#include "locomem/security/rate_limiter.h"
#include "locomem/security/tls.h"
#include "locomem/status.h"

namespace locomem::security {

struct SecurityConfig {
  TlsServerConfig tls;
  std::string tokens_file;
  // method path -> role or capability name (ParseRuleCapability, capability.h)
  std::map<std::string, std::string> grpc_access;
  std::map<std::string, std::string> http_access;  // "METHOD /path" -> role or capability name
  RateLimitConfig client_rate;
  RateLimitConfig session_rate;
  /// "name:role:token" entries from LOCOMEM_API_TOKENS (or the file named by
  /// LOCOMEM_API_TOKENS_FILE), merged with tokens_file; set by ApplySecurityEnv.
  std::string api_tokens;
  bool api_tokens_set = false;  ///< the variable was set (even to entries that are all comments)
};

/// Parses the `security:` section over `config` (absent = defaults). Unknown
/// keys and wrong types are INVALID_ARGUMENT in the config format.
Status ParseSecuritySection(const config::Section& section, SecurityConfig* config);
/// The same for a standalone `security:` mapping (null node = defaults).
Result<SecurityConfig> ParseSecurityConfig(const YAML::Node& node);

/// Applies the LOCOMEM_TLS_* / LOCOMEM_TOKENS_FILE overrides and reads
/// LOCOMEM_API_TOKENS[_FILE] into api_tokens. Called by the entry point.
Status ApplySecurityEnv(SecurityConfig& config, const config::Environment& env);

}  // namespace locomem::security
