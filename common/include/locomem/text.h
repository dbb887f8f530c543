// Text helpers shared by the agent, the services and the clients: strict
// UTF-8 checking, base64, ASCII trimming and case folding, number
// formatting. Pure functions, thread-safe.
#pragma once

#include <string>
#include <string_view>

namespace locomem::text {

/// Offset of the first byte that breaks strict UTF-8 (overlong forms,
/// surrogates and code points above U+10FFFF are invalid), or npos.
std::size_t FirstInvalidUtf8(std::string_view s);

/// Standard base64 (RFC 4648, with padding).
std::string Base64Encode(std::string_view bytes);

/// Strips ASCII whitespace (space, \t, \n, \r, \f, \v) at both ends.
std::string_view Trim(std::string_view s);

/// Lower-cases ASCII letters; other bytes are kept.
std::string AsciiLower(std::string_view s);

/// Formats a double with up to `digits` decimals, without trailing zeros.
std::string FormatNumber(double v, int digits = 2);

}  // namespace locomem::text
