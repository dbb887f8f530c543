// Loading a safety-guard policy from YAML/JSON (docs/SAFETY.md).
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

#include "locomem/agent/safety_guard.h"
#include "locomem/config/section.h"

namespace locomem::agent {
namespace {

Result<Mode> ParseModeName(const std::string& s, const std::string& where) {
  if (auto m = ModeFromName(s)) return *m;
  for (Mode m : kAllModes) {
    if (ModeAbbreviation(m) == s) return m;
  }
  return InvalidArgument(where + ": '" + s + "' is not a mode name or abbreviation");
}

Result<std::vector<Mode>> ParseModeList(const YAML::Node& n, const std::string& where) {
  if (!n.IsSequence()) return InvalidArgument(where + " must be a list of mode names");
  std::vector<Mode> out;
  for (const YAML::Node& item : n) {
    if (!item.IsScalar()) return InvalidArgument(where + " must be a list of mode names");
    LOCOMEM_ASSIGN_OR_RETURN(Mode m, ParseModeName(item.as<std::string>(), where));
    out.push_back(m);
  }
  return out;
}

Result<GuardPolicy> ParseNode(const YAML::Node& root) {
  if (!root.IsMap()) return InvalidArgument("guard policy must be a mapping with a 'transitions' key");
  GuardPolicy policy = DefaultGuardPolicy();
  // Unknown keys are refused in the one format of every config file.
  const config::Section doc = config::Section::Root(root, "guard policy");
  LOCOMEM_RETURN_IF_ERROR(doc.CheckKeys({"transitions", "base"}));
  if (const YAML::Node base = root["base"]) {
    const std::string b = base.as<std::string>();
    if (b == "permissive") {
      for (auto& row : policy.allowed) row.fill(true);
      for (auto& p : policy.preferred) p.clear();
    } else if (b != "default") {
      return InvalidArgument("guard policy: base must be 'default' or 'permissive', got '" + b + "'");
    }
  }
  const YAML::Node tr = root["transitions"];
  if (!tr) return InvalidArgument("guard policy: missing key 'transitions'");
  if (!tr.IsMap()) return InvalidArgument("guard policy: 'transitions' must be a mapping from mode to rule");
  for (const auto& kv : tr) {
    const std::string from_name = kv.first.as<std::string>();
    LOCOMEM_ASSIGN_OR_RETURN(Mode from, ParseModeName(from_name, "transitions"));
    const std::string where = "transitions." + from_name;
    const YAML::Node rule = kv.second;
    if (!rule.IsMap()) return InvalidArgument(where + " must be a mapping with 'allowed'");
    LOCOMEM_RETURN_IF_ERROR(
        doc.Child("transitions").Child(from_name).CheckKeys({"allowed", "prefer", "reason"}));
    if (!rule["allowed"]) return InvalidArgument(where + ": missing key 'allowed'");
    LOCOMEM_ASSIGN_OR_RETURN(std::vector<Mode> allowed, ParseModeList(rule["allowed"], where + ".allowed"));
    const auto fi = static_cast<std::size_t>(ModeIndex(from));
    policy.allowed[fi].fill(false);
    for (Mode m : allowed) policy.allowed[fi][static_cast<std::size_t>(ModeIndex(m))] = true;
    policy.preferred[fi].clear();
    if (rule["prefer"]) {
      LOCOMEM_ASSIGN_OR_RETURN(policy.preferred[fi], ParseModeList(rule["prefer"], where + ".prefer"));
      for (Mode m : policy.preferred[fi]) {
        if (!policy.allowed[fi][static_cast<std::size_t>(ModeIndex(m))]) {
          return InvalidArgument(where + ".prefer: '" + std::string(ModeName(m)) + "' is not in 'allowed'");
        }
      }
    }
    policy.explanation[fi] =
        rule["reason"] ? rule["reason"].as<std::string>() : "the configured table forbids it";
  }
  return policy;
}

}  // namespace

Result<GuardPolicy> ParseGuardPolicy(std::string_view yaml_or_json) {
  try {
    return ParseNode(YAML::Load(std::string(yaml_or_json)));
  } catch (const YAML::Exception& e) {
    return InvalidArgument(std::string("guard policy is not valid YAML/JSON: ") + e.what());
  }
}

Result<GuardPolicy> LoadGuardPolicyFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("guard policy file '" + path + "' cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  auto r = ParseGuardPolicy(ss.str());
  if (!r.ok()) return r.status().WithContext(path);
  return r;
}

}  // namespace locomem::agent
