// Text helpers shared by the agent and the services: strict UTF-8 checking
// and base64 encoding. Pure functions, thread-safe.
#pragma once

#include <string>
#include <string_view>

namespace locomem::text {

/// Offset of the first byte that breaks strict UTF-8 (overlong forms,
/// surrogates and code points above U+10FFFF are invalid), or npos.
std::size_t FirstInvalidUtf8(std::string_view s);

/// Standard base64 (RFC 4648, with padding).
std::string Base64Encode(std::string_view bytes);

}  // namespace locomem::text
