#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with Debian's clang and runs each for a
# bounded time: a CI-sized smoke run by default (30 s per target).
#   scripts/fuzz.sh                      build + run every target 30 s
#   scripts/fuzz.sh --seconds 3600       longer run (the corpus in build-fuzz/fuzz/corpus/ grows across runs)
#   scripts/fuzz.sh --target fuzz_frames --seconds 600
#   scripts/fuzz.sh --build-only
# Environment: FUZZ_BUILD_DIR (default build-fuzz), JOBS (build parallelism, default nproc),
#   FUZZ_ARGS (extra libFuzzer flags, e.g. "-jobs=4 -workers=4").
# A crash leaves its input in build-fuzz/fuzz/artifacts/ and makes the script fail;
# replay it with: build-fuzz/fuzz/<target> <artifact file>.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SECONDS_PER_TARGET=30
ONLY=""
BUILD_ONLY=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) SECONDS_PER_TARGET=$2; shift 2 ;;
    --target) ONLY=$2; shift 2 ;;
    --build-only) BUILD_ONLY=1; shift ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-$(nproc)}
TARGETS=(fuzz_rest_request fuzz_perception_reply fuzz_frames)
declare -A CORPUS=([fuzz_rest_request]=rest_request [fuzz_perception_reply]=perception_reply [fuzz_frames]=frames)
declare -A DICT=([fuzz_rest_request]=fuzz/json.dict [fuzz_perception_reply]=fuzz/json.dict [fuzz_frames]="")

LAUNCHER=()
if command -v ccache >/dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
CC=clang CXX=clang++ cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCOMEM_FUZZ=ON \
  -DLOCOMEM_BUILD_TESTS=OFF -DLOCOMEM_BUILD_BENCH=OFF "${LAUNCHER[@]}" >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target "${TARGETS[@]}" locomem_fuzz_seeds
[[ $BUILD_ONLY == 1 ]] && exit 0

OUT="$BUILD/fuzz"
"$OUT/locomem_fuzz_seeds" "$OUT/seeds" >/dev/null
mkdir -p "$OUT/artifacts"
# Uninstrumented third-party code (OpenCV, protobuf) is fine under ASan; leaks at exit are not findings here.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
summary=()
for t in "${TARGETS[@]}"; do
  [[ -n $ONLY && $t != "$ONLY" ]] && continue
  corpus="$OUT/corpus/${CORPUS[$t]}"
  mkdir -p "$corpus"
  args=(-max_total_time="$SECONDS_PER_TARGET" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048
        -artifact_prefix="$OUT/artifacts/$t-")
  [[ -n ${DICT[$t]} ]] && args+=(-dict="$ROOT/${DICT[$t]}")
  log="$OUT/$t.log"
  echo "== $t: ${SECONDS_PER_TARGET} s (log $log)"
  # shellcheck disable=SC2086
  if "$OUT/$t" "${args[@]}" ${FUZZ_ARGS:-} "$corpus" "$OUT/seeds/${CORPUS[$t]}" >"$log" 2>&1; then
    result=ok
  else
    result="FAILED (see $log and $OUT/artifacts/)"
    status=1
  fi
  runs=$(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$log" | awk '{print $2}')
  speed=$(grep -m1 -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | awk '{print $2}')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  files=$(find "$corpus" -type f | wc -l)
  summary+=("$(printf '%-22s %-4s runs=%-9s exec/s=%-7s cov=%-6s corpus=%s' "$t" "$result" "${runs:-?}" "${speed:-?}" "${cov:-?}" "$files")")
done
printf '%s\n' "${summary[@]}"
exit $status
