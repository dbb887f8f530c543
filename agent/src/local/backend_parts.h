// Internal: the parts of the local backend's set-up that the fusion fit
// shares, so that the fit scores events exactly as the backend does.
#pragma once

#include "command_lexicon.h"
#include "locomem/agent/local/local_backend_config.h"

namespace locomem::agent::local {

/// The config with every invalid value clamped or defaulted (MakeLocalBackend).
LocalBackendConfig SanitiseLocalConfig(LocalBackendConfig c);

/// The command lexicon's options: the site's phrases (a bad table is ignored
/// with a warning in the log).
CommandLexicon::Options LexiconOptionsOf(const LocalBackendConfig& c);

}  // namespace locomem::agent::local
