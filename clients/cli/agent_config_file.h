// The agent configuration a `locomem` subcommand runs with: the YAML file
// named by --config (the mapping under a service's `agent:` key; none = the
// defaults), then the environment's overrides (docs/CONFIGURATION.md).
#pragma once

#include <string>

#include "locomem/agent/agent_config.h"
#include "locomem/config/environment.h"
#include "locomem/status.h"

namespace locomem::cli {

/// NOT_FOUND when `path` cannot be opened; the parser's INVALID_ARGUMENT
/// (with the key's path) when it is not a valid agent config.
Result<agent::AgentConfig> LoadAgentConfigFile(const std::string& path, const config::Environment& env);

}  // namespace locomem::cli
