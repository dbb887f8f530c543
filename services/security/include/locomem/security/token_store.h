// API tokens and the principals they authenticate.
//
// Tokens are kept only as SHA-256 digests and compared in constant time. A
// token file (YAML; JSON is accepted too, it is valid YAML) looks like:
//
//   tokens:
//     - name: gateway-site-a          # principal name, shown in logs
//       role: gateway                  # gateway | auditor | admin
//       sha256: 3f5a...                # hex digest of the token (preferred), or
//       # token: plain-text-token      # the token itself (discouraged), or
//       # token_file: /run/secrets/gw  # a file holding the token
//       sessions: ["site-a-*"]         # optional: session ids this token may use
//       namespaces: ["site-a"]         # optional: LTM namespaces this token may use
//       client_identity: gw-01         # optional: only valid with this mTLS client cert
//   identities:                        # optional: mTLS client certs that need no token
//     - identity: gw-02                # certificate CN or a SAN entry
//       role: gateway
//       sessions: ["site-b-*"]
//       namespaces: ["site-b"]
//
// The environment adds tokens with LOCOMEM_API_TOKENS="name:role:token,..."
// (or LOCOMEM_API_TOKENS_FILE naming such a file, one entry per line).
//
// Thread safety: a TokenStore is immutable after loading; Authenticate() may be
// called from any number of threads.
#pragma once

#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "locomem/status.h"

namespace locomem::security {

/// Who a caller is. Roles are not ordered (an auditor may read what a gateway
/// may not, and may not predict): what each may do is the capability table
/// of locomem/security/capability.h, asked through Allows().
enum class Role : int {
  kPublic = 0,   // no authentication needed (health checks)
  kGateway = 1,  // wearable gateway: predict, stream, feedback for its sessions; its own decision records
  kAdmin = 2,    // operator: everything, including sessions, LTM administration, memory RPCs
  kAuditor = 3,  // safety review, read-only: every decision record, nothing else
};

std::string_view RoleName(Role role);
/// "public", "gateway", "auditor", "admin" (case-insensitive).
Result<Role> ParseRole(std::string_view name);

/// Who is calling, as established by a token and/or a client certificate.
struct Principal {
  std::string name;  // token/identity name; "anonymous" when auth is disabled
  Role role = Role::kPublic;
  std::string client_identity;                  // mTLS certificate CN/SAN that matched, "" without mTLS
  std::vector<std::string> session_patterns;    // empty = any session
  std::vector<std::string> namespace_patterns;  // empty = any LTM namespace

  /// True when `session_id` matches one of the patterns ("*" suffix = prefix match).
  [[nodiscard]] bool MaySession(std::string_view session_id) const;
  /// Same for an LTM namespace (the effective one: the request's, else the server default).
  [[nodiscard]] bool MayNamespace(std::string_view ns) const;
  /// True when the principal is limited to some sessions or namespaces (what
  /// it may read of shared memory is then filtered).
  [[nodiscard]] bool scoped() const { return !session_patterns.empty() || !namespace_patterns.empty(); }
};

/// What a token or identity may reach besides its role (empty lists = anything).
struct Scope {
  std::vector<std::string> sessions;
  std::vector<std::string> namespaces;
};

/// Matches `value` against `pattern`: exact, or prefix when the pattern ends in '*'.
bool MatchesPattern(std::string_view pattern, std::string_view value);

class TokenStore {
 public:
  TokenStore() = default;

  /// Loads a token file (format above). Unknown keys are rejected.
  static Result<TokenStore> FromFile(const std::string& path);
  /// Parses "name:role:token" entries separated by ',' or newlines.
  static Result<TokenStore> FromEnvString(std::string_view entries);
  /// Merges `other` into this store; duplicate names or digests are errors.
  Status Merge(TokenStore other);

  /// Adds one token (its digest is stored, never the token).
  Status AddToken(std::string name, Role role, std::string_view token, Scope scope = {},
                  std::string client_identity = {});
  Status AddTokenDigest(std::string name, Role role, std::string sha256_hex, Scope scope = {},
                        std::string client_identity = {});
  Status AddIdentity(std::string identity, Role role, Scope scope = {});

  /// True when neither tokens nor certificate identities are configured, i.e.
  /// access control is disabled.
  [[nodiscard]] bool empty() const { return tokens_.empty() && identities_.empty(); }
  [[nodiscard]] size_t token_count() const { return tokens_.size(); }

  /// Authenticates a bearer token (may be empty) presented together with the
  /// verified client certificate identities (CN and SANs; may be empty).
  /// UNAUTHENTICATED when the token is missing/unknown and no identity matches,
  /// or when the token is bound to a client identity that was not presented.
  [[nodiscard]] Result<Principal> Authenticate(std::string_view bearer_token,
                                               const std::vector<std::string>& cert_identities) const;

 private:
  struct Entry {
    std::string name;
    Role role;
    std::string digest;  // 32 raw bytes
    Scope scope;
    std::string client_identity;
  };
  struct IdentityEntry {
    std::string identity;
    Role role;
    Scope scope;
  };
  std::vector<Entry> tokens_;
  std::unordered_map<std::string, IdentityEntry> identities_;
};

/// Extracts the token from an "Authorization" header/metadata value
/// ("Bearer <token>", scheme case-insensitive). Empty when absent or malformed.
std::string_view BearerToken(std::string_view authorization);

}  // namespace locomem::security
