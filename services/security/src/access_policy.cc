#include "locomem/security/access_policy.h"

namespace locomem::security {

AccessPolicy AccessPolicy::DefaultGrpc() {
  AccessPolicy p(Capability::kAdminister);
  p.Set("/grpc.health.v1.Health/*", Capability::kPublic);
  p.Set("/locomem.v1.PredictionService/Predict", Capability::kPredict);
  p.Set("/locomem.v1.PredictionService/StreamPredict", Capability::kPredict);
  p.Set("/locomem.v1.PredictionService/SubmitFeedback", Capability::kPredict);
  p.Set("/locomem.v1.PredictionService/GetSession", Capability::kAdminister);
  p.Set("/locomem.v1.PredictionService/EndSession", Capability::kAdminister);
  // Every reader gets in; a gateway's handlers then show it its own records only.
  p.Set("/locomem.v1.DecisionService/*", Capability::kReadOwnDecisions);
  p.Set("/locomem.v1.MemoryService/*", Capability::kAdminister);
  // Storing a fitted model stays admin-only even where the memory rules are
  // relaxed; reading one (GetModel) follows them, like QueryLtm.
  p.Set("/locomem.v1.MemoryService/PutModel", Capability::kAdminister);
  p.Set("/grpc.reflection.*", Capability::kAdminister);
  return p;
}

AccessPolicy AccessPolicy::DefaultHttp() {
  AccessPolicy p(Capability::kAdminister);
  p.Set("GET /healthz", Capability::kPublic);
  p.Set("GET /readyz", Capability::kPublic);
  p.Set("POST /v1/predict", Capability::kPredict);
  p.Set("POST /v1/feedback", Capability::kPredict);
  p.Set("GET /v1/decisions", Capability::kReadOwnDecisions);
  p.Set("GET /v1/decisions/*", Capability::kReadOwnDecisions);
  p.Set("GET /v1/sessions/*", Capability::kAdminister);
  p.Set("DELETE /v1/sessions/*", Capability::kAdminister);
  p.Set("GET /metrics", Capability::kAdminister);
  return p;
}

void AccessPolicy::Set(std::string key, Capability capability) {
  rules_[std::move(key)] = capability;
}

Status AccessPolicy::Override(const std::map<std::string, std::string>& rules) {
  for (const auto& [key, name] : rules) {
    auto capability = ParseRuleCapability(name);
    if (!capability.ok()) return capability.status().WithContext("access rule '" + key + "'");
    Set(key, *capability);
  }
  return Status::Ok();
}

Capability AccessPolicy::Required(std::string_view key) const {
  if (auto it = rules_.find(key); it != rules_.end()) return it->second;
  size_t best = 0;
  Capability capability = default_;
  for (const auto& [pattern, c] : rules_) {
    if (pattern.empty() || pattern.back() != '*') continue;
    if (pattern.size() > best && MatchesPattern(pattern, key)) {
      best = pattern.size();
      capability = c;
    }
  }
  return capability;
}

Status AccessPolicy::Check(const Principal& principal, std::string_view key) const {
  const Capability need = Required(key);
  if (Allows(principal.role, need)) return Status::Ok();
  return PermissionDenied("'" + principal.name + "' has role " + std::string(RoleName(principal.role)) +
                          "; " + std::string(key) + " requires role " + RolesAllowed(need) + " (capability " +
                          std::string(CapabilityName(need)) + ")");
}

}  // namespace locomem::security
