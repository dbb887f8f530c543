#include "locomem/security/token_store.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <set>

#include "locomem/security/secrets.h"
#include "locomem/text.h"

namespace locomem::security {
namespace {

using locomem::text::AsciiLower;
using locomem::text::Trim;

std::string RawSha256(std::string_view data) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int len = 0;
  EVP_Digest(data.data(), data.size(), digest.data(), &len, EVP_sha256(), nullptr);
  return std::string(reinterpret_cast<const char*>(digest.data()), len);
}

Result<std::string> HexToRaw(std::string_view hex) {
  if (hex.size() != 64)
    return InvalidArgument("sha256 must be 64 hex digits, got " + std::to_string(hex.size()));
  std::string raw(32, '\0');
  for (size_t i = 0; i < 32; ++i) {
    auto nibble = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    const int hi = nibble(hex[2 * i]);
    const int lo = nibble(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return InvalidArgument("sha256 contains a non-hex character");
    raw[i] = static_cast<char>((hi << 4) | lo);
  }
  return raw;
}

Status RejectUnknownKeys(const YAML::Node& node, const std::set<std::string>& allowed,
                         const std::string& where) {
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!allowed.contains(key)) return InvalidArgument(where + ": unknown key '" + key + "'");
  }
  return Status::Ok();
}

Result<std::vector<std::string>> StringList(const YAML::Node& node, const std::string& where) {
  std::vector<std::string> out;
  if (!node) return out;
  if (!node.IsSequence()) return InvalidArgument(where + " must be a list of strings");
  for (const auto& item : node) out.push_back(item.as<std::string>());
  return out;
}

Result<Scope> ParseScope(const YAML::Node& entry, const std::string& where) {
  Scope scope;
  LOCOMEM_ASSIGN_OR_RETURN(scope.sessions, StringList(entry["sessions"], where + ".sessions"));
  LOCOMEM_ASSIGN_OR_RETURN(scope.namespaces, StringList(entry["namespaces"], where + ".namespaces"));
  return scope;
}

}  // namespace

std::string_view RoleName(Role role) {
  switch (role) {
    case Role::kPublic:
      return "public";
    case Role::kGateway:
      return "gateway";
    case Role::kAdmin:
      return "admin";
  }
  return "unknown";
}

Result<Role> ParseRole(std::string_view name) {
  const std::string n = AsciiLower(Trim(name));
  if (n == "public") return Role::kPublic;
  if (n == "gateway") return Role::kGateway;
  if (n == "admin") return Role::kAdmin;
  return InvalidArgument("unknown role '" + std::string(name) + "' (expected public, gateway or admin)");
}

bool MatchesPattern(std::string_view pattern, std::string_view value) {
  if (!pattern.empty() && pattern.back() == '*') {
    return value.substr(0, pattern.size() - 1) == pattern.substr(0, pattern.size() - 1);
  }
  return pattern == value;
}

namespace {
bool MatchesAny(const std::vector<std::string>& patterns, std::string_view value) {
  if (patterns.empty()) return true;
  return std::any_of(patterns.begin(), patterns.end(),
                     [&](const std::string& p) { return MatchesPattern(p, value); });
}
}  // namespace

bool Principal::MaySession(std::string_view session_id) const {
  return MatchesAny(session_patterns, session_id);
}

bool Principal::MayNamespace(std::string_view ns) const {
  return MatchesAny(namespace_patterns, ns);
}

Status TokenStore::AddToken(std::string name, Role role, std::string_view token, Scope scope,
                            std::string client_identity) {
  if (token.size() < 16) {
    return InvalidArgument("token for '" + name + "' is shorter than 16 characters; use a random token");
  }
  return AddTokenDigest(std::move(name), role, Sha256Hex(token), std::move(scope),
                        std::move(client_identity));
}

Status TokenStore::AddTokenDigest(std::string name, Role role, std::string sha256_hex, Scope scope,
                                  std::string client_identity) {
  if (name.empty()) return InvalidArgument("token entry without a name");
  if (name == "anonymous") return InvalidArgument("token name 'anonymous' is reserved");
  if (role == Role::kPublic) return InvalidArgument("token '" + name + "' cannot have role public");
  auto raw = HexToRaw(sha256_hex);
  if (!raw.ok()) return raw.status().WithContext("token '" + name + "'");
  for (const auto& e : tokens_) {
    if (e.name == name) return InvalidArgument("duplicate token name '" + name + "'");
    if (e.digest == *raw)
      return InvalidArgument("token '" + name + "' has the same value as '" + e.name + "'");
  }
  tokens_.push_back({std::move(name), role, std::move(*raw), std::move(scope), std::move(client_identity)});
  return Status::Ok();
}

Status TokenStore::AddIdentity(std::string identity, Role role, Scope scope) {
  if (identity.empty()) return InvalidArgument("identity entry without an identity");
  if (role == Role::kPublic) return InvalidArgument("identity '" + identity + "' cannot have role public");
  if (identities_.contains(identity)) return InvalidArgument("duplicate identity '" + identity + "'");
  IdentityEntry entry{identity, role, std::move(scope)};
  identities_.emplace(std::move(identity), std::move(entry));
  return Status::Ok();
}

Status TokenStore::Merge(TokenStore other) {
  for (auto& e : other.tokens_) {
    for (const auto& mine : tokens_) {
      if (mine.name == e.name) return InvalidArgument("duplicate token name '" + e.name + "'");
      if (mine.digest == e.digest)
        return InvalidArgument("token '" + e.name + "' has the same value as '" + mine.name + "'");
    }
    tokens_.push_back(std::move(e));
  }
  for (auto& [id, entry] : other.identities_) {
    if (identities_.contains(id)) return InvalidArgument("duplicate identity '" + id + "'");
    identities_.emplace(id, std::move(entry));
  }
  return Status::Ok();
}

Result<TokenStore> TokenStore::FromFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return NotFound("token file " + path + " cannot be read");
  } catch (const YAML::Exception& e) {
    // The parser message may quote a token line: redact before reporting.
    return InvalidArgument("token file " + path + ": " + RedactSecrets(e.what()));
  }
  TokenStore store;
  if (root.IsNull()) return store;
  if (!root.IsMap())
    return InvalidArgument("token file " + path + " must be a mapping with 'tokens'/'identities'");
  try {
    LOCOMEM_RETURN_IF_ERROR(RejectUnknownKeys(root, {"tokens", "identities"}, path));
    int index = 0;
    for (const auto& t : root["tokens"]) {
      const std::string where = path + ": tokens[" + std::to_string(index++) + "]";
      LOCOMEM_RETURN_IF_ERROR(RejectUnknownKeys(
          t, {"name", "role", "sha256", "token", "token_file", "sessions", "namespaces", "client_identity"},
          where));
      if (!t["name"] || !t["role"]) return InvalidArgument(where + " needs 'name' and 'role'");
      LOCOMEM_ASSIGN_OR_RETURN(Role role, ParseRole(t["role"].as<std::string>()));
      LOCOMEM_ASSIGN_OR_RETURN(Scope scope, ParseScope(t, where));
      const std::string name = t["name"].as<std::string>();
      const std::string identity = t["client_identity"] ? t["client_identity"].as<std::string>() : "";
      const int sources = (t["sha256"] ? 1 : 0) + (t["token"] ? 1 : 0) + (t["token_file"] ? 1 : 0);
      if (sources != 1) return InvalidArgument(where + " needs exactly one of sha256, token, token_file");
      Status added;
      if (t["sha256"]) {
        added = store.AddTokenDigest(name, role, t["sha256"].as<std::string>(), scope, identity);
      } else if (t["token"]) {
        added = store.AddToken(name, role, t["token"].as<std::string>(), scope, identity);
      } else {
        LOCOMEM_ASSIGN_OR_RETURN(std::string token, ReadSecretFile(t["token_file"].as<std::string>()));
        added = store.AddToken(name, role, token, scope, identity);
      }
      LOCOMEM_RETURN_IF_ERROR(added.ok() ? added : added.WithContext(where));
    }
    index = 0;
    for (const auto& t : root["identities"]) {
      const std::string where = path + ": identities[" + std::to_string(index++) + "]";
      LOCOMEM_RETURN_IF_ERROR(RejectUnknownKeys(t, {"identity", "role", "sessions", "namespaces"}, where));
      if (!t["identity"] || !t["role"]) return InvalidArgument(where + " needs 'identity' and 'role'");
      LOCOMEM_ASSIGN_OR_RETURN(Role role, ParseRole(t["role"].as<std::string>()));
      LOCOMEM_ASSIGN_OR_RETURN(Scope scope, ParseScope(t, where));
      LOCOMEM_RETURN_IF_ERROR(store.AddIdentity(t["identity"].as<std::string>(), role, scope));
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgument("token file " + path + ": " + RedactSecrets(e.what()));
  }
  return store;
}

Result<TokenStore> TokenStore::FromEnvString(std::string_view entries) {
  TokenStore store;
  size_t start = 0;
  int index = 0;
  while (start <= entries.size()) {
    size_t end = entries.find_first_of(",\n", start);
    if (end == std::string_view::npos) end = entries.size();
    const std::string_view entry = Trim(entries.substr(start, end - start));
    start = end + 1;
    ++index;
    if (entry.empty() || entry.front() == '#') continue;
    const size_t c1 = entry.find(':');
    const size_t c2 = c1 == std::string_view::npos ? c1 : entry.find(':', c1 + 1);
    if (c2 == std::string_view::npos) {
      return InvalidArgument("API token entry " + std::to_string(index) + " is not name:role:token");
    }
    LOCOMEM_ASSIGN_OR_RETURN(Role role, ParseRole(entry.substr(c1 + 1, c2 - c1 - 1)));
    LOCOMEM_RETURN_IF_ERROR(store.AddToken(std::string(entry.substr(0, c1)), role, entry.substr(c2 + 1)));
  }
  return store;
}

Result<Principal> TokenStore::Authenticate(std::string_view bearer_token,
                                           const std::vector<std::string>& cert_identities) const {
  if (!bearer_token.empty()) {
    const std::string digest = RawSha256(bearer_token);
    const Entry* match = nullptr;
    // Compare against every entry so the time taken does not depend on which one matched.
    for (const auto& e : tokens_) {
      if (CRYPTO_memcmp(e.digest.data(), digest.data(), digest.size()) == 0) match = &e;
    }
    if (match == nullptr) return Unauthenticated("unknown API token");
    std::string identity;
    if (!match->client_identity.empty()) {
      if (std::find(cert_identities.begin(), cert_identities.end(), match->client_identity) ==
          cert_identities.end()) {
        return Unauthenticated("API token '" + match->name + "' is bound to client certificate '" +
                               match->client_identity + "', which was not presented");
      }
      identity = match->client_identity;
    } else if (!cert_identities.empty()) {
      identity = cert_identities.front();
    }
    return Principal{match->name, match->role, identity, match->scope.sessions, match->scope.namespaces};
  }
  for (const auto& id : cert_identities) {
    if (auto it = identities_.find(id); it != identities_.end()) {
      return Principal{id, it->second.role, id, it->second.scope.sessions, it->second.scope.namespaces};
    }
  }
  if (!cert_identities.empty()) {
    return Unauthenticated("no API token, and client certificate '" + cert_identities.front() +
                           "' is not in the identity list");
  }
  return Unauthenticated("missing API token (send 'authorization: Bearer <token>')");
}

std::string_view BearerToken(std::string_view authorization) {
  authorization = Trim(authorization);
  if (authorization.size() < 7) return {};
  if (AsciiLower(authorization.substr(0, 7)) != "bearer ") return {};
  return Trim(authorization.substr(7));
}

}  // namespace locomem::security
