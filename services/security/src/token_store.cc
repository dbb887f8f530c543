#include "locomem/security/token_store.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cctype>

#include "locomem/config/section.h"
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

Result<Role> RoleOf(const config::Section& entry) {
  std::string name;
  LOCOMEM_RETURN_IF_ERROR(entry.String("role", &name));
  auto role = ParseRole(name);
  if (!role.ok()) return entry.Invalid("role", "public, gateway, auditor or admin", name);
  return role;
}

Result<Scope> ParseScope(const config::Section& entry) {
  Scope scope;
  LOCOMEM_RETURN_IF_ERROR(entry.StringList("sessions", &scope.sessions));
  LOCOMEM_RETURN_IF_ERROR(entry.StringList("namespaces", &scope.namespaces));
  return scope;
}

Status AddTokenEntry(const config::Section& t, TokenStore& store) {
  LOCOMEM_RETURN_IF_ERROR(t.CheckKeys(
      {"name", "role", "sha256", "token", "token_file", "sessions", "namespaces", "client_identity"}));
  if (!t.Has("name") || !t.Has("role"))
    return InvalidArgument("config: '" + t.path() + "' needs 'name' and 'role'");
  LOCOMEM_ASSIGN_OR_RETURN(Role role, RoleOf(t));
  LOCOMEM_ASSIGN_OR_RETURN(Scope scope, ParseScope(t));
  std::string name, identity, sha256, token, token_file;
  LOCOMEM_RETURN_IF_ERROR(t.String("name", &name));
  LOCOMEM_RETURN_IF_ERROR(t.String("client_identity", &identity));
  LOCOMEM_RETURN_IF_ERROR(t.String("sha256", &sha256));
  LOCOMEM_RETURN_IF_ERROR(t.String("token", &token));
  LOCOMEM_RETURN_IF_ERROR(t.String("token_file", &token_file));
  const int sources = (t.Has("sha256") ? 1 : 0) + (t.Has("token") ? 1 : 0) + (t.Has("token_file") ? 1 : 0);
  if (sources != 1)
    return InvalidArgument("config: '" + t.path() + "' needs exactly one of sha256, token, token_file");
  Status added;
  if (t.Has("sha256")) {
    added = store.AddTokenDigest(name, role, sha256, scope, identity);
  } else if (t.Has("token")) {
    added = store.AddToken(name, role, token, scope, identity);
  } else {
    LOCOMEM_ASSIGN_OR_RETURN(token, ReadSecretFile(token_file));
    added = store.AddToken(name, role, token, scope, identity);
  }
  return added.ok() ? added : added.WithContext(t.path());
}

Status AddIdentityEntry(const config::Section& t, TokenStore& store) {
  LOCOMEM_RETURN_IF_ERROR(t.CheckKeys({"identity", "role", "sessions", "namespaces"}));
  if (!t.Has("identity") || !t.Has("role"))
    return InvalidArgument("config: '" + t.path() + "' needs 'identity' and 'role'");
  LOCOMEM_ASSIGN_OR_RETURN(Role role, RoleOf(t));
  LOCOMEM_ASSIGN_OR_RETURN(Scope scope, ParseScope(t));
  std::string identity;
  LOCOMEM_RETURN_IF_ERROR(t.String("identity", &identity));
  return store.AddIdentity(identity, role, scope);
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
    case Role::kAuditor:
      return "auditor";
  }
  return "unknown";
}

Result<Role> ParseRole(std::string_view name) {
  const std::string n = AsciiLower(Trim(name));
  if (n == "public") return Role::kPublic;
  if (n == "gateway") return Role::kGateway;
  if (n == "admin") return Role::kAdmin;
  if (n == "auditor") return Role::kAuditor;
  return InvalidArgument("unknown role '" + std::string(name) +
                         "' (expected public, gateway, auditor or admin)");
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
  auto root = config::LoadYamlFile(path);
  if (!root.ok()) {
    if (root.status().code() == StatusCode::kNotFound)
      return NotFound("token file " + path + " cannot be read");
    // The parser message may quote a token line: redact before reporting.
    return Status(root.status().code(), RedactSecrets(root.status().message()));
  }
  TokenStore store;
  const config::Section s = config::Section::Root(*root, path);
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"tokens", "identities"}));
  LOCOMEM_ASSIGN_OR_RETURN(auto tokens, s.Items("tokens"));
  for (const auto& t : tokens) LOCOMEM_RETURN_IF_ERROR(AddTokenEntry(t, store));
  LOCOMEM_ASSIGN_OR_RETURN(auto identities, s.Items("identities"));
  for (const auto& t : identities) LOCOMEM_RETURN_IF_ERROR(AddIdentityEntry(t, store));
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
