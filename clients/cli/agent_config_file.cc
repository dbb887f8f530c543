#include "agent_config_file.h"

#include <fstream>
#include <sstream>

#include "locomem/config/section.h"

namespace locomem::cli {

Result<agent::AgentConfig> LoadAgentConfigText(const std::string& text, const std::string& source) {
  agent::AgentConfig cfg;
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, config::ParseYaml(text, source));
  if (!root || root.IsNull()) return cfg;  // an empty document: the defaults
  // A whole service config (agent: ...) or the agent mapping itself.
  const auto doc = config::Section::Root(root, source);
  LOCOMEM_RETURN_IF_ERROR(agent::ParseAgentSection(doc.Has("agent") ? doc.Child("agent") : doc, &cfg));
  return cfg;
}

Result<agent::AgentConfig> LoadAgentConfigFile(const std::string& path, const config::Environment& env) {
  agent::AgentConfig cfg;
  if (!path.empty()) {
    std::ifstream in(path);
    if (!in) return NotFound("cannot open --config " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    LOCOMEM_ASSIGN_OR_RETURN(cfg, LoadAgentConfigText(ss.str(), path));
  }
  LOCOMEM_RETURN_IF_ERROR(agent::ApplyEnvOverrides(cfg, env));
  return cfg;
}

}  // namespace locomem::cli
