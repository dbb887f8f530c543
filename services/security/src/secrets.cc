#include "locomem/security/secrets.h"

#include <openssl/evp.h>

#include <array>
#include <regex>

#include "locomem/config/environment.h"

namespace locomem::security {

std::string Sha256Hex(std::string_view data) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int len = 0;
  EVP_Digest(data.data(), data.size(), digest.data(), &len, EVP_sha256(), nullptr);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(len * 2);
  for (unsigned int i = 0; i < len; ++i) {
    out.push_back(kHex[digest[i] >> 4]);
    out.push_back(kHex[digest[i] & 0xF]);
  }
  return out;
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
