// Value parsers of the REST gateway: strict base64 and capture timestamps
// (encoding: locomem/text.h).
// Pure functions, thread-safe.
#pragma once

#include <string>
#include <string_view>

#include "locomem/status.h"

namespace locomem::prediction {

/// Decodes standard base64 (RFC 4648, '+' '/'; also accepts the URL-safe
/// alphabet '-' '_'), optionally prefixed by a data URL header
/// ("data:image/jpeg;base64,"). Padding is optional; whitespace is ignored.
/// INVALID_ARGUMENT naming `field` on any other character or a truncated
/// final group.
Result<std::string> DecodeBase64(std::string_view text, std::string_view field);

/// Parses a capture time given as a string: either seconds ("12.5") or
/// RFC 3339 ("2026-03-01T08:15:30.250Z", "2026-03-01T09:15:30+01:00"),
/// returned as Unix seconds. INVALID_ARGUMENT naming `field` otherwise.
Result<double> ParseTimestampText(std::string_view text, std::string_view field);

}  // namespace locomem::prediction
