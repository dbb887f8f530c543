// Names, validation and YAML parsing of CascadeConfig.
#include "locomem/agent/cascade/cascade_config.h"

#include <set>

namespace locomem::agent::cascade {
namespace {

template <typename T>
Status Read(const YAML::Node& node, const char* key, T& out) {
  const YAML::Node v = node[key];
  if (!v) return Status::Ok();
  try {
    out = v.as<T>();
  } catch (const YAML::Exception&) {
    return InvalidArgument(std::string("cascade.") + key + ": wrong type");
  }
  return Status::Ok();
}

Status ReadMs(const YAML::Node& node, const char* key, std::chrono::milliseconds& out) {
  std::int64_t ms = out.count();
  LOCOMEM_RETURN_IF_ERROR(Read(node, key, ms));
  out = std::chrono::milliseconds(ms);
  return Status::Ok();
}

}  // namespace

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

std::optional<LlmPolicy> LlmPolicyFromName(std::string_view name) {
  if (name == "always") return LlmPolicy::kAlways;
  if (name == "when_unclear") return LlmPolicy::kWhenUnclear;
  if (name == "safety_modes_only") return LlmPolicy::kSafetyModesOnly;
  return std::nullopt;
}

std::optional<CommitPolicy> CommitPolicyFromName(std::string_view name) {
  if (name == "before_next_event") return CommitPolicy::kBeforeNextEvent;
  if (name == "max_revision_age") return CommitPolicy::kMaxRevisionAge;
  return std::nullopt;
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

Status ReadCascadeConfig(const YAML::Node& n, CascadeConfig& c) {
  if (!n || n.IsNull()) return Status::Ok();
  if (!n.IsMap()) return InvalidArgument("cascade must be a mapping");
  static const std::set<std::string> kKeys = {"policy",         "local_deadline_ms",   "llm_deadline_ms",
                                              "commit",         "max_revision_age_ms", "max_concurrent_llm",
                                              "max_queue",      "daily_token_budget",  "circuit_failures",
                                              "circuit_open_ms"};
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!kKeys.count(k)) return InvalidArgument("cascade." + k + ": unknown key");
  }
  std::string name;
  if (n["policy"]) {
    LOCOMEM_RETURN_IF_ERROR(Read(n, "policy", name));
    const auto p = LlmPolicyFromName(name);
    if (!p)
      return InvalidArgument("cascade.policy: '" + name +
                             "' is not always, when_unclear or safety_modes_only");
    c.policy = *p;
  }
  if (n["commit"]) {
    LOCOMEM_RETURN_IF_ERROR(Read(n, "commit", name));
    const auto p = CommitPolicyFromName(name);
    if (!p)
      return InvalidArgument("cascade.commit: '" + name + "' is not before_next_event or max_revision_age");
    c.commit = *p;
  }
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "local_deadline_ms", c.local_deadline));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "llm_deadline_ms", c.llm_deadline));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "max_revision_age_ms", c.max_revision_age));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "max_concurrent_llm", c.max_concurrent_llm));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "max_queue", c.max_queue));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "daily_token_budget", c.daily_token_budget));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "circuit_failures", c.circuit_failures));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "circuit_open_ms", c.circuit_open_for));
  return ValidateCascadeConfig(c);
}

}  // namespace locomem::agent::cascade
