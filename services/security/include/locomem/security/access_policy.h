// Which role each gRPC method and REST route requires.
//
// Rules map a key to a role. gRPC keys are full method paths
// ("/locomem.v1.PredictionService/Predict"); REST keys are "METHOD /path"
// ("POST /v1/predict", "GET /v1/sessions/*"). A key ending in '*' is a prefix
// rule. Lookup: an exact rule wins, then the longest matching prefix rule,
// else the default role (admin: anything not listed is operator-only).
//
// Thread safety: immutable after construction.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "locomem/security/token_store.h"
#include "locomem/status.h"

namespace locomem::security {

class AccessPolicy {
 public:
  /// An empty policy: every key requires `default_role`.
  explicit AccessPolicy(Role default_role = Role::kAdmin) : default_role_(default_role) {}

  /// The shipped gRPC table: health public; Predict, StreamPredict,
  /// SubmitFeedback gateway; GetSession, EndSession, every MemoryService method
  /// (PutModel by its own rule, so that it stays admin when the MemoryService
  /// prefix rule is overridden) and reflection admin.
  static AccessPolicy DefaultGrpc();
  /// The shipped REST table: GET /healthz, GET /readyz public; POST /v1/predict,
  /// POST /v1/feedback gateway; /v1/sessions/*, /metrics and the rest admin.
  static AccessPolicy DefaultHttp();

  /// Adds or replaces a rule.
  void Set(std::string key, Role role);
  /// Applies overrides (key -> role name) on top of this policy.
  Status Override(const std::map<std::string, std::string>& rules);

  [[nodiscard]] Role Required(std::string_view key) const;

  /// OK when `principal` may call `key`; PERMISSION_DENIED naming both roles otherwise.
  [[nodiscard]] Status Check(const Principal& principal, std::string_view key) const;

  [[nodiscard]] const std::map<std::string, Role, std::less<>>& rules() const { return rules_; }

 private:
  Role default_role_;
  std::map<std::string, Role, std::less<>> rules_;
};

}  // namespace locomem::security
