// Which capability each gRPC method and REST route requires.
//
// Rules map a key to a capability (capability.h). gRPC keys are full method
// paths ("/locomem.v1.PredictionService/Predict"); REST keys are
// "METHOD /path" ("POST /v1/predict", "GET /v1/sessions/*"). A key ending in
// '*' is a prefix rule. Lookup: an exact rule wins, then the longest matching
// prefix rule, else the default (administer: anything not listed is
// operator-only). A caller may call a key when Allows(its role, the key's
// capability).
//
// Thread safety: immutable after construction.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "locomem/security/capability.h"
#include "locomem/security/token_store.h"
#include "locomem/status.h"

namespace locomem::security {

class AccessPolicy {
 public:
  /// An empty policy: every key requires `default_capability`.
  explicit AccessPolicy(Capability default_capability = Capability::kAdminister)
      : default_(default_capability) {}

  /// The shipped gRPC table: health public; Predict, StreamPredict,
  /// SubmitFeedback predict; DecisionService read_own_decisions (what a
  /// caller then sees is its handlers' business); GetSession, EndSession,
  /// every MemoryService method (PutModel by its own rule, so that it stays
  /// admin-only when the MemoryService prefix rule is overridden) and
  /// reflection administer.
  static AccessPolicy DefaultGrpc();
  /// The shipped REST table: GET /healthz, GET /readyz public; POST
  /// /v1/predict, POST /v1/feedback predict; GET /v1/decisions[/*]
  /// read_own_decisions; /v1/sessions/*, /metrics and the rest administer.
  static AccessPolicy DefaultHttp();

  /// Adds or replaces a rule.
  void Set(std::string key, Capability capability);
  /// Applies overrides (key -> role or capability name, ParseRuleCapability) on top of this policy.
  Status Override(const std::map<std::string, std::string>& rules);

  [[nodiscard]] Capability Required(std::string_view key) const;

  /// OK when `principal` may call `key`; PERMISSION_DENIED naming its role
  /// and the roles that may otherwise.
  [[nodiscard]] Status Check(const Principal& principal, std::string_view key) const;

  [[nodiscard]] const std::map<std::string, Capability, std::less<>>& rules() const { return rules_; }

 private:
  Capability default_;
  std::map<std::string, Capability, std::less<>> rules_;
};

}  // namespace locomem::security
