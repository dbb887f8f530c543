#include "locomem/security/access_policy.h"

namespace locomem::security {

AccessPolicy AccessPolicy::DefaultGrpc() {
  AccessPolicy p(Role::kAdmin);
  p.Set("/grpc.health.v1.Health/*", Role::kPublic);
  p.Set("/locomem.v1.PredictionService/Predict", Role::kGateway);
  p.Set("/locomem.v1.PredictionService/StreamPredict", Role::kGateway);
  p.Set("/locomem.v1.PredictionService/SubmitFeedback", Role::kGateway);
  p.Set("/locomem.v1.PredictionService/GetSession", Role::kAdmin);
  p.Set("/locomem.v1.PredictionService/EndSession", Role::kAdmin);
  p.Set("/locomem.v1.MemoryService/*", Role::kAdmin);
  // Storing a fitted model stays admin-only even where the memory rules are
  // relaxed; reading one (GetModel) follows them, like QueryLtm.
  p.Set("/locomem.v1.MemoryService/PutModel", Role::kAdmin);
  p.Set("/grpc.reflection.*", Role::kAdmin);
  return p;
}

AccessPolicy AccessPolicy::DefaultHttp() {
  AccessPolicy p(Role::kAdmin);
  p.Set("GET /healthz", Role::kPublic);
  p.Set("GET /readyz", Role::kPublic);
  p.Set("POST /v1/predict", Role::kGateway);
  p.Set("POST /v1/feedback", Role::kGateway);
  p.Set("GET /v1/sessions/*", Role::kAdmin);
  p.Set("DELETE /v1/sessions/*", Role::kAdmin);
  p.Set("GET /metrics", Role::kAdmin);
  return p;
}

void AccessPolicy::Set(std::string key, Role role) {
  rules_[std::move(key)] = role;
}

Status AccessPolicy::Override(const std::map<std::string, std::string>& rules) {
  for (const auto& [key, role_name] : rules) {
    auto role = ParseRole(role_name);
    if (!role.ok()) return role.status().WithContext("access rule '" + key + "'");
    Set(key, *role);
  }
  return Status::Ok();
}

Role AccessPolicy::Required(std::string_view key) const {
  if (auto it = rules_.find(key); it != rules_.end()) return it->second;
  size_t best = 0;
  Role role = default_role_;
  for (const auto& [pattern, r] : rules_) {
    if (pattern.empty() || pattern.back() != '*') continue;
    if (pattern.size() > best && MatchesPattern(pattern, key)) {
      best = pattern.size();
      role = r;
    }
  }
  return role;
}

Status AccessPolicy::Check(const Principal& principal, std::string_view key) const {
  const Role need = Required(key);
  if (static_cast<int>(principal.role) >= static_cast<int>(need)) return Status::Ok();
  return PermissionDenied("'" + principal.name + "' has role " + std::string(RoleName(principal.role)) +
                          "; " + std::string(key) + " requires role " + std::string(RoleName(need)));
}

}  // namespace locomem::security
