#!/usr/bin/env bash
# Sanitizer builds and test runs (see docs/RELIABILITY.md, "Bad input, fuzzing, sanitizers").
#   scripts/sanitizers.sh asan   ASan+UBSan build of the tree (build-asan/), runs ctest -LE deb
#   scripts/sanitizers.sh tsan   TSan build (build-tsan/) of the concurrent STM/LTM/session tests, runs them
#   scripts/sanitizers.sh all    both (default)
#   scripts/sanitizers.sh asan-unit  ASan+UBSan of the unit tests only (memory store, agent, prediction
#                                    parsing/executor, fuzz regressions): the CI-sized subset
# Environment: JOBS (build/test parallelism, default nproc), ASAN_BUILD_DIR, TSAN_BUILD_DIR,
#   ASAN_TARGETS (default: all targets), ASAN_CTEST_ARGS (extra ctest args, e.g. "-L unit"),
#   ASAN_TEST_DIRS (run only the tests of these build subdirectories, e.g. "tests/local tests/eval"),
#   TSAN_CTEST_ARGS, LOCOMEM_TEST_TIME_SCALE (test waits x3 under ASan, x5 under TSan by default).
# Sanitizer reports of every process go to <build dir>/sanitizer-reports/; any report fails the run.
# gRPC/protobuf/OpenCV from Debian are not instrumented; scripts/sanitizers/*.supp suppress
# reports whose frames are in those libraries only (each entry says why).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
MODE=${1:-all}
JOBS=${JOBS:-$(nproc)}
ASAN_BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
TSAN_BUILD_DIR=${TSAN_BUILD_DIR:-build-tsan}
SUPP="$ROOT/scripts/sanitizers"
LAUNCHER=()
if command -v ccache >/dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi

run_asan() {
  local start=$SECONDS
  cmake -S . -B "$ASAN_BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMEM_BUILD_BENCH=OFF \
    -DLOCOMEM_SANITIZE=ON "${LAUNCHER[@]}"
  # shellcheck disable=SC2086
  cmake --build "$ASAN_BUILD_DIR" -j "$JOBS" ${ASAN_TARGETS:+--target $ASAN_TARGETS}
  echo "asan: build took $((SECONDS - start)) s"
  local tstart=$SECONDS
  asan_env
  # shellcheck disable=SC2086
  local failed=0 dir
  # shellcheck disable=SC2086
  for dir in ${ASAN_TEST_DIRS:-.}; do
    echo "== asan: tests of $dir"
    ctest --test-dir "$ASAN_BUILD_DIR/$dir" --output-on-failure --timeout 900 -j "$JOBS" -LE deb \
      ${ASAN_CTEST_ARGS:-} || failed=1
  done
  echo "asan: tests took $((SECONDS - tstart)) s, total $((SECONDS - start)) s"
  check_reports "$ASAN_BUILD_DIR" || failed=1
  return $failed
}

# The CI-sized subset: in-process unit tests, no service binaries needed.
ASAN_UNIT_TESTS=(tests/memory/memory_unit_tests tests/agent/locomem_agent_tests
                 tests/services/prediction_unit_tests tests/reliability/bad_input_fuzz_regression_tests)

# Reports go to files, one per process (<dir>/<tool>.<exe>.<pid>), not to stderr: the service
# binaries that integration tests launch write stderr into temporary directories the tests
# delete, and a leak found when a service exits after SIGTERM fails no test by itself.
# report_dir <build dir> <tool> prints the option; check_reports prints every report and fails.
report_dir() { mkdir -p "$ROOT/$1/sanitizer-reports" && rm -f "$ROOT/$1/sanitizer-reports/$2".*; echo "log_path=$ROOT/$1/sanitizer-reports/$2:log_exe_name=1"; }
check_reports() {
  local dir="$ROOT/$1/sanitizer-reports" f found=0
  for f in "$dir"/*; do
    [ -s "$f" ] || continue
    found=1
    echo "== sanitizer report $f"
    cat "$f"
  done
  if [ "$found" = 1 ]; then echo "$1: sanitizer reports above (files in $dir)"; return 1; fi
  echo "$1: no sanitizer report"
}

asan_env() {
  # Child processes launched by integration tests (the service binaries) inherit these.
  # LOCOMEM_TEST_TIME_SCALE stretches the internal deadlines of tests that wait for something
  # (tests/support/time_scale.h): instrumented code runs 2-5x slower; assertions are unchanged.
  export LOCOMEM_TEST_TIME_SCALE=${LOCOMEM_TEST_TIME_SCALE:-3}
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1:check_initialization_order=1:$(report_dir "$ASAN_BUILD_DIR" asan)"
  export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$SUPP/ubsan.supp:$(report_dir "$ASAN_BUILD_DIR" ubsan)"
}

run_asan_unit() {
  local start=$SECONDS targets=()
  for t in "${ASAN_UNIT_TESTS[@]}"; do targets+=("$(basename "$t")"); done
  cmake -S . -B "$ASAN_BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMEM_BUILD_BENCH=OFF \
    -DLOCOMEM_SANITIZE=ON "${LAUNCHER[@]}"
  cmake --build "$ASAN_BUILD_DIR" -j "$JOBS" --target "${targets[@]}"
  echo "asan-unit: build took $((SECONDS - start)) s"
  local tstart=$SECONDS failed=0
  asan_env
  for t in "${ASAN_UNIT_TESTS[@]}"; do
    echo "== $t"
    "$ASAN_BUILD_DIR/$t" --gtest_brief=1 || failed=1
  done
  echo "asan-unit: tests took $((SECONDS - tstart)) s, total $((SECONDS - start)) s"
  check_reports "$ASAN_BUILD_DIR" || failed=1
  return $failed
}

# The concurrent tests: STM/LTM stores and vector index (memory_unit_tests), the memory
# service under concurrent RPCs (memory_service_tests), the per-session executor.
TSAN_TARGETS=(memory_unit_tests memory_service_tests prediction_unit_tests locomem-memory)
TSAN_REGEX='Stm|Ltm|VectorIndex|MemoryService|SessionExecutor|Concurren'
# Tests run without TSan's lock-order (deadlock) detector: rebuilding HNSW graphs destroys and
# re-creates hnswlib's std::vector<std::mutex> (std::mutex has a trivial destructor, so TSan never
# sees the mutexes die); the detector then reports hundreds of single-thread "cycles" between
# mutex ids it made up (address 0x0, every stack <null>), which no suppression can match.
# docs/RELIABILITY.md, "Sanitizers".
TSAN_NO_DEADLOCK_DETECTION='LtmPersistenceTest.MissingCorruptOrForeignGraphIsRebuilt'

run_tsan() {
  local start=$SECONDS
  cmake -S . -B "$TSAN_BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMEM_BUILD_BENCH=OFF \
    -DLOCOMEM_TSAN=ON "${LAUNCHER[@]}"
  cmake --build "$TSAN_BUILD_DIR" -j "$JOBS" --target "${TSAN_TARGETS[@]}"
  echo "tsan: build took $((SECONDS - start)) s"
  local tstart=$SECONDS
  export LOCOMEM_TEST_TIME_SCALE=${LOCOMEM_TEST_TIME_SCALE:-5}
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:history_size=7:suppressions=$SUPP/tsan.supp:$(report_dir "$TSAN_BUILD_DIR" tsan)"
  local failed=0
  # shellcheck disable=SC2086
  ctest --test-dir "$TSAN_BUILD_DIR" --output-on-failure --timeout 900 -j "$JOBS" -R "$TSAN_REGEX" \
    -E "$TSAN_NO_DEADLOCK_DETECTION" ${TSAN_CTEST_ARGS:-} || failed=1
  # Races are still checked in these tests; only the lock-order graph is off (see above).
  TSAN_OPTIONS="$TSAN_OPTIONS:detect_deadlocks=0" \
    ctest --test-dir "$TSAN_BUILD_DIR" --output-on-failure --timeout 900 -R "$TSAN_NO_DEADLOCK_DETECTION" || failed=1
  echo "tsan: tests took $((SECONDS - tstart)) s, total $((SECONDS - start)) s"
  check_reports "$TSAN_BUILD_DIR" || failed=1
  return $failed
}

case "$MODE" in
  asan) run_asan ;;
  asan-unit) run_asan_unit ;;
  tsan) run_tsan ;;
  all) rc=0; run_asan || rc=1; run_tsan || rc=1; exit $rc ;;
  *) echo "usage: $0 [asan|asan-unit|tsan|all]" >&2; exit 2 ;;
esac
