// Secrets (API tokens, LLM keys, TLS private keys) come only from files or
// the environment and never reach a log line in clear text.
//
// Integration: entry points read secrets from the environment with
// config::Environment::Secret() (NAME, else the file named by NAME_FILE) and
// hand them to the libraries in config structs; logs show only
// Fingerprint()/RedactSecrets() output. Thread safety: all functions are pure.
#pragma once

#include <string>
#include <string_view>

#include "locomem/status.h"

namespace locomem::security {

/// Lower-case hex SHA-256 of `data` (the same as locomem::Sha256Hex, locomem/digest.h).
std::string Sha256Hex(std::string_view data);

/// Reads a secret file; trailing whitespace/newlines are stripped. Fails with
/// NOT_FOUND / PERMISSION_DENIED / INVALID_ARGUMENT (empty file), naming the path
/// but never the content.
Result<std::string> ReadSecretFile(const std::string& path);

/// A safe stand-in for a secret in logs: "<redacted sha256:1a2b3c4d>" (first 8
/// hex digits, enough to tell two tokens apart, useless to an attacker for a
/// high-entropy token). Empty input gives "<empty>".
std::string Fingerprint(std::string_view secret);

/// Returns `text` with secrets masked: "Bearer <x>" / "Basic <x>" credentials,
/// "sk-..." API keys and the values of key=value / "key": "value" / key: value
/// pairs whose key contains token, secret, password, passwd, api_key, apikey or
/// authorization (case-insensitive).
std::string RedactSecrets(std::string_view text);

}  // namespace locomem::security
