#!/usr/bin/env bash
# Load benchmark of `gradeflow serve` (docs/api.md, "Performance"): starts the server on
# loopback, starts a grade change, then runs bench/web_load (lateness without load, then with
# 200 WebSocket clients and a REST load). Prints the JSON results of each run.
# Usage: [SERVE_OPTS="--realtime"] bench/web_load.sh BUILD_DIR [runs] [web_load options...]
set -euo pipefail
build="${1:?usage: bench/web_load.sh BUILD_DIR [runs] [options]}"
runs="${2:-3}"
shift $(( $# >= 2 ? 2 : 1 ))
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
port=18790
lib="$root/library/quadtank"
chart=A-B
extra=()
if [[ ! -f "$lib/A-B.xml" ]]; then extra=(--chart "$root/examples/quadtank-a-to-b.xml"); chart=quadtank-a-to-b; fi
for r in $(seq "$runs"); do
  "$build/cli/gradeflow" serve --plant quadtank --grade A --library "$lib" "${extra[@]}" \
    --port "$port" --read-rate 0 --write-rate 0 --max-connections-per-address 1024 ${SERVE_OPTS:-} >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 100); do
    python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/api/v1/plant')" 2>/dev/null && break
    sleep 0.1
  done
  python3 - "$port" "$chart" <<'PY'
import json, sys, urllib.request
req = urllib.request.Request(f"http://127.0.0.1:{sys.argv[1]}/api/v1/runs",
    data=json.dumps({"chart": sys.argv[2], "mode": "auto"}).encode(),
    headers={"Content-Type": "application/json"}, method="POST")
urllib.request.urlopen(req)
PY
  "$build/bench/web_load" --port "$port" "$@"
  kill -TERM "$pid"
  wait "$pid" || true
done
