// Process-wide logging setup of locomem-prediction (spdlog default logger):
// "text" (human) or "json" (one JSON object per line with time, level, msg).
// Called once from main() before any other thread starts.
#pragma once

#include <string>

#include "locomem/status.h"

namespace locomem::prediction {

Status ConfigureLogging(const std::string& format, const std::string& level);

}  // namespace locomem::prediction
