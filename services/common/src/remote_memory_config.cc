#include "locomem/service/remote_memory_config.h"

#include "locomem/security/secrets.h"
#include "locomem/service/config.h"

namespace locomem::service {
namespace {

constexpr const char* kTokenEnv = "LOCOMEM_MEMORY_TOKEN";

}  // namespace

Status ParseRemoteMemorySecurity(const YAML::Node& node, std::string_view where, RemoteMemorySecurity* out) {
  if (!node.IsDefined() || node.IsNull()) return Status::Ok();
  const std::string w(where);
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(node, {"tls", "token_file"}, w));
  LOCOMEM_RETURN_IF_ERROR(ReadString(node, "token_file", &out->token_file, w));
  const YAML::Node tls = node["tls"];
  if (!tls.IsDefined() || tls.IsNull()) return Status::Ok();
  const std::string tw = w + ".tls";
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(tls, {"ca_file", "cert_file", "key_file", "server_name"}, tw));
  LOCOMEM_RETURN_IF_ERROR(ReadString(tls, "ca_file", &out->tls.ca_file, tw));
  LOCOMEM_RETURN_IF_ERROR(ReadString(tls, "cert_file", &out->tls.cert_file, tw));
  LOCOMEM_RETURN_IF_ERROR(ReadString(tls, "key_file", &out->tls.key_file, tw));
  return ReadString(tls, "server_name", &out->tls.server_name, tw);
}

Status ApplyRemoteMemorySecurityEnv(RemoteMemorySecurity* cfg) {
  LOCOMEM_RETURN_IF_ERROR(OverrideFromEnv("LOCOMEM_MEMORY_TLS_CA_FILE", &cfg->tls.ca_file));
  LOCOMEM_RETURN_IF_ERROR(OverrideFromEnv("LOCOMEM_MEMORY_TLS_CERT_FILE", &cfg->tls.cert_file));
  LOCOMEM_RETURN_IF_ERROR(OverrideFromEnv("LOCOMEM_MEMORY_TLS_KEY_FILE", &cfg->tls.key_file));
  return OverrideFromEnv("LOCOMEM_MEMORY_TLS_SERVER_NAME", &cfg->tls.server_name);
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
  auto from_env = security::ResolveSecret(kTokenEnv);
  if (from_env.ok()) return from_env;
  if (from_env.status().code() != StatusCode::kNotFound ||
      GetEnv("LOCOMEM_MEMORY_TOKEN_FILE").value_or("") != "") {
    // The variable is set but its file cannot be used.
    return from_env.status().WithContext("memory client token");
  }
  if (cfg.token_file.empty()) return std::string();
  auto token = security::ReadSecretFile(cfg.token_file);
  if (!token.ok()) return token.status().WithContext("memory.remote.token_file");
  return token;
}

Result<std::shared_ptr<RemoteMemory>> ConnectRemoteMemory(const std::string& target,
                                                          std::chrono::milliseconds default_timeout,
                                                          const RemoteMemorySecurity& cfg,
                                                          std::string* description) {
  LOCOMEM_RETURN_IF_ERROR(ValidateRemoteMemorySecurity(cfg).WithContext("memory.remote"));
  LOCOMEM_ASSIGN_OR_RETURN(std::string token, ResolveRemoteMemoryToken(cfg));
  if (description != nullptr) *description = DescribeRemoteMemorySecurity(cfg, token);
  RemoteMemoryOptions o;
  o.target = target;
  o.default_timeout = default_timeout;
  o.bearer_token = std::move(token);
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
