#include "locomem/ids.h"

#include <cstdio>
#include <random>

namespace locomem {
namespace {

std::uint64_t RandomTag() {
  std::random_device rd;
  return (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
}

}  // namespace

IdGenerator::IdGenerator(std::string prefix) : prefix_(std::move(prefix)), tag_(RandomTag()) {}

std::string IdGenerator::Next() {
  char buf[40];
  std::snprintf(buf, sizeof buf, "-%016llx-%08llx", static_cast<unsigned long long>(tag_),
                static_cast<unsigned long long>(counter_.fetch_add(1) + 1));
  return prefix_ + buf;
}

}  // namespace locomem
