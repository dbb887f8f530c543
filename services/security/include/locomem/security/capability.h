// What each role may do, as an explicit table of capabilities.
//
// Roles are not ordered: an auditor reads every decision record but may not
// predict, which a gateway may. Every authorization decision therefore asks
// Allows(role, capability) instead of comparing roles:
//
//   capability            public  gateway  auditor  admin
//   kPublic                 yes     yes      yes     yes   health checks
//   kPredict                 -      yes       -      yes   predict, stream, feedback
//   kReadOwnDecisions        -      yes      yes     yes   decision records of one's own answers
//   kReadAllDecisions        -       -       yes     yes   every decision record in scope
//   kAdminister              -       -        -      yes   sessions, memory RPCs, metrics, replay
//
// The access tables (access_policy.h) map each RPC and route to the
// capability it needs.
//
// Thread safety: the functions are pure.
#pragma once

#include <string>
#include <string_view>

#include "locomem/security/token_store.h"
#include "locomem/status.h"

namespace locomem::security {

/// A right a role may hold (table above).
enum class Capability : int {
  kPublic = 0,            ///< no authentication needed (health checks)
  kPredict = 1,           ///< Predict, StreamPredict, SubmitFeedback (the caller's sessions)
  kReadOwnDecisions = 2,  ///< decision records whose principal is the caller
  kReadAllDecisions = 3,  ///< every decision record of the namespaces the caller may use
  kAdminister = 4,        ///< read/clear sessions, LTM administration, metrics, reflection, replay
};

/// True when `role` holds `capability`.
[[nodiscard]] bool Allows(Role role, Capability capability);

/// "public", "predict", "read_own_decisions", "read_all_decisions", "administer".
std::string_view CapabilityName(Capability capability);

/// The roles holding `capability`, lowest first: "gateway or admin".
std::string RolesAllowed(Capability capability);

/// What an access rule's value names: a capability name, or a role name
/// standing for the capability that role is for (public -> kPublic, gateway ->
/// kPredict, auditor -> kReadAllDecisions, admin -> kAdminister). A rule
/// naming a role thus admits that role and every role holding its capability,
/// as the rules written for ordered roles did. INVALID_ARGUMENT otherwise.
Result<Capability> ParseRuleCapability(std::string_view name);

}  // namespace locomem::security
