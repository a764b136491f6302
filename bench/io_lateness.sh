#!/usr/bin/env bash
# Effect of field I/O on the control loop (docs/io.md, "Speed"): the loop's lateness p50/p99/max
# (GET /api/v1/plant, loop.lateness_us) and its own work per scan (loop.scan_us) over one grade
# change A -> B in automatic mode, in three set-ups, alternating, several runs each:
#   sim    gradeflow serve with the simulated plant in process;
#   io     gradeflow serve --io modbus against `gradeflow simulate --modbus-listen` (the plant
#          as a device, on the same machine, at the same speed), polled every 100/200 ms;
#   scada  as io, and a SCADA client reading 28 registers of the --modbus-listen server
#          every 10 ms throughout.
# Prints every run and the medians as JSON. Both processes share the machine's cores: the
# device's simulation is part of what the loop competes with.
#
#   bench/io_lateness.sh BUILD_DIR [RUNS=3] [SPEED=10]
set -euo pipefail
build="${1:?usage: bench/io_lateness.sh BUILD_DIR [RUNS] [SPEED]}"
runs="${2:-3}"
speed="${3:-10}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
gf="$build/cli/gradeflow"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/gradeflow-io-bench.XXXXXX")"
pids=()
trap 'for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done; rm -rf "$tmp"' EXIT

wait_for_text() {  # wait_for_text FILE SED_EXPRESSION: prints the match
  local v=""
  for _ in $(seq 400); do
    v=$(sed -n "$2" "$1" 2>/dev/null)
    [[ -n "$v" ]] && break
    sleep 0.05
  done
  echo "$v"
}

one_run() {  # one_run MODE: prints "p50 p99 max scans scan_p50 scan_p99 scan_max"
  local mode="$1" args=()
  pids=()
  if [[ "$mode" != sim ]]; then
    "$gf" simulate --plant quadtank --grade A --until 100000 --speedup "$speed" --modbus-listen 127.0.0.1:0 \
      --map "$root/examples/io/quadtank-device.json" >"$tmp/device.out" 2>"$tmp/device.err" &
    pids+=($!)
    local dport
    dport=$(wait_for_text "$tmp/device.err" 's/.*Modbus TCP device on 127.0.0.1:\([0-9]*\).*/\1/p')
    python3 - "$root/examples/io/quadtank-client.json" "$dport" >"$tmp/client.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); m["device"]["port"] = int(sys.argv[2]); print(json.dumps(m))
PY
    args=(--io modbus --map "$tmp/client.json" --modbus-listen 127.0.0.1:0 --modbus-map "$root/examples/io/scada.json")
  else
    args=(--grade A)
  fi
  rm -f "$tmp/serve.log"
  "$gf" serve --plant quadtank --library "$root/library/quadtank" --port 0 --speed "$speed" \
    --read-rate 0 --write-rate 0 "${args[@]}" >"$tmp/serve.log" 2>&1 &
  pids+=($!)
  local port scada=""
  port=$(wait_for_text "$tmp/serve.log" 's|.*http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p')
  [[ "$mode" == scada ]] && scada=$(wait_for_text "$tmp/serve.log" 's/.*Modbus TCP server for SCADA on 127.0.0.1:\([0-9]*\).*/\1/p')
  python3 - "$port" "$scada" <<'PY'
import json, socket, struct, sys, threading, time, urllib.request
base, scada = f"http://127.0.0.1:{sys.argv[1]}", sys.argv[2]
def call(method, path, body=None):
    data, h = None, {}
    if body is not None:
        data, h = json.dumps(body).encode(), {"Content-Type": "application/json"}
    with urllib.request.urlopen(urllib.request.Request(base + path, data=data, method=method, headers=h)) as r:
        return json.loads(r.read() or b"null")
done = threading.Event()
polls = [0]
def poll():  # a SCADA: input registers 0-7 and 100-107, holding 0-11, every 10 ms
    c = socket.create_connection(("127.0.0.1", int(scada)))
    tid = 0
    def ask(fc, a, n):
        nonlocal tid
        tid = (tid + 1) % 65536
        c.sendall(struct.pack(">HHHBBHH", tid, 0, 6, 1, fc, a, n))
        head = c.recv(7)
        need = struct.unpack(">H", head[4:6])[0] - 1
        got = b""
        while len(got) < need:
            got += c.recv(need - len(got))
    while not done.is_set():
        ask(4, 0, 8); ask(4, 100, 8); ask(3, 0, 12)
        polls[0] += 1
        time.sleep(0.01)
if scada:
    threading.Thread(target=poll, daemon=True).start()
for _ in range(100):  # the plant at grade A (over Modbus: once the device has answered)
    if call("GET", "/api/v1/plant")["current_grade"] == "A":
        break
    time.sleep(0.1)
call("POST", "/api/v1/stats/reset")
call("POST", "/api/v1/runs", {"chart": "A-B", "mode": "auto"})
while call("GET", "/api/v1/runs/r1")["run_state"] not in ("complete", "stopped", "aborted"):
    time.sleep(0.1)
done.set()
l = call("GET", "/api/v1/plant")["loop"]
print(l["lateness_us"]["p50"], l["lateness_us"]["p99"], l["lateness_us"]["max"], l["scans"],
      l["scan_us"]["p50"], l["scan_us"]["p99"], l["scan_us"]["max"], polls[0])
PY
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; wait "$p" 2>/dev/null || true; done
  pids=()
}

declare -A rows
for r in $(seq "$runs"); do
  for mode in sim io scada; do
    line="$(one_run "$mode")"
    rows[$mode]+="$line;"
    echo "run $r $mode: lateness p50 p99 max, scans, scan work p50 p99 max (us), SCADA polls: $line" >&2
  done
done
python3 - "$speed" "${rows[sim]}" "${rows[io]}" "${rows[scada]}" <<'PY'
import json, statistics, sys
speed = float(sys.argv[1])
parse = lambda s: [list(map(float, x.split())) for x in s.split(";") if x.strip()]
med = lambda rows, i: statistics.median(r[i] for r in rows)
summary = lambda rows: {"p50_us": med(rows, 0), "p99_us": med(rows, 1), "max_us": med(rows, 2),
                        "scan_p50_us": med(rows, 4), "scan_p99_us": med(rows, 5), "scan_max_us": med(rows, 6),
                        "scada_polls": med(rows, 7), "runs": rows}
out = {"speed": speed, "sim": summary(parse(sys.argv[2])), "io": summary(parse(sys.argv[3])),
       "scada": summary(parse(sys.argv[4]))}
print(json.dumps(out, indent=1))
PY
