#include "locomem/security/capability.h"

#include <array>

#include "locomem/text.h"

namespace locomem::security {
namespace {

struct CapabilityEntry {
  Capability capability;
  std::string_view name;
  bool gateway, auditor, admin;  // public holds kPublic only
};

// The one table of docs/SECURITY.md ("Roles and capabilities").
constexpr std::array<CapabilityEntry, 5> kTable{{
    {Capability::kPublic, "public", true, true, true},
    {Capability::kPredict, "predict", true, false, true},
    {Capability::kReadOwnDecisions, "read_own_decisions", true, true, true},
    {Capability::kReadAllDecisions, "read_all_decisions", false, true, true},
    {Capability::kAdminister, "administer", false, false, true},
}};

const CapabilityEntry* EntryOf(Capability c) {
  for (const auto& e : kTable) {
    if (e.capability == c) return &e;
  }
  return nullptr;
}

}  // namespace

bool Allows(Role role, Capability capability) {
  const CapabilityEntry* e = EntryOf(capability);
  if (e == nullptr) return false;
  switch (role) {
    case Role::kPublic:
      return capability == Capability::kPublic;
    case Role::kGateway:
      return e->gateway;
    case Role::kAuditor:
      return e->auditor;
    case Role::kAdmin:
      return e->admin;
  }
  return false;
}

std::string_view CapabilityName(Capability capability) {
  const CapabilityEntry* e = EntryOf(capability);
  return e == nullptr ? "unknown" : e->name;
}

std::string RolesAllowed(Capability capability) {
  std::string out;
  for (Role r : {Role::kPublic, Role::kGateway, Role::kAuditor, Role::kAdmin}) {
    if (!Allows(r, capability)) continue;
    if (!out.empty()) out += " or ";
    out += RoleName(r);
  }
  return out;
}

Result<Capability> ParseRuleCapability(std::string_view name) {
  const std::string n = text::AsciiLower(text::Trim(name));
  for (const auto& e : kTable) {
    if (n == e.name) return e.capability;
  }
  if (auto role = ParseRole(n); role.ok()) {
    switch (*role) {
      case Role::kPublic:
        return Capability::kPublic;
      case Role::kGateway:
        return Capability::kPredict;
      case Role::kAuditor:
        return Capability::kReadAllDecisions;
      case Role::kAdmin:
        return Capability::kAdminister;
    }
  }
  return InvalidArgument("unknown role or capability '" + std::string(name) +
                         "' (expected public, gateway, auditor, admin, predict, read_own_decisions, "
                         "read_all_decisions or administer)");
}

}  // namespace locomem::security
