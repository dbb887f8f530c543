// How much longer tests may wait when the code under test is instrumented.
#pragma once

#include <chrono>

namespace locomem::testing {

/// LOCOMEM_TEST_TIME_SCALE, a factor >= 1 (default 1; unset, unparsable or
/// smaller values count as 1). scripts/sanitizers.sh sets it because ASan and
/// TSan builds run 2-5x slower. Tests multiply the time they *wait* for
/// something (a process to come up, a state to be reached) by it, never a
/// bound they assert.
double TestTimeScale();

/// `d` times TestTimeScale().
std::chrono::milliseconds Scaled(std::chrono::milliseconds d);

}  // namespace locomem::testing
