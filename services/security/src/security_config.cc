#include "locomem/security/security_config.h"

#include <cstdlib>
#include <set>

#include "locomem/security/token_store.h"

namespace locomem::security {
namespace {

Status CheckKeys(const YAML::Node& node, const std::set<std::string>& allowed, const std::string& where) {
  if (!node.IsMap()) return InvalidArgument(where + " must be a mapping");
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!allowed.contains(key)) return InvalidArgument(where + ": unknown key '" + key + "'");
  }
  return Status::Ok();
}

Status ParseRate(const YAML::Node& node, const std::string& where, RateLimitConfig& out) {
  if (!node) return Status::Ok();
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(node, {"rate_per_second", "burst"}, where));
  if (node["rate_per_second"]) out.rate_per_second = node["rate_per_second"].as<double>();
  if (node["burst"]) out.burst = node["burst"].as<double>();
  if (out.rate_per_second < 0) return InvalidArgument(where + ".rate_per_second must be >= 0");
  if (out.burst < 1) return InvalidArgument(where + ".burst must be >= 1");
  return Status::Ok();
}

Result<std::map<std::string, std::string>> ParseRules(const YAML::Node& node, const std::string& where) {
  std::map<std::string, std::string> out;
  if (!node) return out;
  if (!node.IsMap()) return InvalidArgument(where + " must map keys to role names");
  for (const auto& kv : node) {
    auto role = ParseRole(kv.second.as<std::string>());
    if (!role.ok()) return role.status().WithContext(where + "['" + kv.first.as<std::string>() + "']");
    out[kv.first.as<std::string>()] = kv.second.as<std::string>();
  }
  return out;
}

const char* Env(const char* name) {
  const char* v = std::getenv(name);
  return (v != nullptr && *v != '\0') ? v : nullptr;
}

}  // namespace

Result<SecurityConfig> ParseSecurityConfig(const YAML::Node& node) {
  SecurityConfig cfg;
  if (!node || node.IsNull()) return cfg;
  try {
    LOCOMEM_RETURN_IF_ERROR(
        CheckKeys(node, {"tls", "tokens_file", "grpc_access", "http_access", "rate_limit"}, "security"));
    if (const auto tls = node["tls"]) {
      LOCOMEM_RETURN_IF_ERROR(
          CheckKeys(tls, {"cert_file", "key_file", "client_ca_file", "require_client_cert"}, "security.tls"));
      if (tls["cert_file"]) cfg.tls.cert_file = tls["cert_file"].as<std::string>();
      if (tls["key_file"]) cfg.tls.key_file = tls["key_file"].as<std::string>();
      if (tls["client_ca_file"]) cfg.tls.client_ca_file = tls["client_ca_file"].as<std::string>();
      if (tls["require_client_cert"]) cfg.tls.require_client_cert = tls["require_client_cert"].as<bool>();
    }
    if (node["tokens_file"]) cfg.tokens_file = node["tokens_file"].as<std::string>();
    LOCOMEM_ASSIGN_OR_RETURN(cfg.grpc_access, ParseRules(node["grpc_access"], "security.grpc_access"));
    LOCOMEM_ASSIGN_OR_RETURN(cfg.http_access, ParseRules(node["http_access"], "security.http_access"));
    if (const auto rl = node["rate_limit"]) {
      LOCOMEM_RETURN_IF_ERROR(CheckKeys(rl, {"client", "session", "max_keys"}, "security.rate_limit"));
      LOCOMEM_RETURN_IF_ERROR(ParseRate(rl["client"], "security.rate_limit.client", cfg.client_rate));
      LOCOMEM_RETURN_IF_ERROR(ParseRate(rl["session"], "security.rate_limit.session", cfg.session_rate));
      if (rl["max_keys"]) {
        const auto max_keys = rl["max_keys"].as<long long>();
        if (max_keys < 1) return InvalidArgument("security.rate_limit.max_keys must be >= 1");
        cfg.client_rate.max_keys = cfg.session_rate.max_keys = static_cast<size_t>(max_keys);
      }
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgument(std::string("security: ") + e.what());
  }
  return cfg;
}

Status ApplySecurityEnv(SecurityConfig& config) {
  if (const char* v = Env("LOCOMEM_TLS_CERT_FILE")) config.tls.cert_file = v;
  if (const char* v = Env("LOCOMEM_TLS_KEY_FILE")) config.tls.key_file = v;
  if (const char* v = Env("LOCOMEM_TLS_CLIENT_CA_FILE")) config.tls.client_ca_file = v;
  if (const char* v = Env("LOCOMEM_TLS_REQUIRE_CLIENT_CERT")) {
    const std::string s = v;
    if (s == "1" || s == "true" || s == "yes") {
      config.tls.require_client_cert = true;
    } else if (s == "0" || s == "false" || s == "no") {
      config.tls.require_client_cert = false;
    } else {
      return InvalidArgument("LOCOMEM_TLS_REQUIRE_CLIENT_CERT must be true or false, got '" + s + "'");
    }
  }
  if (const char* v = Env("LOCOMEM_TOKENS_FILE")) config.tokens_file = v;
  return Status::Ok();
}

}  // namespace locomem::security
