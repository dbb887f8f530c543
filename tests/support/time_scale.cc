#include "support/time_scale.h"

#include <cstdlib>

namespace locomem::testing {

double TestTimeScale() {
  // Read on every call: no process-wide cached state.
  const char* text = std::getenv("LOCOMEM_TEST_TIME_SCALE");
  if (text == nullptr) return 1.0;
  char* end = nullptr;
  const double scale = std::strtod(text, &end);
  if (end == text || !(scale >= 1.0) || scale > 100.0) return 1.0;
  return scale;
}

std::chrono::milliseconds Scaled(std::chrono::milliseconds d) {
  return std::chrono::milliseconds(static_cast<std::chrono::milliseconds::rep>(d.count() * TestTimeScale()));
}

}  // namespace locomem::testing
