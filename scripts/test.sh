#!/usr/bin/env bash
# Sets up and runs the whole test suite: deps (apt), configure, build, ctest.
#   scripts/test.sh              Release-with-debug-info build in build/
#   BUILD_DIR=... scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
# The benchmarks and the fuzz targets are compiled here too, so that they
# cannot rot: ctest checks that each benchmark suite starts (label bench) and
# replays the fuzz seeds (label fuzz). scripts/bench.sh and scripts/fuzz.sh run them.
# Warnings are errors here (and so in CI): the suite runs on warning-free code.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMEM_BUILD_BENCH=ON -DLOCOMEM_WERROR=ON ${CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$JOBS"
# The .deb install test (label deb) is run separately: ctest -L deb (see docs/DEPLOYMENT.md).
ctest --test-dir "$BUILD_DIR" --output-on-failure --timeout 600 -j "$JOBS" -LE deb ${CTEST_ARGS:-}
