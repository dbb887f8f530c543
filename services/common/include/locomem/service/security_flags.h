// The command-line flags both services take for TLS and API tokens, declared
// once: each flag overrides the file and the environment (docs/SECURITY.md).
// Header-only so that only the binaries, which parse flags, see CLI11.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "locomem/security/security_config.h"

namespace locomem::service {

/// What the security flags hold once parsed; empty means "not given".
struct SecurityFlags {
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
  std::string tokens_file;
};

/// Declares --tls-cert, --tls-key, --tls-client-ca and --tokens-file on `cli`.
/// `tls_scope` says where TLS applies ("the gRPC port", "the gRPC and REST ports").
inline void AddSecurityFlags(CLI::App& cli, SecurityFlags& flags, const std::string& tls_scope) {
  cli.add_option("--tls-cert", flags.tls_cert,
                 "PEM server certificate; enables TLS on " + tls_scope + " (env LOCOMEM_TLS_CERT_FILE)");
  cli.add_option("--tls-key", flags.tls_key, "PEM private key of --tls-cert (env LOCOMEM_TLS_KEY_FILE)");
  cli.add_option("--tls-client-ca", flags.tls_client_ca,
                 "PEM CA of client certificates; enables mTLS (env LOCOMEM_TLS_CLIENT_CA_FILE)");
  cli.add_option("--tokens-file", flags.tokens_file,
                 "API token file; enables access control (env LOCOMEM_TOKENS_FILE, see docs/SECURITY.md)");
}

/// Applies the flags that were given over `config` (file and environment).
inline void ApplySecurityFlags(const SecurityFlags& flags, security::SecurityConfig& config) {
  if (!flags.tls_cert.empty()) config.tls.cert_file = flags.tls_cert;
  if (!flags.tls_key.empty()) config.tls.key_file = flags.tls_key;
  if (!flags.tls_client_ca.empty()) config.tls.client_ca_file = flags.tls_client_ca;
  if (!flags.tokens_file.empty()) config.tokens_file = flags.tokens_file;
}

}  // namespace locomem::service
