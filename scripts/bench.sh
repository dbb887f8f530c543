#!/usr/bin/env bash
# Reproducible performance run (docs/PERFORMANCE.md): Release build, the
# Google Benchmark suites, and load runs of locomem-loadgen against a real
# locomem-prediction (local backend; embedded memory, then remote memory
# through locomem-memory), a rate sweep for the highest sustained rate with
# p99 < 100 ms, and a wrk/hey second opinion on the REST path when installed.
#
#   scripts/bench.sh                 everything (about 25 minutes on 2 idle cores)
#   QUICK=1 scripts/bench.sh         1k/10k LTM sizes, shorter load runs (~8 minutes)
#   SUITES="ltm stm" LOAD=0 scripts/bench.sh    some suites only, no load runs
#   BUILD_DIR=... OUT=... BUILD=0 scripts/bench.sh
# Knobs: LOCOMEM_BENCH_LTM_SIZES (default 1000,10000,100000), SUITES, LOAD (1),
# RATES (sweep of total events/s), LOAD_S, SWEEP_S, JOBS, BUILD (1).
# Results: $OUT/bench_<suite>.json (Google Benchmark JSON), $OUT/load_*.json
# (locomem-loadgen --json), $OUT/summary.json (the headline figures), and the
# text outputs beside them.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build-bench-rel}
OUT=${OUT:-$BUILD_DIR/bench-results}
JOBS=${JOBS:-$(nproc)}
QUICK=${QUICK:-0}
LOAD=${LOAD:-1}
BUILD=${BUILD:-1}
SUITES=${SUITES:-"frames perception pipeline stm ltm service"}
PY=/usr/bin/python3
mkdir -p "$OUT"

if [[ "$QUICK" == 1 ]]; then
  : "${LOCOMEM_BENCH_LTM_SIZES:=1000,10000}"
  LOAD_S=${LOAD_S:-20}; SWEEP_S=${SWEEP_S:-10}; RATES=${RATES:-"100 200 300"}
else
  : "${LOCOMEM_BENCH_LTM_SIZES:=1000,10000,100000}"
  LOAD_S=${LOAD_S:-60}; SWEEP_S=${SWEEP_S:-30}; RATES=${RATES:-"100 150 200 250 300 350 400"}
fi
export LOCOMEM_BENCH_LTM_SIZES

if [[ "$BUILD" == 1 ]]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLOCOMEM_BUILD_BENCH=ON ${CMAKE_ARGS:-}
  TARGETS="locomem-prediction locomem-memory locomem-loadgen locomem-synth"
  for b in $SUITES; do TARGETS="$TARGETS locomem_bench_$b"; done
  # shellcheck disable=SC2086
  cmake --build "$BUILD_DIR" -j "$JOBS" --target $TARGETS
fi

{
  echo "# machine"; lscpu | grep -E 'Model name|^CPU\(s\)|Thread|MHz|L2|L3'; free -m | head -2
  echo "# kernel: $(uname -r)"; echo "# date: $(date -u +%FT%TZ)"
  echo "# commit: $(git rev-parse --short HEAD 2>/dev/null || echo n/a)"
  echo "# load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$OUT/machine.txt"

# --- Google Benchmark suites. Per-suite minimum times keep the whole run
# short; the in-process pipeline, frames and perception are pinned to one core.
min_time() {
  case "$1" in
    frames|stm) echo 0.5 ;;
    perception) echo 1 ;;
    ltm) echo 0.3 ;;
    *) echo "" ;;  # pipeline / service set their own MinTime
  esac
}
for b in $SUITES; do
  pin=""
  [[ "$b" == pipeline || "$b" == frames || "$b" == perception ]] && pin="taskset -c 0"
  mt=$(min_time "$b")
  echo "== locomem_bench_$b (load average $(cut -d' ' -f1 /proc/loadavg))"
  # shellcheck disable=SC2086
  $pin "$BUILD_DIR/bench/locomem_bench_$b" ${mt:+--benchmark_min_time=$mt} \
    --benchmark_out="$OUT/bench_$b.json" --benchmark_out_format=json \
    --benchmark_counters_tabular=true | tee "$OUT/bench_$b.txt"
done

[[ "$LOAD" == 1 ]] || { echo "results in $OUT"; exit 0; }

# --- Load runs against real servers.
DB_DIR=$(mktemp -d)
GRPC_PORT=${GRPC_PORT:-50951}
HTTP_PORT=${HTTP_PORT:-50952}
MEM_PORT=${MEM_PORT:-50953}
PRED="$BUILD_DIR/services/prediction/locomem-prediction"
MEMSRV="$BUILD_DIR/services/memory/locomem-memory"
LOADGEN="$BUILD_DIR/clients/loadgen/locomem-loadgen"
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
  rm -rf "$DB_DIR"
}
trap cleanup EXIT

start_prediction() {  # $1 = memory (embedded | HOST:PORT), $2 = log name
  local args=(--listen "127.0.0.1:$GRPC_PORT" --http-listen "127.0.0.1:$HTTP_PORT" --backend local --memory "$1")
  [[ "$1" == embedded ]] && args+=(--db "$DB_DIR/ltm-$2.db")
  "$PRED" "${args[@]}" >"$OUT/server-$2.log" 2>&1 &
  SERVER_PID=$!
  PIDS+=("$SERVER_PID")
}
stop_pid() { kill "$1" 2>/dev/null || true; wait "$1" 2>/dev/null || true; }

target_runs() {  # $1 = label
  echo "== [$1] 200 sessions x 0.5 events/s for ${LOAD_S} s (+10 s warm-up), unary (load $(cut -d' ' -f1 /proc/loadavg))"
  "$LOADGEN" --target "127.0.0.1:$GRPC_PORT" --unary --sessions 200 --rate 0.5 --duration "$LOAD_S" --warmup 10 \
    --server-pid "$SERVER_PID" --json >"$OUT/load_$1_unary.json"
  echo "== [$1] same, StreamPredict"
  "$LOADGEN" --target "127.0.0.1:$GRPC_PORT" --stream --sessions 200 --rate 0.5 --duration "$LOAD_S" --warmup 10 \
    --server-pid "$SERVER_PID" --json >"$OUT/load_$1_stream.json"
}

# Embedded memory.
start_prediction embedded embedded
target_runs embedded
echo "== [embedded] rate sweep (total events/s): $RATES"
for r in $RATES; do
  echo "   $r events/s (load $(cut -d' ' -f1 /proc/loadavg))"
  "$LOADGEN" --target "127.0.0.1:$GRPC_PORT" --unary --sessions 200 --total-rate "$r" --duration "$SWEEP_S" \
    --warmup 5 --deadline-ms 5000 --server-pid "$SERVER_PID" --json >"$OUT/load_sweep_$r.json"
done
echo "== [embedded] REST: 200 sessions x 0.5 events/s"
"$LOADGEN" --target "127.0.0.1:$HTTP_PORT" --rest --sessions 200 --rate 0.5 --duration "$SWEEP_S" --warmup 5 \
  --json >"$OUT/load_rest.json"

# Second opinion on the REST path (closed-loop tools: they measure latency
# at a given concurrency, not an open-loop schedule).
GRID_B64="$OUT/grid.b64"
"$PY" - "$GRID_B64" "$BUILD_DIR" <<'PY'
import base64, os, subprocess, sys, tempfile
out, build = sys.argv[1], sys.argv[2]
d = tempfile.mkdtemp()
subprocess.run([os.path.join(build, "synth/locomem-synth"), "--out", d, "--events", "1", "--seed", "7"],
               check=True, stdout=subprocess.DEVNULL)
img = [f for f in os.listdir(os.path.join(d, "images"))][0]
open(out, "w").write(base64.b64encode(open(os.path.join(d, "images", img), "rb").read()).decode())
PY
if command -v wrk >/dev/null; then
  echo "== wrk: 2 threads, 4 connections, 30 s"
  LOCOMEM_WRK_GRID_B64="$GRID_B64" wrk -t2 -c4 -d30s --latency -s "$ROOT/bench/wrk_predict.lua" \
    "http://127.0.0.1:$HTTP_PORT" | tee "$OUT/wrk.txt"
fi
if command -v hey >/dev/null; then
  # One worker: hey sends the same body every time, i.e. one session, whose
  # events must not overlap (the server orders a session's events by arrival).
  echo "== hey: 1 worker, at most 50 requests/s, 30 s"
  "$PY" -c "import json,sys; print(json.dumps({'session_id':'hey','command':\"I'm walking forward.\",'grid':open(sys.argv[1]).read()}))" \
    "$GRID_B64" >"$OUT/hey_body.json"
  hey -z 30s -c 1 -q 50 -m POST -T application/json -D "$OUT/hey_body.json" \
    "http://127.0.0.1:$HTTP_PORT/v1/predict" | tee "$OUT/hey.txt"
fi
stop_pid "$SERVER_PID"

# Remote memory: locomem-memory on its own port, prediction talks to it.
"$MEMSRV" --listen "127.0.0.1:$MEM_PORT" --db "$DB_DIR/ltm-remote.db" >"$OUT/server-memory.log" 2>&1 &
MEM_PID=$!
PIDS+=("$MEM_PID")
sleep 1
start_prediction "127.0.0.1:$MEM_PORT" remote
target_runs remote
stop_pid "$SERVER_PID"
stop_pid "$MEM_PID"

# --- Summary: the headline figures, and the highest swept rate that kept
# p99 < 100 ms with no errors and delivered >= 95 % of the offered rate.
"$PY" - "$OUT" "$RATES" <<'PY' | tee "$OUT/summary.txt"
import json, os, sys
out, rates = sys.argv[1], [int(r) for r in sys.argv[2].split()]
def load(name):
    p = os.path.join(out, name)
    return json.load(open(p)) if os.path.exists(p) else None
summary = {"load_average_end": open("/proc/loadavg").read().split()[:3], "runs": {}}
for name in sorted(os.listdir(out)):
    if name.startswith("load_") and name.endswith(".json"):
        r = load(name)
        m = r.get("measured", {})
        summary["runs"][name[5:-5]] = {
            "offered_eps": m.get("offered_rate_eps"), "throughput_eps": m.get("throughput_eps"),
            "p50_ms": r["latency_ms"].get("p50"), "p99_ms": r["latency_ms"].get("p99"),
            "max_ms": r["latency_ms"].get("max"), "errors": r.get("errors"), "unfinished": r.get("unfinished"),
            "rss_kb": r.get("rss_kb")}
best = None
for rate in rates:
    r = summary["runs"].get(f"sweep_{rate}")
    if r and r["p99_ms"] is not None and r["p99_ms"] < 100 and not r["errors"] and not r["unfinished"] \
            and (r["throughput_eps"] or 0) >= 0.95 * rate:
        best = rate
summary["highest_rate_p99_under_100ms"] = best
json.dump(summary, open(os.path.join(out, "summary.json"), "w"), indent=2)
for k, v in summary["runs"].items():
    print(f"{k:24s} offered {v['offered_eps']} eps, got {v['throughput_eps']} eps, p50 {v['p50_ms']} ms, "
          f"p99 {v['p99_ms']} ms, errors {v['errors']}, unfinished {v['unfinished']}")
print("highest swept rate with p99 < 100 ms:", best)
PY
echo "results in $OUT"
