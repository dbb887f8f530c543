// The CLI's connection to a remote locomem-memory: the same TLS / mTLS and
// API-token settings as locomem-prediction's `memory.remote:` section
// (docs/SECURITY.md), from flags or the LOCOMEM_MEMORY_* environment.
//
//   --tls-ca FILE --tls-cert FILE --tls-key FILE --tls-server-name NAME
//   --token-file FILE        (or LOCOMEM_MEMORY_TOKEN / LOCOMEM_MEMORY_TOKEN_FILE)
//
// The token is never a flag value: command lines are visible to every user
// of the machine (ps); it comes from a file or the environment.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <memory>
#include <string>

#include "locomem/config/environment.h"
#include "locomem/service/remote_memory.h"
#include "locomem/status.h"

namespace locomem::cli {

struct MemoryLinkFlags {
  std::string tls_ca;
  std::string tls_cert;
  std::string tls_key;
  std::string tls_server_name;
  std::string token_file;
  /// The process environment (LOCOMEM_MEMORY_TLS_*, LOCOMEM_MEMORY_TOKEN[_FILE]), from main().
  const config::Environment* env = nullptr;
};

/// Adds the flags above to `app`, filling `flags`.
void AddMemoryLinkOptions(CLI::App* app, MemoryLinkFlags* flags, const config::Environment& env);

/// A RemoteMemory to `target` with the flags' security; TLS flags win over
/// the LOCOMEM_MEMORY_TLS_* environment; the token is LOCOMEM_MEMORY_TOKEN,
/// else the file named by LOCOMEM_MEMORY_TOKEN_FILE, else --token-file (the
/// prediction service's order). The service is not contacted here. Errors
/// (missing file, certificate without key, ...) name the setting.
Result<std::shared_ptr<service::RemoteMemory>> ConnectMemoryLink(const std::string& target,
                                                                 std::chrono::milliseconds timeout,
                                                                 const MemoryLinkFlags& flags);

}  // namespace locomem::cli
