#include "locomem/service/remote_memory_config.h"

#include "locomem/security/secrets.h"

namespace locomem::service {

Status ParseRemoteMemorySection(const config::Section& s, RemoteMemorySecurity* out) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"tls", "token_file", "token"}));
  LOCOMEM_RETURN_IF_ERROR(s.String("token_file", &out->token_file));
  // The token itself comes from the environment or token_file.
  LOCOMEM_RETURN_IF_ERROR(
      s.SecretShown("token", &out->token, "LOCOMEM_MEMORY_TOKEN or " + s.KeyPath("token_file")));
  const config::Section tls = s.Child("tls");
  LOCOMEM_RETURN_IF_ERROR(tls.CheckKeys({"ca_file", "cert_file", "key_file", "server_name"}));
  LOCOMEM_RETURN_IF_ERROR(tls.String("ca_file", &out->tls.ca_file));
  LOCOMEM_RETURN_IF_ERROR(tls.String("cert_file", &out->tls.cert_file));
  LOCOMEM_RETURN_IF_ERROR(tls.String("key_file", &out->tls.key_file));
  return tls.String("server_name", &out->tls.server_name);
}

Status ApplyRemoteMemorySecurityEnv(RemoteMemorySecurity* cfg, const config::Environment& env) {
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MEMORY_TLS_CA_FILE", &cfg->tls.ca_file));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MEMORY_TLS_CERT_FILE", &cfg->tls.cert_file));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MEMORY_TLS_KEY_FILE", &cfg->tls.key_file));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MEMORY_TLS_SERVER_NAME", &cfg->tls.server_name));
  if (env.NonEmpty("LOCOMEM_MEMORY_TOKEN").empty() && env.NonEmpty("LOCOMEM_MEMORY_TOKEN_FILE").empty())
    return Status::Ok();
  auto token = env.Secret("LOCOMEM_MEMORY_TOKEN");
  if (!token.ok()) return token.status().WithContext("memory client token");
  cfg->token = std::move(*token);
  return Status::Ok();
}

Status ValidateRemoteMemorySecurity(const RemoteMemorySecurity& cfg) {
  const auto& t = cfg.tls;
  if (t.cert_file.empty() != t.key_file.empty())
    return InvalidArgument("tls: cert_file and key_file (the client certificate for mTLS) go together");
  if (!t.cert_file.empty() && t.ca_file.empty())
    return InvalidArgument(
        "tls: a client certificate needs ca_file (the CA of the memory server) to turn TLS on");
  if (!t.server_name.empty() && t.ca_file.empty())
    return InvalidArgument("tls: server_name is set but TLS is off (no ca_file)");
  return Status::Ok();
}

Result<std::string> ResolveRemoteMemoryToken(const RemoteMemorySecurity& cfg) {
  if (!cfg.token.empty()) return cfg.token;
  if (cfg.token_file.empty()) return std::string();
  auto token = security::ReadSecretFile(cfg.token_file);
  if (!token.ok()) return token.status().WithContext("memory.remote.token_file");
  return token;
}

Result<std::shared_ptr<RemoteMemory>> ConnectRemoteMemory(const std::string& target,
                                                          std::chrono::milliseconds default_timeout,
                                                          const RemoteMemorySecurity& cfg,
                                                          std::string* description) {
  RemoteMemoryOptions o;
  o.target = target;
  o.default_timeout = default_timeout;
  return ConnectRemoteMemory(std::move(o), cfg, description);
}

Result<std::shared_ptr<RemoteMemory>> ConnectRemoteMemory(RemoteMemoryOptions o,
                                                          const RemoteMemorySecurity& cfg,
                                                          std::string* description) {
  LOCOMEM_RETURN_IF_ERROR(ValidateRemoteMemorySecurity(cfg).WithContext("memory.remote"));
  LOCOMEM_ASSIGN_OR_RETURN(std::string token, ResolveRemoteMemoryToken(cfg));
  if (description != nullptr) *description = DescribeRemoteMemorySecurity(cfg, token);
  o.bearer_token = std::move(token);
  o.credentials = nullptr;
  o.ssl_target_name.clear();
  if (cfg.tls.enabled()) {
    auto creds = security::MakeGrpcChannelCredentials(cfg.tls);
    if (!creds.ok()) return creds.status().WithContext("memory.remote.tls");
    o.credentials = std::move(creds).value();
    o.ssl_target_name = cfg.tls.server_name;
  }
  return std::make_shared<RemoteMemory>(o);
}

std::string DescribeRemoteMemorySecurity(const RemoteMemorySecurity& cfg, const std::string& token) {
  std::string out;
  if (cfg.tls.enabled()) {
    out = "TLS (CA " + cfg.tls.ca_file;
    if (!cfg.tls.cert_file.empty()) out += ", client certificate " + cfg.tls.cert_file;
    if (!cfg.tls.server_name.empty()) out += ", server name " + cfg.tls.server_name;
    out += ")";
  } else {
    out = "plaintext";
  }
  out += token.empty() ? ", no API token" : ", API token " + security::Fingerprint(token);
  return out;
}

}  // namespace locomem::service
