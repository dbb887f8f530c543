// A locomotion mode as a person types it: its exact display name, its
// dataset abbreviation or its number 1-12 (the CLI's --mode flags, the
// REST `mode=` query parameter).
//
// Thread safety: pure function.
#pragma once

#include <optional>
#include <string_view>

#include "locomem/modes.h"

namespace locomem {

/// "Level-Ground Navigation", "LGN" or "5"; nullopt for anything else.
std::optional<Mode> ModeFromText(std::string_view text);

}  // namespace locomem
