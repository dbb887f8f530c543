#!/usr/bin/env bash
# Reproducible performance run (docs/PERFORMANCE.md): Release build, the
# Google Benchmark suites, and load runs of locomem-loadgen against a real
# locomem-prediction (embedded memory, local backend), plus a wrk/hey second
# opinion on the REST path when those tools are installed.
#
#   scripts/bench.sh                 everything (about 25 minutes on 2 cores)
#   QUICK=1 scripts/bench.sh         smaller LTM sizes and shorter load runs
#   BUILD_DIR=... OUT=... scripts/bench.sh
# Knobs: LOCOMEM_BENCH_LTM_SIZES (default 1000,10000,100000), RATES (sweep of
# total events/s), JOBS. Results: $OUT/*.json and $OUT/*.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build-bench-rel}
OUT=${OUT:-$BUILD_DIR/bench-results}
JOBS=${JOBS:-$(nproc)}
QUICK=${QUICK:-0}
mkdir -p "$OUT"

if [[ "$QUICK" == 1 ]]; then
  : "${LOCOMEM_BENCH_LTM_SIZES:=1000,10000}"
  LOAD_S=20; SWEEP_S=10; RATES=${RATES:-"150 250"}
else
  : "${LOCOMEM_BENCH_LTM_SIZES:=1000,10000,100000}"
  LOAD_S=60; SWEEP_S=30; RATES=${RATES:-"150 200 250 300 350 400"}
fi
export LOCOMEM_BENCH_LTM_SIZES

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLOCOMEM_BUILD_BENCH=ON \
  -DLOCOMEM_BUILD_TESTS=OFF ${CMAKE_ARGS:-}
BENCHES="frames perception pipeline stm ltm service"
TARGETS="locomem-prediction locomem-loadgen locomem-synth"
for b in $BENCHES; do TARGETS="$TARGETS locomem_bench_$b"; done
# shellcheck disable=SC2086
cmake --build "$BUILD_DIR" -j "$JOBS" --target $TARGETS

{
  echo "# machine"; lscpu | grep -E 'Model name|^CPU\(s\)|Thread|MHz|L2|L3'; free -m | head -2
  echo "# kernel: $(uname -r)"; echo "# date: $(date -u +%FT%TZ)"; echo "# commit: $(git rev-parse --short HEAD 2>/dev/null || echo n/a)"
} | tee "$OUT/machine.txt"

# --- Google Benchmark suites. The in-process pipeline is pinned to one core.
for b in $BENCHES; do
  pin=""
  [[ "$b" == pipeline || "$b" == frames || "$b" == perception ]] && pin="taskset -c 0"
  echo "== locomem_bench_$b"
  $pin "$BUILD_DIR/bench/locomem_bench_$b" --benchmark_out="$OUT/bench_$b.json" --benchmark_out_format=json \
    --benchmark_counters_tabular=true | tee "$OUT/bench_$b.txt"
done

# --- Load runs against a real server.
DB_DIR=$(mktemp -d)
GRPC_PORT=${GRPC_PORT:-50951}
HTTP_PORT=${HTTP_PORT:-50952}
SERVER_LOG="$OUT/server.log"
"$BUILD_DIR/services/prediction/locomem-prediction" --listen "127.0.0.1:$GRPC_PORT" \
  --http-listen "127.0.0.1:$HTTP_PORT" --memory embedded --db "$DB_DIR/ltm.db" --backend local \
  >"$SERVER_LOG" 2>&1 &
SERVER_PID=$!
trap 'kill $SERVER_PID 2>/dev/null || true; wait $SERVER_PID 2>/dev/null || true; rm -rf "$DB_DIR"' EXIT
LOADGEN="$BUILD_DIR/clients/loadgen/locomem-loadgen"

echo "== target run: 200 sessions x 0.5 events/s for ${LOAD_S} s (+10 s warm-up), unary"
"$LOADGEN" --target "127.0.0.1:$GRPC_PORT" --unary --sessions 200 --rate 0.5 --duration "$LOAD_S" --warmup 10 \
  --server-pid "$SERVER_PID" --json >"$OUT/load_target_unary.json"
"$LOADGEN" --target "127.0.0.1:$GRPC_PORT" --stream --sessions 200 --rate 0.5 --duration "$LOAD_S" --warmup 10 \
  --server-pid "$SERVER_PID" --json >"$OUT/load_target_stream.json"

echo "== rate sweep (total events/s): $RATES"
for r in $RATES; do
  "$LOADGEN" --target "127.0.0.1:$GRPC_PORT" --unary --sessions 200 --total-rate "$r" --duration "$SWEEP_S" \
    --warmup 5 --deadline-ms 5000 --json >"$OUT/load_sweep_$r.json"
done

echo "== REST: 200 sessions x 0.5 events/s"
"$LOADGEN" --target "127.0.0.1:$HTTP_PORT" --rest --sessions 200 --rate 0.5 --duration "$SWEEP_S" --warmup 5 \
  --json >"$OUT/load_rest.json"

# --- Second opinion on the REST path (closed-loop tools: they measure
# latency at a given concurrency, not an open-loop schedule).
GRID_B64="$OUT/grid.b64"
/usr/bin/python3 - "$GRID_B64" "$BUILD_DIR" <<'PY'
import base64, os, subprocess, sys, tempfile
out, build = sys.argv[1], sys.argv[2]
d = tempfile.mkdtemp()
subprocess.run([os.path.join(build, "synth/locomem-synth"), "--out", d, "--events", "1", "--seed", "7"],
               check=True, stdout=subprocess.DEVNULL)
img = [f for f in os.listdir(os.path.join(d, "images"))][0]
open(out, "w").write(base64.b64encode(open(os.path.join(d, "images", img), "rb").read()).decode())
PY
if command -v wrk >/dev/null; then
  echo "== wrk: 4 connections, 30 s"
  LOCOMEM_WRK_GRID_B64="$GRID_B64" wrk -t2 -c4 -d30s --latency -s "$ROOT/bench/wrk_predict.lua" \
    "http://127.0.0.1:$HTTP_PORT" | tee "$OUT/wrk.txt"
fi
if command -v hey >/dev/null; then
  # One worker: hey sends the same body every time, i.e. one session, whose
  # events must not overlap (the server orders a session's events by arrival).
  echo "== hey: 1 worker, at most 50 requests/s, 30 s"
  /usr/bin/python3 -c "import json,sys; print(json.dumps({'session_id':'hey','command':\"I'm walking forward.\",'grid':open(sys.argv[1]).read()}))" \
    "$GRID_B64" >"$OUT/hey_body.json"
  hey -z 30s -c 1 -q 50 -m POST -T application/json -D "$OUT/hey_body.json" \
    "http://127.0.0.1:$HTTP_PORT/v1/predict" | tee "$OUT/hey.txt"
fi
echo "results in $OUT"
