// Client-side security of the link to a remote locomem-memory: TLS (optionally
// with a client certificate, i.e. mTLS) and the API token the memory service
// checks (every MemoryService RPC needs role admin by default, see
// docs/SECURITY.md). Used by locomem-prediction's `memory.remote:` section.
//
//   memory:
//     address: memory.site-a.internal:50061
//     remote:
//       tls:
//         ca_file: /etc/locomem/tls/ca.crt        # CA of the memory server; set = TLS
//         cert_file: /etc/locomem/tls/pred.crt    # optional client certificate (mTLS)
//         key_file: /etc/locomem/tls/pred.key
//         server_name: memory.site-a.internal     # name to verify ("" = host of address)
//       token_file: /etc/locomem/secrets/memory.token
//
// The token itself is never in a config file: it is read from the file named
// by token_file, or from the environment (LOCOMEM_MEMORY_TOKEN, or the file
// named by LOCOMEM_MEMORY_TOKEN_FILE, which win over token_file). Environment
// overrides of the other keys: LOCOMEM_MEMORY_TLS_CA_FILE,
// LOCOMEM_MEMORY_TLS_CERT_FILE, LOCOMEM_MEMORY_TLS_KEY_FILE,
// LOCOMEM_MEMORY_TLS_SERVER_NAME.
//
// Thread safety: pure functions (they read files; the environment is read by
// the entry point and passed in).
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include "locomem/config/environment.h"
#include "locomem/config/section.h"
#include "locomem/security/tls.h"
#include "locomem/service/remote_memory.h"
#include "locomem/status.h"

namespace locomem::service {

struct RemoteMemorySecurity {
  security::TlsClientConfig tls;  ///< ca_file set = TLS; cert_file + key_file = mTLS
  std::string token_file;         ///< file holding the API token ("" = none, unless env)
  /// The token from LOCOMEM_MEMORY_TOKEN[_FILE] (set by the entry point); wins over token_file.
  std::string token;
};

/// Parses the `remote:` section (absent = defaults: plaintext, no token).
/// Unknown keys and wrong types are INVALID_ARGUMENT in the config format.
Status ParseRemoteMemorySection(const config::Section& section, RemoteMemorySecurity* out);

/// Applies the LOCOMEM_MEMORY_TLS_* overrides and reads the token from
/// LOCOMEM_MEMORY_TOKEN (or the file named by LOCOMEM_MEMORY_TOKEN_FILE).
Status ApplyRemoteMemorySecurityEnv(RemoteMemorySecurity* cfg, const config::Environment& env);

/// Cross-field checks: a client certificate needs its key and a CA (mTLS
/// without TLS makes no sense); a key needs a certificate.
Status ValidateRemoteMemorySecurity(const RemoteMemorySecurity& cfg);

/// The token to send: cfg.token (from the environment), else the content of
/// cfg.token_file; "" when none is configured.
/// Errors (unreadable or empty file) name the file, never the content.
Result<std::string> ResolveRemoteMemoryToken(const RemoteMemorySecurity& cfg);

/// A RemoteMemory to `target` with TLS credentials from `cfg.tls` (files are
/// read now: a missing or non-PEM file fails here, at start) and the resolved
/// token. The store is not contacted (it may still be down). `description`
/// (optional) receives DescribeRemoteMemorySecurity() for the start-up log.
Result<std::shared_ptr<RemoteMemory>> ConnectRemoteMemory(const std::string& target,
                                                          std::chrono::milliseconds default_timeout,
                                                          const RemoteMemorySecurity& cfg,
                                                          std::string* description = nullptr);
/// The same with the target, timeout and load-balancing policy of `base`
/// (its credentials, TLS name and token are replaced by those of `cfg`).
Result<std::shared_ptr<RemoteMemory>> ConnectRemoteMemory(RemoteMemoryOptions base,
                                                          const RemoteMemorySecurity& cfg,
                                                          std::string* description = nullptr);

/// One log-safe line: "TLS (CA ..., client certificate ...), API token <redacted sha256:...>".
std::string DescribeRemoteMemorySecurity(const RemoteMemorySecurity& cfg, const std::string& token);

}  // namespace locomem::service
