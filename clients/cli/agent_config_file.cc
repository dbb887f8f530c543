#include "agent_config_file.h"

#include <fstream>
#include <sstream>

namespace locomem::cli {

Result<agent::AgentConfig> LoadAgentConfigFile(const std::string& path, const config::Environment& env) {
  agent::AgentConfig cfg;
  if (!path.empty()) {
    std::ifstream in(path);
    if (!in) return NotFound("cannot open --config " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    LOCOMEM_ASSIGN_OR_RETURN(cfg, agent::ParseAgentConfig(ss.str()));
  }
  agent::ApplyEnvOverrides(cfg, env);
  return cfg;
}

}  // namespace locomem::cli
