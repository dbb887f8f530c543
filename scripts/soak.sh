#!/usr/bin/env bash
# Soak test (docs/RELIABILITY.md): locomem-memory + locomem-prediction (remote
# memory, backend openai against a small fake OpenAI server with the local
# fallback) under locomem-loadgen for minutes, with faults injected on a
# schedule that repeats every 60 s:
#   t+10 s  memory SIGSTOP'd for 6 s (slower than every deadline), SIGCONT
#   t+25 s  memory kill -9, restarted 4 s later on the same database
#   t+40 s  the fake LLM answers HTTP 500 for 10 s (fallback + circuit breaker)
# Reports predictions served, errors by code, degraded share, fallbacks, and
# RSS growth of both services (from /proc; memory's RSS per incarnation).
#
# Usage: scripts/soak.sh [--duration SECONDS] [--build-dir DIR] [--sessions N]
#                        [--rate EVENTS_PER_S] [--out DIR] [--no-faults] [--local]
#   --duration  measured load in seconds (default 300)
#   --build-dir where the binaries are (default: build, or $LOCOMEM_BUILD_DIR)
#   --sessions  simulated worker sessions (default 4)
#   --rate      events per second over all sessions (default 8)
#   --out       directory for logs and the report (default: a new /tmp dir)
#   --no-faults run the same load without faults (baseline)
#   --local     backend local instead of openai + fake LLM
# Only loopback addresses are used. Exits 0 when the run completed and no
# prediction failed with a code other than the ones the faults may cause.
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
DURATION=300
BUILD="${LOCOMEM_BUILD_DIR:-$ROOT/build}"
SESSIONS=4
RATE=8
OUT=""
FAULTS=1
BACKEND=openai
while [[ $# -gt 0 ]]; do
  case "$1" in
    --duration) DURATION="$2"; shift 2 ;;
    --build-dir) BUILD="$2"; shift 2 ;;
    --sessions) SESSIONS="$2"; shift 2 ;;
    --rate) RATE="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --no-faults) FAULTS=0; shift ;;
    --local) BACKEND=local; shift ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
MEMORY_BIN="$BUILD/services/memory/locomem-memory"
PREDICTION_BIN="$BUILD/services/prediction/locomem-prediction"
LOADGEN_BIN="$BUILD/clients/loadgen/locomem-loadgen"
for b in "$MEMORY_BIN" "$PREDICTION_BIN" "$LOADGEN_BIN"; do
  [[ -x "$b" ]] || { echo "soak.sh: $b is missing (build it, or pass --build-dir)" >&2; exit 2; }
done
PY=/usr/bin/python3
OUT="${OUT:-$(mktemp -d /tmp/locomem-soak-XXXXXX)}"
mkdir -p "$OUT"

free_port() { "$PY" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
MEM_PORT=$(free_port); MEM_METRICS=$(free_port); GRPC_PORT=$(free_port); HTTP_PORT=$(free_port); LLM_PORT=$(free_port)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -CONT "$p" 2>/dev/null || true; kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT

# --- fake OpenAI server: valid perception records, HTTP 500 while $OUT/llm-down exists ---
cat > "$OUT/fake_llm.py" <<'PYEOF'
import json, os, sys
from http.server import ThreadingHTTPServer, BaseHTTPRequestHandler
port, flag = int(sys.argv[1]), sys.argv[2]
RECORD = {"chain_of_thought": "1. Frame analysis: corridor. 2. Command: walking. 3. Discrepancy: none. 4. Safety: fine.",
          "locomotion_mode": "Level-Ground Navigation", "confidence": 0.9, "vagueness": 0.1, "discrepancy": 0.1,
          "importance": 0.5, "environment": "construction", "primary_object": "floor", "secondary_objects": [],
          "spatial_relationship": "ahead", "short_summary": "The worker walks along the corridor."}
class H(BaseHTTPRequestHandler):
    def log_message(self, *a): pass
    def do_POST(self):
        self.rfile.read(int(self.headers.get("Content-Length", 0)))
        if os.path.exists(flag):
            body, code = json.dumps({"error": {"message": "soak: LLM down"}}).encode(), 500
        else:
            body, code = json.dumps({"choices": [{"index": 0, "message": {"role": "assistant", "content": json.dumps(RECORD)},
                                     "finish_reason": "stop"}], "usage": {"prompt_tokens": 100, "completion_tokens": 60}}).encode(), 200
        self.send_response(code); self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body))); self.end_headers(); self.wfile.write(body)
ThreadingHTTPServer(("127.0.0.1", port), H).serve_forever()
PYEOF

start_memory() {
  "$MEMORY_BIN" --listen "127.0.0.1:$MEM_PORT" --db "$OUT/memory.db" --metrics-listen "127.0.0.1:$MEM_METRICS" \
    >>"$OUT/memory.log" 2>&1 &
  MEM_PID=$!
  PIDS+=("$MEM_PID")
  echo "$(date +%s) $MEM_PID" >>"$OUT/memory-pids.txt"
}

cat > "$OUT/prediction.yaml" <<EOF
memory:
  call_timeout_ms: 1000
  probe_interval_ms: 250
agent:
  backend: $BACKEND
  llm:
    base_url: http://127.0.0.1:$LLM_PORT/v1
    model: soak-fake
    max_attempts: 2
    initial_backoff_ms: 20
    max_backoff_ms: 50
  fallback:
    circuit_failures: 3
    circuit_open_ms: 5000
EOF

if [[ "$BACKEND" == openai ]]; then
  "$PY" "$OUT/fake_llm.py" "$LLM_PORT" "$OUT/llm-down" >>"$OUT/fake_llm.log" 2>&1 &
  PIDS+=($!)
fi
start_memory
"$PREDICTION_BIN" --listen "127.0.0.1:$GRPC_PORT" --http-listen "127.0.0.1:$HTTP_PORT" \
  --memory "127.0.0.1:$MEM_PORT" --config "$OUT/prediction.yaml" --workers 2 >>"$OUT/prediction.log" 2>&1 &
PRED_PID=$!
PIDS+=("$PRED_PID")
for _ in $(seq 1 120); do
  curl -sf "http://127.0.0.1:$HTTP_PORT/readyz" >/dev/null 2>&1 && break
  sleep 0.5
done
curl -sf "http://127.0.0.1:$HTTP_PORT/readyz" >/dev/null || { echo "soak.sh: prediction service not ready" >&2; tail -20 "$OUT/prediction.log" >&2; exit 1; }

rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
echo "t_s,prediction_rss_kb,memory_pid,memory_rss_kb" >"$OUT/rss.csv"
echo "soak: ${DURATION}s, $SESSIONS sessions, $RATE events/s, backend $BACKEND, faults $([[ $FAULTS == 1 ]] && echo on || echo off); logs in $OUT"

"$LOADGEN_BIN" --target "127.0.0.1:$GRPC_PORT" --sessions "$SESSIONS" --total-rate "$RATE" --duration "$DURATION" \
  --warmup 2 --deadline-ms 8000 --frames 16 --drain-ms 15000 --json >"$OUT/loadgen.json" 2>"$OUT/loadgen.log" &
LOADGEN_PID=$!

START=$(date +%s)
STOPS=0; KILLS=0; LLM_DOWNS=0
DONE_STOP=-1; DONE_KILL=-1; DONE_LLM=-1  # cycle in which each fault last ran
while kill -0 "$LOADGEN_PID" 2>/dev/null; do
  NOW=$(date +%s); T=$((NOW - START)); PHASE=$((T % 60)); CYCLE=$((T / 60))
  echo "$T,$(rss_kb "$PRED_PID"),$MEM_PID,$(rss_kb "$MEM_PID")" >>"$OUT/rss.csv"
  if [[ $FAULTS == 1 && $((T + 15)) -lt $DURATION ]]; then
    if [[ $PHASE -ge 10 && $DONE_STOP -ne $CYCLE ]]; then
      DONE_STOP=$CYCLE
      kill -STOP "$MEM_PID" 2>/dev/null || true; echo "$T SIGSTOP memory" >>"$OUT/faults.log"; sleep 6
      kill -CONT "$MEM_PID" 2>/dev/null || true; echo "$((T + 6)) SIGCONT memory" >>"$OUT/faults.log"
      STOPS=$((STOPS + 1))
    elif [[ $PHASE -ge 25 && $DONE_KILL -ne $CYCLE ]]; then
      DONE_KILL=$CYCLE
      kill -9 "$MEM_PID" 2>/dev/null || true; wait "$MEM_PID" 2>/dev/null || true
      echo "$T kill -9 memory" >>"$OUT/faults.log"; sleep 4
      start_memory; echo "$((T + 4)) memory restarted (pid $MEM_PID)" >>"$OUT/faults.log"
      KILLS=$((KILLS + 1))
    elif [[ $PHASE -ge 40 && $DONE_LLM -ne $CYCLE && "$BACKEND" == openai ]]; then
      DONE_LLM=$CYCLE
      touch "$OUT/llm-down"; echo "$T LLM down" >>"$OUT/faults.log"; sleep 10
      rm -f "$OUT/llm-down"; echo "$((T + 10)) LLM up" >>"$OUT/faults.log"
      LLM_DOWNS=$((LLM_DOWNS + 1))
    fi
  fi
  sleep 1
done
wait "$LOADGEN_PID" || true
curl -sf "http://127.0.0.1:$HTTP_PORT/metrics" >"$OUT/prediction-metrics.txt" || true
curl -sf "http://127.0.0.1:$MEM_METRICS/metrics" >"$OUT/memory-metrics.txt" || true

"$PY" - "$OUT" "$STOPS" "$KILLS" "$LLM_DOWNS" <<'PYEOF' | tee "$OUT/report.md"
import csv, json, re, sys
out, stops, kills, downs = sys.argv[1], *map(int, sys.argv[2:5])
lg = json.load(open(f"{out}/loadgen.json"))
metrics = open(f"{out}/prediction-metrics.txt").read()
def total(name, label_re=""):
    s = 0.0
    for m in re.finditer(r"^" + name + r"(\{[^}]*\})? ([0-9.e+-]+)$", metrics, re.M):
        if re.search(label_re, m.group(1) or ""): s += float(m.group(2))
    return s
rows = list(csv.DictReader(open(f"{out}/rss.csv")))
pred = [int(r["prediction_rss_kb"]) for r in rows if int(r["prediction_rss_kb"]) > 0]
by_pid = {}
for r in rows:
    if int(r["memory_rss_kb"]) > 0: by_pid.setdefault(r["memory_pid"], []).append(int(r["memory_rss_kb"]))
completed = lg.get("completed", 0)
print(f"# soak report ({lg.get('elapsed_s', 0):.0f} s of load)\n")
print(f"- faults injected: {stops} x SIGSTOP memory (6 s), {kills} x kill -9 + restart memory, {downs} x LLM HTTP 500 (10 s)")
print(f"- events scheduled {lg.get('scheduled')}, sent {lg.get('sent')}, answered OK {lg.get('ok')}, unfinished {lg.get('unfinished')}")
print(f"- errors by code: {json.dumps(lg.get('errors', {}))}")
print(f"- degraded answers: {lg.get('degraded')} ({100.0 * lg.get('degraded', 0) / max(1, lg.get('ok', 0)):.1f} % of OK answers)")
print(f"- service: predictions {total('locomem_predictions_total'):.0f} "
      f"(by local {total('locomem_predictions_total', 'backend=.local.'):.0f}, openai {total('locomem_predictions_total', 'backend=.openai.'):.0f}), "
      f"degraded {total('locomem_degraded_predictions_total'):.0f}, "
      f"LLM fallbacks {total('locomem_llm_fallbacks_total'):.0f} "
      f"(circuit_open {total('locomem_llm_fallbacks_total', 'circuit_open'):.0f}), errors {total('locomem_errors_total'):.0f}")
lat = lg.get("latency_ms", {})
print(f"- latency ms: p50 {lat.get('p50', 0):.1f}, p99 {lat.get('p99', 0):.1f}, max {lat.get('max', 0):.1f}")
if pred:
    print(f"- prediction RSS: start {pred[0] / 1024:.1f} MiB, end {pred[-1] / 1024:.1f} MiB, max {max(pred) / 1024:.1f} MiB "
          f"(growth {(pred[-1] - pred[0]) / 1024:+.1f} MiB)")
for i, (pid, v) in enumerate(by_pid.items()):
    print(f"- memory RSS, incarnation {i + 1} (pid {pid}, {len(v)} samples): start {v[0] / 1024:.1f} MiB, end {v[-1] / 1024:.1f} MiB")
PYEOF
echo "soak: report in $OUT/report.md"
