// Small text helpers shared by the agent's sources (private header).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/text.h"

namespace locomem::agent::text {

// Shared with the services (locomem/text.h).
using ::locomem::text::AsciiLower;
using ::locomem::text::Base64Encode;
using ::locomem::text::FirstInvalidUtf8;
using ::locomem::text::FormatNumber;
using ::locomem::text::Trim;

/// Replaces every "{key}" of `vars` in one pass over `tmpl`, so that values
/// containing "{...}" are never expanded again. Unknown placeholders are kept.
std::string FillTemplate(std::string_view tmpl, const std::vector<std::pair<std::string, std::string>>& vars);

}  // namespace locomem::agent::text
