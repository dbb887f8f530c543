// Small text helpers shared by the agent's sources (private header).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/text.h"

namespace locomem::agent::text {

// Shared with the services (locomem/text.h).
using ::locomem::text::Base64Encode;
using ::locomem::text::FirstInvalidUtf8;

/// Strips ASCII whitespace at both ends.
std::string_view Trim(std::string_view s);

/// Lower-cases ASCII letters; other bytes are kept.
std::string AsciiLower(std::string_view s);

/// Replaces every "{key}" in `tmpl` by `value`.
std::string ReplaceAll(std::string tmpl, std::string_view key, std::string_view value);

/// Replaces every "{key}" of `vars` in one pass over `tmpl`, so that values
/// containing "{...}" are never expanded again. Unknown placeholders are kept.
std::string FillTemplate(std::string_view tmpl, const std::vector<std::pair<std::string, std::string>>& vars);

/// Formats a double with up to `digits` decimals, without trailing zeros.
std::string FormatNumber(double v, int digits = 2);

}  // namespace locomem::agent::text
