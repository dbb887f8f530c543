// Deterministic hashing for feature-hashed embeddings (private header).
#pragma once

#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

namespace locomem::agent::hashing {

/// FNV-1a 64-bit with a seed folded in; stable across platforms and runs.
inline std::uint64_t Fnv1a(std::string_view s, std::uint64_t seed = 0) {
  std::uint64_t h = 1469598103934665603ull ^ (seed * 1099511628211ull);
  for (char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  // Final avalanche (splitmix64) so that low bits are well mixed.
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  h ^= h >> 31;
  return h;
}

/// Adds `weight` to the bucket chosen by `h`, with a sign from another bit.
inline void AddHashed(std::vector<float>& v, std::uint64_t h, double weight) {
  const std::size_t bucket = static_cast<std::size_t>(h % v.size());
  const double sign = ((h >> 63) & 1u) ? -1.0 : 1.0;
  v[bucket] += static_cast<float>(sign * weight);
}

/// L2-normalises in place; returns false when the vector is all zeros.
inline bool L2Normalise(std::vector<float>& v) {
  double n = 0.0;
  for (float x : v) n += static_cast<double>(x) * x;
  if (n <= 0.0 || !std::isfinite(n)) return false;
  const double inv = 1.0 / std::sqrt(n);
  for (float& x : v) x = static_cast<float>(x * inv);
  return true;
}

}  // namespace locomem::agent::hashing
