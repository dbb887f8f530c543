#!/usr/bin/env bash
# The README run command. On a fresh Debian 12 machine: installs the
# dependencies, builds (Release, into build/), starts locomem-prediction with
# the local backend and embedded memory, renders a short synthetic walk with
# locomem-synth, replays it through gRPC (StreamPredict, C++ example client)
# and through REST (curl multipart), prints each prediction with its
# reasoning, and leaves the service running. No network access or API key is
# needed after the packages are installed.
#
#   scripts/demo.sh                 # defaults below
#   BUILD_DIR=... LOCOMEM_DEMO_GRPC=127.0.0.1:50051 LOCOMEM_DEMO_HTTP=127.0.0.1:8080 scripts/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

BUILD_DIR=${BUILD_DIR:-build}
GRPC=${LOCOMEM_DEMO_GRPC:-127.0.0.1:50051}
HTTP=${LOCOMEM_DEMO_HTTP:-127.0.0.1:8080}
EVENTS=${LOCOMEM_DEMO_EVENTS:-8}
DEMO_DIR=${DEMO_DIR:-$BUILD_DIR/demo}
PY=/usr/bin/python3

echo "== 1/5 dependencies"
./deploy/install-deps.sh

echo "== 2/5 build ($BUILD_DIR, Release)"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLOCOMEM_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD_DIR" --target locomem-prediction locomem-synth locomem-replay -j "$(nproc)"
BIN="$ROOT/$BUILD_DIR"

echo "== 3/5 synthetic walk ($EVENTS events)"
mkdir -p "$DEMO_DIR"
rm -rf "$DEMO_DIR/walk" "$DEMO_DIR/demo.db" "$DEMO_DIR/demo.db-wal" "$DEMO_DIR/demo.db-shm"
"$BIN/synth/locomem-synth" --out "$DEMO_DIR/walk" --events "$EVENTS" --seed 42

echo "== 4/5 start locomem-prediction (gRPC $GRPC, REST $HTTP, local backend, embedded memory)"
PIDFILE="$DEMO_DIR/prediction.pid"
if [ -f "$PIDFILE" ] && kill -0 "$(cat "$PIDFILE")" 2>/dev/null; then
  echo "stopping the previous demo instance (pid $(cat "$PIDFILE"))"
  kill -TERM "$(cat "$PIDFILE")"
  for _ in $(seq 1 100); do kill -0 "$(cat "$PIDFILE")" 2>/dev/null || break; sleep 0.1; done
fi
setsid "$BIN/services/prediction/locomem-prediction" --listen "$GRPC" --http-listen "$HTTP" \
  --memory embedded --db "$DEMO_DIR/demo.db" --backend local \
  >"$DEMO_DIR/prediction.log" 2>&1 </dev/null &
echo $! >"$PIDFILE"
for _ in $(seq 1 300); do
  if curl -sf "http://$HTTP/readyz" >/dev/null 2>&1; then break; fi
  if ! kill -0 "$(cat "$PIDFILE")" 2>/dev/null; then
    echo "locomem-prediction exited; its log:" >&2
    cat "$DEMO_DIR/prediction.log" >&2
    exit 1
  fi
  sleep 0.2
done
curl -sf "http://$HTTP/readyz" >/dev/null || { echo "locomem-prediction is not ready; see $DEMO_DIR/prediction.log" >&2; exit 1; }

echo "== 5/5 replay"
echo "-- gRPC StreamPredict (session demo-grpc)"
"$BIN/clients/examples/locomem-replay" --target "$GRPC" --dataset "$DEMO_DIR/walk" --stream --session demo-grpc

echo "-- REST POST /v1/predict, multipart (session demo-rest)"
"$PY" - "$DEMO_DIR/walk" <<'PYEOF' | while IFS=$'\t' read -r id ts command truth; do
import json, sys
for e in json.load(open(sys.argv[1] + "/data.json")):
    h, m, s = e["timestamp_start"].split(":")
    print("\t".join([e["id"], str(int(h) * 3600 + int(m) * 60 + float(s)), e["command"], e["locomotion_mode"]]))
PYEOF
  curl -s -F "grid=@$DEMO_DIR/walk/images/$id.jpg" -F "command=$command" -F session_id=demo-rest \
    -F "timestamp=$ts" -F replay=true -F "event_id=rest-$id" "http://$HTTP/v1/predict" |
    "$PY" -c '
import json, sys
r = json.load(sys.stdin)
cmd, ts, truth = sys.argv[1], float(sys.argv[2]), sys.argv[3]
if "error" in r:
    print("[%8.3fs] %-40s -> ERROR %s" % (ts, "\"%s\"" % cmd, r["error"]["message"])); sys.exit(0)
p = r["perception"]
flags = (" refined" if r.get("refined") else "") + (" GUARD" if r["guard"].get("overridden") else "")
if p.get("needsConfirmation") or r["guard"].get("needsConfirmation"):
    flags += " CONFIRM: " + (p.get("confirmationReason") or "the guard answered the conservative mode")
print("[%8.3fs] %-40s -> %-34s conf %.2f%s" % (ts, "\"%s\"" % cmd, p["modeName"], p["scores"]["confidence"], flags))
print("            truth: %s" % truth)
for line in p.get("chainOfThought", "").splitlines():
    print("            | " + line)
' "$command" "$ts" "$truth"
done

ONE=$(ls "$DEMO_DIR/walk/images" | head -n 1)
cat <<MSG

locomem-prediction is running (pid $(cat "$PIDFILE"), log $DEMO_DIR/prediction.log).
Try it:
  curl -s -F grid=@$DEMO_DIR/walk/images/$ONE -F command="I'm climbing down the ladder" -F session_id=me http://$HTTP/v1/predict
    (a ladder command over frames memory knows as level walking: perception.needsConfirmation, and
     perception.conflict with both candidates, docs/SAFETY.md "Conflict and confirmation")
  curl -s http://$HTTP/v1/sessions/me
  curl -s http://$HTTP/metrics | grep ^locomem_
Stop it with: kill $(cat "$PIDFILE")
MSG
