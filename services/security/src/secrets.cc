#include "locomem/security/secrets.h"

#include <regex>

#include "locomem/config/environment.h"
#include "locomem/digest.h"

namespace locomem::security {

std::string Sha256Hex(std::string_view data) {
  return locomem::Sha256Hex(data);
}

Result<std::string> ReadSecretFile(const std::string& path) {
  return config::ReadSecretFile(path);
}

std::string Fingerprint(std::string_view secret) {
  if (secret.empty()) return "<empty>";
  return "<redacted sha256:" + Sha256Hex(secret).substr(0, 8) + ">";
}

std::string RedactSecrets(std::string_view text) {
  // Immutable after first use (thread-safe static init); redaction runs on
  // rare paths (config dumps, error messages), so regex clarity wins over speed.
  static const std::regex kScheme(R"((\b(?:Bearer|Basic)\s+)[A-Za-z0-9._~+/=\-]+)", std::regex::icase);
  static const std::regex kApiKey(R"(\bsk-[A-Za-z0-9_\-]{8,})");
  static const std::regex kPair(
      R"((["']?[A-Za-z0-9_.\-]*(?:token|secret|password|passwd|api_?key|authorization)[A-Za-z0-9_.\-]*["']?\s*[:=]\s*["']?)([^"'\s,;}&]+))",
      std::regex::icase);
  std::string out(text);
  out = std::regex_replace(out, kScheme, "$1<redacted>");
  out = std::regex_replace(out, kApiKey, "<redacted>");
  out = std::regex_replace(out, kPair, "$1<redacted>");
  return out;
}

}  // namespace locomem::security
