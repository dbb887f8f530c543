#include "locomem/security/security_config.h"

#include "locomem/security/capability.h"

namespace locomem::security {
namespace {

Status ParseRate(const config::Section& s, RateLimitConfig& out) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"rate_per_second", "burst"}));
  LOCOMEM_RETURN_IF_ERROR(s.Double("rate_per_second", &out.rate_per_second, 0));
  return s.Double("burst", &out.burst, 1);
}

Status ParseRules(const config::Section& s, std::string_view key, std::map<std::string, std::string>* out) {
  LOCOMEM_RETURN_IF_ERROR(s.StringMap(key, out));
  for (const auto& [path, rule] : *out) {
    if (!ParseRuleCapability(rule).ok())
      return s.Invalid(key, "a mapping to a role (public, gateway, auditor, admin) or a capability", rule);
  }
  return Status::Ok();
}

}  // namespace

Status ParseSecuritySection(const config::Section& s, SecurityConfig* cfg) {
  LOCOMEM_RETURN_IF_ERROR(
      s.CheckKeys({"tls", "tokens_file", "grpc_access", "http_access", "rate_limit", "api_tokens"}));
  const config::Section tls = s.Child("tls");
  LOCOMEM_RETURN_IF_ERROR(tls.CheckKeys({"cert_file", "key_file", "client_ca_file", "require_client_cert"}));
  LOCOMEM_RETURN_IF_ERROR(tls.String("cert_file", &cfg->tls.cert_file));
  LOCOMEM_RETURN_IF_ERROR(tls.String("key_file", &cfg->tls.key_file));
  LOCOMEM_RETURN_IF_ERROR(tls.String("client_ca_file", &cfg->tls.client_ca_file));
  LOCOMEM_RETURN_IF_ERROR(tls.Bool("require_client_cert", &cfg->tls.require_client_cert));
  LOCOMEM_RETURN_IF_ERROR(s.String("tokens_file", &cfg->tokens_file));
  LOCOMEM_RETURN_IF_ERROR(ParseRules(s, "grpc_access", &cfg->grpc_access));
  LOCOMEM_RETURN_IF_ERROR(ParseRules(s, "http_access", &cfg->http_access));
  const config::Section rl = s.Child("rate_limit");
  LOCOMEM_RETURN_IF_ERROR(rl.CheckKeys({"client", "session", "max_keys"}));
  LOCOMEM_RETURN_IF_ERROR(ParseRate(rl.Child("client"), cfg->client_rate));
  LOCOMEM_RETURN_IF_ERROR(ParseRate(rl.Child("session"), cfg->session_rate));
  std::size_t max_keys = cfg->client_rate.max_keys;
  LOCOMEM_RETURN_IF_ERROR(rl.Int("max_keys", &max_keys, 1));
  cfg->client_rate.max_keys = cfg->session_rate.max_keys = max_keys;
  rl.Bind("max_keys", [cfg] { return YAML::Node(cfg->client_rate.max_keys); });
  LOCOMEM_RETURN_IF_ERROR(
      s.SecretShown("api_tokens", &cfg->api_tokens, "LOCOMEM_API_TOKENS or " + s.KeyPath("tokens_file")));
  return Status::Ok();
}

Result<SecurityConfig> ParseSecurityConfig(const YAML::Node& node) {
  SecurityConfig cfg;
  LOCOMEM_RETURN_IF_ERROR(ParseSecuritySection(config::Section::Root(node, "", nullptr, "security"), &cfg));
  return cfg;
}

Status ApplySecurityEnv(SecurityConfig& config, const config::Environment& env) {
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_TLS_CERT_FILE", &config.tls.cert_file));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_TLS_KEY_FILE", &config.tls.key_file));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_TLS_CLIENT_CA_FILE", &config.tls.client_ca_file));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_TLS_REQUIRE_CLIENT_CERT", &config.tls.require_client_cert));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_TOKENS_FILE", &config.tokens_file));
  // Set even when empty: an empty LOCOMEM_API_TOKENS is an error (no entries), as before.
  if (env.Get("LOCOMEM_API_TOKENS") || env.Get("LOCOMEM_API_TOKENS_FILE")) {
    LOCOMEM_ASSIGN_OR_RETURN(config.api_tokens, env.Secret("LOCOMEM_API_TOKENS"));
    config.api_tokens_set = true;
  }
  return Status::Ok();
}

}  // namespace locomem::security
