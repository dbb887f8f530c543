// The agent configuration a `locomem` subcommand runs with: the YAML file
// named by --config, either a service configuration (its `agent:` section)
// or the agent mapping itself (none = the defaults), then the environment's
// overrides (docs/CONFIGURATION.md). Every subcommand reads it this one way.
#pragma once

#include <string>

#include "locomem/agent/agent_config.h"
#include "locomem/config/environment.h"
#include "locomem/status.h"

namespace locomem::cli {

/// NOT_FOUND when `path` cannot be opened; the parser's INVALID_ARGUMENT
/// (with the key's path and the file's line) when it is not a valid config.
Result<agent::AgentConfig> LoadAgentConfigFile(const std::string& path, const config::Environment& env);

/// The same from a configuration's text, without the environment (e.g. a
/// stored effective configuration); `source` names it in errors.
Result<agent::AgentConfig> LoadAgentConfigText(const std::string& text, const std::string& source);

}  // namespace locomem::cli
