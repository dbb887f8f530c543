#include "memory_link.h"

#include "locomem/memory/embedded_memory.h"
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

void AddMemoryOptions(CLI::App* memory_app, MemoryOptions* options, const config::Environment& env) {
  memory_app->add_option(
      "--target", options->target,
      "memory service address HOST:PORT, or a gRPC target URI (dns:///HOST:PORT, ipv4:...)");
  memory_app->add_option("--db", options->db, "LTM database file (opened in this process)");
  memory_app->add_option("--index", options->index, "vector index for --db: exact or hnsw")
      ->check(CLI::IsMember({"exact", "hnsw"}));
  memory_app->add_option("--timeout", options->timeout_seconds, "per-call deadline in seconds for --target");
  AddMemoryLinkOptions(memory_app, &options->link, env);
}

Result<std::shared_ptr<memory::MemoryBackend>> OpenMemory(const MemoryOptions& o) {
  if (o.target.empty() == o.db.empty()) {
    return InvalidArgument(
        "give exactly one of --target HOST:PORT (memory service) or --db PATH (database file)");
  }
  if (!o.target.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(
        auto remote,
        ConnectMemoryLink(o.target,
                          std::chrono::milliseconds(static_cast<std::int64_t>(o.timeout_seconds * 1000)),
                          o.link));
    return std::shared_ptr<memory::MemoryBackend>(std::move(remote));
  }
  memory::EmbeddedMemoryConfig config;
  config.db_path = o.db;
  LOCOMEM_ASSIGN_OR_RETURN(config.ltm.index, memory::ParseIndexKind(o.index));
  LOCOMEM_ASSIGN_OR_RETURN(auto embedded, memory::EmbeddedMemory::Open(std::move(config)));
  return std::shared_ptr<memory::MemoryBackend>(std::move(embedded));
}

}  // namespace locomem::cli
