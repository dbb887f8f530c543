#include "memory_link.h"

#include "locomem/service/remote_memory_config.h"

namespace locomem::cli {

void AddMemoryLinkOptions(CLI::App* app, MemoryLinkFlags* flags, const config::Environment& env) {
  flags->env = &env;
  app->add_option("--tls-ca", flags->tls_ca, "CA of the memory server's certificate: connect with TLS");
  app->add_option("--tls-cert", flags->tls_cert,
                  "client certificate for mTLS (needs --tls-key and --tls-ca)");
  app->add_option("--tls-key", flags->tls_key, "private key of --tls-cert");
  app->add_option("--tls-server-name", flags->tls_server_name,
                  "name to verify in the server certificate (default: the host of --target)");
  app->add_option("--token-file", flags->token_file,
                  "file holding the API token (or env LOCOMEM_MEMORY_TOKEN / LOCOMEM_MEMORY_TOKEN_FILE)");
}

Result<std::shared_ptr<service::RemoteMemory>> ConnectMemoryLink(const std::string& target,
                                                                 std::chrono::milliseconds timeout,
                                                                 const MemoryLinkFlags& flags) {
  service::RemoteMemorySecurity sec;
  if (flags.env != nullptr) LOCOMEM_RETURN_IF_ERROR(service::ApplyRemoteMemorySecurityEnv(&sec, *flags.env));
  // Flags given on this command line win over the environment.
  if (!flags.tls_ca.empty()) sec.tls.ca_file = flags.tls_ca;
  if (!flags.tls_cert.empty()) sec.tls.cert_file = flags.tls_cert;
  if (!flags.tls_key.empty()) sec.tls.key_file = flags.tls_key;
  if (!flags.tls_server_name.empty()) sec.tls.server_name = flags.tls_server_name;
  if (!flags.token_file.empty()) sec.token_file = flags.token_file;
  LOCOMEM_RETURN_IF_ERROR(service::ValidateRemoteMemorySecurity(sec));
  return service::ConnectRemoteMemory(target, timeout, sec);
}

}  // namespace locomem::cli
