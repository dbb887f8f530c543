#include "support/installed.h"

#include <cstdlib>
#include <string>

namespace locomem::testing {

bool UnderCi() {
  for (const char* name : {"LOCOMEM_CI", "CI"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0' && std::string(value) != "0") return true;
  }
  return false;
}

}  // namespace locomem::testing
