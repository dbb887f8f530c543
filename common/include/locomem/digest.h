// Cryptographic digests shared by the libraries (OpenSSL behind them).
//
// Thread safety: all functions are pure.
#pragma once

#include <string>
#include <string_view>

namespace locomem {

/// Lower-case hex SHA-256 of `data` (64 characters).
std::string Sha256Hex(std::string_view data);

}  // namespace locomem
