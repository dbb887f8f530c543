// Process-wide logging setup of every locomem binary (spdlog's default
// logger): always to stderr, so that a binary's stdout carries only its
// output (`--json` results, reports) and can be piped to `jq`. Formats:
// "text" (human) or "json" (one JSON object per line with time, level,
// program, msg). Called once from main() before any other thread starts.
#pragma once

#include <string>

#include "locomem/status.h"

namespace locomem {

/// INVALID_ARGUMENT naming the value for an unknown format or level.
Status ConfigureLogging(const std::string& program, const std::string& format = "text",
                        const std::string& level = "info");

}  // namespace locomem
