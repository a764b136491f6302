#!/usr/bin/env bash
# The whole chain over Modbus TCP (docs/io.md): `gradeflow simulate --modbus-listen` makes the
# quadruple tank and its PI loops a device; `gradeflow run --io modbus` runs the library's A-B
# change against it, paced 20 times faster than real time on both sides. The change must end
# at grade B as the in-process run does, with the same sequence of chart events; and the
# command line refuses what does not fit, naming it.
#
#   tests/io/io_cli_test.sh PATH/TO/gradeflow SOURCE_DIR
set -uo pipefail

if [[ $# -ne 2 || ! -x "$1" || ! -d "$2" ]]; then
  echo "usage: $0 PATH/TO/gradeflow SOURCE_DIR" >&2
  exit 2
fi
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
src="$(cd "$2" && pwd)"
suite=io_cli_test.sh
# shellcheck source=tests/lib/checks.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")/../lib" && pwd)/checks.sh"

chart="$src/library/quadtank/A-B.xml"
device_map="$src/examples/io/quadtank-device.json"

# ---- what does not fit ---------------------------------------------------------------------
run "run --io without --map" 2 run "$chart" --io modbus
has "names the missing map" err "--io modbus needs --map FILE"
run "run --io with a plant" 2 run "$chart" --io modbus --map x.json --plant quadtank
has "one or the other" err "excludes"
echo '{"device": {"host": "127.0.0.1"}, "groups": [{"name": "g", "period_ms": 100, "points": [{"tag": "x1", "table": "input", "address": 0, "type": "bool"}]}]}' >bad-client.json
run "run: a map that does not fit" 1 run "$chart" --io modbus --map bad-client.json
has "names the file, the point and the problem" err "bad-client.json: groups[0].points[0] (x1): a bool is a coil or a discrete input, not a input register"
echo '{"points": [{"tag": "x1", "table": "holding", "address": 0, "type": "float32", "access": "read-write"}, {"tag": "nope", "table": "input", "address": 0}]}' >bad-device.json
run "simulate: a map against the plant's tags" 1 simulate --plant quadtank --until 1 --modbus-listen 127.0.0.1:0 --map bad-device.json
has "a measured tag is not writable" err "tag x1 is measured by the plant: it cannot be written over Modbus"
has "an unknown tag" err "the plant has no tag nope"
run "simulate: a bad address" 2 simulate --plant quadtank --until 1 --modbus-listen localhost --map "$device_map"
has "names the option" err "expected ADDRESS:PORT"

# The simulated plant as a device, in the background (its pid in $device), and a client map
# for it in CLIENT_MAP: start_device NAME UNTIL CLIENT_MAP [simulate options...].
start_device() {
  local name="$1" until="$2" map="$3" port=""
  shift 3
  "$bin" simulate --plant quadtank --grade A --until "$until" --speedup 20 --modbus-listen 127.0.0.1:0 \
    --map "$device_map" "$@" >"$name.out" 2>"$name.err" &
  device=$!
  for _ in $(seq 1 100); do
    port="$(sed -n 's/.*Modbus TCP device on 127.0.0.1:\([0-9]*\).*/\1/p' "$name.err")"
    [[ -n "$port" ]] && break
    sleep 0.05
  done
  if [[ -n "$port" ]]; then ok "$name listens (port $port)"; else bad "$name did not start"; fi
  python3 - "$src/examples/io/quadtank-client.json" "$port" >"$map" <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); m["device"]["port"] = int(sys.argv[2]); print(json.dumps(m))
PY
}

# ---- A-B through Modbus against the simulated plant ------------------------------------------
start_device device 400 client.json
run "A-B over Modbus" 0 run "$chart" --io modbus --map client.json --speedup 20 --until 100 --events io.jsonl \
  --trend io.csv --every 1 --quiet
kill "$device" 2>/dev/null
wait "$device" 2>/dev/null
run "A-B in process" 0 run "$chart" --plant quadtank --grade A --until 100 --events sim.jsonl --trend sim.csv --every 1 --quiet
py "ends at grade B as in process" '
import csv, sys
def last(p):
    rows = list(csv.DictReader(open(p)))
    return rows[-1]
io, sim = last("io.csv"), last("sim.csv")
for tag, b in (("x1", 9.0), ("x2", 12.0)):
    v, s = float(io[tag]), float(sim[tag])
    assert abs(v - b) < 0.05, f"{tag} = {v} over Modbus, grade B {b}"
    assert abs(v - s) < 0.05, f"{tag} = {v} over Modbus, {s} in process"
assert io["io.connected"] == "1", io["io.connected"]
assert float(io["io.refused_writes"]) == 0, io["io.refused_writes"]
'
py "the same chart events, in the same order" '
import json
def seq(p):  # the chart events (the communication events aside: a condition held on bad tags)
    out = []
    for line in open(p):
        e = json.loads(line)
        if e["type"] in ("activation", "deactivation", "firing", "run-state", "command"):
            out.append((e["type"], e.get("step") or e.get("transition") or e.get("state") or json.dumps(e.get("command"))))
    return out
io, sim = seq("io.jsonl"), seq("sim.jsonl")
assert len(io) > 50, len(io)
assert io == sim, next(((i, a, b) for i, (a, b) in enumerate(zip(io, sim)) if a != b), (len(io), len(sim)))
'

# ---- a tag set before the run reaches the device -----------------------------------------------
start_device device2 60 client2.json --trend device.csv --every 1
run "--set over Modbus" 0 run "$chart" --io modbus --map client2.json --no-start --set LC1.sp=8.5 --speedup 20 --until 20 --quiet
hasnt "every write confirmed" err "was not confirmed"
wait "$device" 2>/dev/null
py "the device has the value set before the run" '
import csv
rows = list(csv.DictReader(open("device.csv")))
assert float(rows[-1]["LC1.sp"]) == 8.5, rows[-1]["LC1.sp"]
assert float(rows[0]["LC1.sp"]) == 7, rows[0]["LC1.sp"]
'

# ---- no device: the tags are bad and the chart waits -------------------------------------------
python3 - "$src/examples/io/quadtank-client.json" >nodevice.json <<'PY'
import json, socket, sys
s = socket.socket(); s.bind(("127.0.0.1", 0)); port = s.getsockname()[1]; s.close()
m = json.load(open(sys.argv[1])); m["device"]["port"] = port; m["device"]["reconnect_ms"] = [50, 200]; print(json.dumps(m))
PY
run "no device: the run goes on" 0 run "$chart" --io modbus --map nodevice.json --speedup 1 --until 1 --events none.jsonl --quiet
py "no device: the start is held (its condition reads bad tags)" '
import json
fired = [json.loads(l) for l in open("none.jsonl")]
assert any(e["type"] == "activation" and e.get("step") == "Grade_A" for e in fired), fired[:5]
assert not any(e["type"] == "firing" for e in fired), [e for e in fired if e["type"] == "firing"][:3]
'

checks_done
