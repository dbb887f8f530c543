// Process-unique identifiers (generated event ids, request ids).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace locomem {

/// Ids "<prefix>-<16 hex digits>-<8 hex digits>": a random tag drawn once per
/// generator, then a counter, so ids of two generators (or two processes
/// sharing a memory store) never collide and one generator's ids sort in
/// issue order. Thread-safe.
class IdGenerator {
 public:
  explicit IdGenerator(std::string prefix);
  IdGenerator(const IdGenerator&) = delete;
  IdGenerator& operator=(const IdGenerator&) = delete;

  /// The next id.
  std::string Next();

 private:
  const std::string prefix_;
  const std::uint64_t tag_;
  std::atomic<std::uint64_t> counter_{0};
};

}  // namespace locomem
