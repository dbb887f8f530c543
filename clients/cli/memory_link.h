// The memory that `locomem memory` and its subcommands work on: a database
// file (--db PATH, opened in this process) or a remote locomem-memory
// (--target HOST:PORT), read one way for every subcommand. The connection to
// a remote one has the same TLS / mTLS and API-token settings as
// locomem-prediction's `memory.remote:` section (docs/SECURITY.md), from
// flags or the LOCOMEM_MEMORY_* environment.
//
//   --target HOST:PORT | --db PATH [--index exact|hnsw] [--timeout SECONDS]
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
#include "locomem/memory/memory_backend.h"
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

/// The options of the `locomem memory` group that its subcommands share.
/// They are the group's, so they may come before or after the subcommand
/// (each subcommand falls through to the group for options it lacks).
struct MemoryOptions {
  std::string target;             ///< memory service address or gRPC target URI
  std::string db;                 ///< LTM database file
  std::string index = "exact";    ///< vector index for --db: exact or hnsw
  double timeout_seconds = 10.0;  ///< per-call deadline for --target
  MemoryLinkFlags link;           ///< TLS / token for --target
};

/// Adds --target, --db, --index, --timeout and the link flags to the group.
void AddMemoryOptions(CLI::App* memory_app, MemoryOptions* options, const config::Environment& env);

/// The memory the options name: a RemoteMemory for --target (not contacted
/// here), an EmbeddedMemory on the file for --db. INVALID_ARGUMENT unless
/// exactly one of them is given.
Result<std::shared_ptr<memory::MemoryBackend>> OpenMemory(const MemoryOptions& options);

}  // namespace locomem::cli
