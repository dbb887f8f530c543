// Which perception backend answers (`agent.backend`, LOCOMEM_BACKEND,
// `--backend`, and a request's `backend` field) and the one table of the
// names it is given by. Every reader of a backend name goes through this
// table, so the config file, the environment, the flags and the requests
// accept the same spellings.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/status.h"

namespace locomem::agent {

/// The perception backends of docs/METHOD.md and docs/CASCADE.md.
enum class BackendKind {
  kLocal,    ///< "local": the offline backend (agent/src/local)
  kOpenAi,   ///< "openai": an OpenAI-compatible vision LLM, the local backend its fallback
  kCascade,  ///< "cascade": the local answer first, the LLM's revision behind it
};

/// Every backend by its one spelling, in enum order: the table that
/// config::Section::Enum and config::Environment::OverrideEnum read.
const std::vector<std::pair<std::string, BackendKind>>& BackendKindNames();

/// The spelling of a kind ("local", "openai", "cascade").
std::string_view BackendKindName(BackendKind kind);

/// The kind a spelling of BackendKindNames() names; nullopt otherwise.
std::optional<BackendKind> BackendKindFromName(std::string_view name);

/// BackendKindFromName for a value given outside a config file (a command
/// line flag named `what`), or INVALID_ARGUMENT in the config reader's format:
/// `config: '--backend' must be one of local, openai, or cascade, got 'x'`.
Result<BackendKind> ParseBackendKind(std::string_view name, std::string_view what);

}  // namespace locomem::agent
