// Names, validation and YAML parsing of CascadeConfig.
#include "locomem/agent/cascade/cascade_config.h"

#include <limits>

namespace locomem::agent::cascade {

std::string_view LlmPolicyName(LlmPolicy p) {
  switch (p) {
    case LlmPolicy::kAlways:
      return "always";
    case LlmPolicy::kWhenUnclear:
      return "when_unclear";
    case LlmPolicy::kSafetyModesOnly:
      return "safety_modes_only";
  }
  return "when_unclear";
}

Status ValidateCascadeConfig(const CascadeConfig& c) {
  if (c.local_deadline.count() < 1) return InvalidArgument("cascade.local_deadline_ms must be at least 1");
  if (c.llm_deadline.count() < 1) return InvalidArgument("cascade.llm_deadline_ms must be at least 1");
  if (c.max_revision_age.count() < 0)
    return InvalidArgument("cascade.max_revision_age_ms must not be negative");
  if (c.max_concurrent_llm < 1 || c.max_concurrent_llm > 256)
    return InvalidArgument("cascade.max_concurrent_llm must be in [1, 256], got " +
                           std::to_string(c.max_concurrent_llm));
  if (c.max_queue < 0 || c.max_queue > 100000)
    return InvalidArgument("cascade.max_queue must be in [0, 100000], got " + std::to_string(c.max_queue));
  if (c.daily_token_budget < 0) return InvalidArgument("cascade.daily_token_budget must not be negative");
  if (c.circuit_failures < 0) return InvalidArgument("cascade.circuit_failures must not be negative");
  if (c.circuit_open_for.count() < 0) return InvalidArgument("cascade.circuit_open_ms must not be negative");
  return Status::Ok();
}

Status ParseCascadeSection(const config::Section& s, CascadeConfig& c) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"policy", "local_deadline_ms", "llm_deadline_ms", "commit",
                                       "max_revision_age_ms", "max_concurrent_llm", "max_queue",
                                       "daily_token_budget", "circuit_failures", "circuit_open_ms"}));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("policy", &c.policy,
                                 {{"always", LlmPolicy::kAlways},
                                  {"when_unclear", LlmPolicy::kWhenUnclear},
                                  {"safety_modes_only", LlmPolicy::kSafetyModesOnly}}));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("commit", &c.commit,
                                 {{"before_next_event", CommitPolicy::kBeforeNextEvent},
                                  {"max_revision_age", CommitPolicy::kMaxRevisionAge}}));
  // Negative durations reach ValidateCascadeConfig, which names the rule.
  const auto min = std::numeric_limits<std::int64_t>::min();
  LOCOMEM_RETURN_IF_ERROR(s.Millis("local_deadline_ms", &c.local_deadline, min));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("llm_deadline_ms", &c.llm_deadline, min));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("max_revision_age_ms", &c.max_revision_age, min));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_concurrent_llm", &c.max_concurrent_llm));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_queue", &c.max_queue));
  LOCOMEM_RETURN_IF_ERROR(s.Int("daily_token_budget", &c.daily_token_budget));
  LOCOMEM_RETURN_IF_ERROR(s.Int("circuit_failures", &c.circuit_failures));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("circuit_open_ms", &c.circuit_open_for, min));
  return s.present() ? ValidateCascadeConfig(c) : Status::Ok();
}

Status ReadCascadeConfig(const YAML::Node& node, CascadeConfig& c) {
  return ParseCascadeSection(config::Section::Root(node, "", nullptr, "cascade"), c);
}

}  // namespace locomem::agent::cascade
