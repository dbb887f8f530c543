// Tests that need a tool deploy/install-deps.sh installs (flite, sox,
// pocketsphinx-en-us, PostgreSQL, python3-sklearn, ...). On a developer's
// machine without it the test skips, saying what is missing; under CI
// (LOCOMEM_CI=1, set by .ci/run, or CI set by a CI runner) it fails, because
// there a missing tool means a broken install, which a skip would hide.
#pragma once

#include <gtest/gtest.h>

namespace locomem::testing {

/// True under CI: LOCOMEM_CI or CI is set and not "0".
bool UnderCi();

}  // namespace locomem::testing

/// Skips the current test (or fails it under CI) unless `available`;
/// `what` says what is missing. Usable in a TEST body or a fixture's SetUp.
#define LOCOMEM_REQUIRE_INSTALLED(available, what)                                             \
  do {                                                                                         \
    if (!(available)) {                                                                        \
      if (::locomem::testing::UnderCi()) {                                                     \
        FAIL() << what << " (under CI this is a failure: deploy/install-deps.sh installs it)"; \
      }                                                                                        \
      GTEST_SKIP() << what;                                                                    \
    }                                                                                          \
  } while (false)
