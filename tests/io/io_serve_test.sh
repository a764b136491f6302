#!/usr/bin/env bash
# `gradeflow serve --io modbus` (docs/io.md): the live server with the plant behind Modbus TCP.
# `gradeflow simulate --modbus-listen` makes the quadruple tank and its PI loops a device; the
# server runs the library's A-B change against it over REST, 20 times faster than real time on
# both sides, and it ends at grade B. Then the device stops answering (SIGSTOP): one connection
# alarm (not one per tag), bad tags, no current grade, so a start is refused; once it answers
# again the alarm clears. It stops again in the middle of B-A, and the change still ends at
# grade A with every write confirmed. And the command line refuses what does not fit, naming it.
#
# With a store, the server is killed (SIGKILL) in the middle of A-B and started again: the run
# is restored held with its tags owned, and once resumed it ends at grade B.
#
#   tests/io/io_serve_test.sh PATH/TO/gradeflow SOURCE_DIR
set -uo pipefail

if [[ $# -ne 2 || ! -x "$1" || ! -d "$2" ]]; then
  echo "usage: $0 PATH/TO/gradeflow SOURCE_DIR" >&2
  exit 2
fi
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
src="$(cd "$2" && pwd)"
suite=io_serve_test.sh
# shellcheck source=tests/lib/checks.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")/../lib" && pwd)/checks.sh"

device_map="$src/examples/io/quadtank-device.json"
library="$src/library/quadtank"

# ---- what does not fit -------------------------------------------------------------------------
run "serve --io foo" 2 serve --plant quadtank --io foo --map "$src/examples/io/quadtank-client.json" --port 0
has "names the only field I/O" err '--io foo: the only field I/O is "modbus"'
run "serve --io with --grade" 1 serve --plant quadtank --grade B --io modbus --map "$src/examples/io/quadtank-client.json" --port 0
has "the grade is the device's" err "--grade, --mismatch, --disturb and --noise apply to a simulated plant only"
echo '{"device": {"host": "127.0.0.1"}, "groups": [{"name": "g", "period_ms": 0, "points": [{"tag": "x1", "table": "input", "address": 0}]}]}' >bad.json
run "serve: a map that does not fit" 1 serve --plant quadtank --io modbus --map bad.json --port 0
has "names the file and the place" err "bad.json: groups[0]"

# ---- the device and the server -------------------------------------------------------------------
"$bin" simulate --plant quadtank --grade A --until 100000 --speedup 20 --modbus-listen 127.0.0.1:0 \
  --map "$device_map" >device.out 2>device.err &
device=$!
server=""
cleanup() {
  kill -CONT "$device" 2>/dev/null
  kill "$device" 2>/dev/null
  [[ -n "$server" ]] && kill "$server" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
port=""
for _ in $(seq 1 400); do
  port="$(sed -n 's/.*Modbus TCP device on 127.0.0.1:\([0-9]*\).*/\1/p' device.err)"
  [[ -n "$port" ]] && break
  sleep 0.05
done
if [[ -n "$port" ]]; then ok "the device listens (port $port)"; else bad "the device did not start"; fi
python3 - "$src/examples/io/quadtank-client.json" "$port" >client.json <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); m["device"]["port"] = int(sys.argv[2]); print(json.dumps(m))
PY
"$bin" serve --plant quadtank --io modbus --map client.json --library "$library" --speed 20 --port 0 \
  --modbus-listen 127.0.0.1:0 --modbus-map "$src/examples/io/scada.json" >serve.out 2>serve.err &
server=$!
http=""
for _ in $(seq 1 400); do
  http="$(sed -n 's/.*http:\/\/127.0.0.1:\([0-9]*\)\/.*/\1/p' serve.out)"
  [[ -n "$http" ]] && break
  sleep 0.05
done
if [[ -n "$http" ]]; then ok "the server listens (port $http)"; else bad "the server did not start"; cat serve.err; fi
has "says which device" serve.out "on the device modbus 127.0.0.1:$port"
scada="$(sed -n 's/.*Modbus TCP server for SCADA on 127.0.0.1:\([0-9]*\).*/\1/p' serve.err)"
if [[ -n "$scada" ]]; then ok "the SCADA server listens (port $scada)"; else bad "no SCADA server"; cat serve.err; fi
echo "$scada" >scada.port

# One python helper for the REST calls: api(method, path, body) -> (status, json); wait_for(f, s).
cat >rest.py <<'PY'
import json, os, sys, time, urllib.request, urllib.error
BASE = "http://127.0.0.1:" + open("http.port").read().strip() + "/api/v1"
def api(method, path, body=None):
    h = {"Content-Type": "application/json"}
    if os.path.exists("key"):
        h["Authorization"] = "Bearer " + open("key").read().strip()
    req = urllib.request.Request(BASE + path, method=method, data=None if body is None else json.dumps(body).encode(),
                                 headers=h)
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"null")
def wait_for(f, seconds, what):
    end = time.time() + seconds
    while time.time() < end:
        v = f()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError("not within %g s: %s" % (seconds, what))
def modbus(fc, payload):
    """One Modbus TCP request to gradeflow's SCADA server: (function code or exception, data)."""
    import socket, struct
    port = int(open("scada.port").read())
    with socket.create_connection(("127.0.0.1", port), timeout=5) as c:
        c.sendall(struct.pack(">HHHB", 7, 0, 1 + len(payload) + 1, 1) + bytes([fc]) + payload)
        def take(n):
            got = b""
            while len(got) < n:
                more = c.recv(n - len(got))
                if not more:
                    raise AssertionError("the SCADA server closed the connection")
                got += more
            return got
        head = take(7)
        body = take(struct.unpack(">H", head[4:6])[0] - 1)
        return body[0], body[1:]
def input_registers(address, count):
    import struct
    fc, data = modbus(4, struct.pack(">HH", address, count))
    assert fc == 4, (fc, data)
    return list(struct.unpack(">%dH" % count, data[1:]))
def write_float(address, v):
    """@returns 0, or the exception code."""
    import struct
    regs = struct.pack(">f", v)
    fc, data = modbus(16, struct.pack(">HHB", address, 2, 4) + regs)
    return 0 if fc == 16 else data[0]
def tag(name):
    s, t = api("GET", "/tags/" + name)
    assert s == 200, (s, t)
    return t
PY
echo "$http" >http.port

py "the plant at grade A, read from the device" '
import sys; sys.path.insert(0, ".")
from rest import *
s, p = api("GET", "/plant")
assert s == 200, (s, p)
assert p["field"]["device"].startswith("modbus 127.0.0.1:"), p["field"]
wait_for(lambda: api("GET", "/plant")[1]["current_grade"] is not None, 10, "a current grade")
s, p = api("GET", "/plant")
assert p["field"]["connected"] is True, p["field"]
assert p["current_grade"] == "A", p["current_grade"]
s, loops = api("GET", "/loops")
names = [l["name"] for l in loops["loops"]]
assert names == ["LC1", "LC2"], names
lc1 = loops["loops"][0]
assert abs(lc1["sp"] - 7) < 1e-6 and abs(lc1["pv"] - 7) < 0.05, lc1
x1 = tag("x1")
assert x1["quality"] == "good" and x1["role"] == "device (read over Modbus)", x1
s, a = api("GET", "/alarms")
assert [x for x in a["alarms"] if x["active"]] == [], a
'

py "A-B over Modbus ends at grade B" '
import sys; sys.path.insert(0, ".")
from rest import *
s, r = api("POST", "/runs", {"chart": "A-B", "mode": "auto", "user": "op1"})
assert s == 201, (s, r)
wait_for(lambda: api("GET", "/runs/" + r["id"])[1]["run_state"] == "complete", 60, "A-B complete")
at = lambda: all(abs(tag(n)["value"] - b) < 0.05 for n, b in (("x1", 9.0), ("x2", 12.0)))
wait_for(at, 20, "x1 = 9, x2 = 12 (grade B) within 0.05 cm: x1 = %g, x2 = %g" % (tag("x1")["value"], tag("x2")["value"]))
# The grade is every state within its band: x3 and x4 may settle after x1 and x2 (a slow run,
# under the sanitizers).
wait_for(lambda: api("GET", "/plant")[1]["current_grade"] == "B", 20,
         "the plant at grade B: %s" % api("GET", "/plant")[1]["current_grade"])
s, p = api("GET", "/plant")
assert p["field"]["refused_writes"] == 0 and p["field"]["writes"] > 0, p["field"]
'

py "a SCADA reads the run state and writes a set point through gradeflow to the device" '
import sys, struct; sys.path.insert(0, ".")
from rest import *
status = input_registers(100, 8)  # examples/io/scada.json: run_state, grade, target, pending, alarms…
assert status[0] == 4 and status[1] == 2 and status[2] == 0, status  # complete, at B (the 2nd grade), no target
assert write_float(0, 25.0) == 3, "outside [0, 20]: illegal data value"
writes = api("GET", "/plant")[1]["field"]["writes"]
assert write_float(0, 9.25) == 0
t = tag("LC1.sp")
assert abs(t["value"] - 9.25) < 1e-6 and t["writer"] == "scada", t
wait_for(lambda: api("GET", "/plant")[1]["field"]["writes"] > writes, 10, "the device confirms the write")
assert write_float(0, 9.0) == 0
wait_for(lambda: api("GET", "/plant")[1]["field"]["writes"] > writes + 1, 10, "the device confirms the second")
'

# ---- the device stops answering (SIGSTOP), then comes back ----------------------------------------
kill -STOP "$device"
py "a stopped device: one connection alarm, bad tags, no grade, and a start is refused" '
import sys; sys.path.insert(0, ".")
from rest import *
def io_alarm():
    s, a = api("GET", "/alarms")
    return [x for x in a["alarms"] if x["kind"] == "io" and x["active"]]
al = wait_for(io_alarm, 15, "the connection alarm")
assert "no connection to the device" in al[0]["message"], al
assert tag("x1")["quality"] == "bad", tag("x1")
s, a = api("GET", "/alarms")
flood = [x for x in a["alarms"] if x["kind"] == "bad-quality"]
assert flood == [], ("one connection alarm, not one per tag", flood[:3])
s, p = api("GET", "/plant")
assert p["current_grade"] is None and p["field"]["connected"] is False, (p["current_grade"], p["field"])
s, r = api("POST", "/runs", {"chart": "B-A", "mode": "auto", "user": "op1"})
assert s == 409 and r["current_grade"] is None, (s, r)
'
kill -CONT "$device"
py "the device back: the alarm clears, the plant is at grade B again" '
import sys; sys.path.insert(0, ".")
from rest import *
wait_for(lambda: api("GET", "/plant")[1]["current_grade"] == "B", 20, "grade B")
wait_for(lambda: [x for x in api("GET", "/alarms")[1]["alarms"] if x["kind"] == "io" and x["active"]] == [], 10,
         "the connection alarm clears")
'

py "B-A starts" '
import sys; sys.path.insert(0, ".")
from rest import *
s, r = api("POST", "/runs", {"chart": "B-A", "mode": "auto", "user": "op1"})
assert s == 201, (s, r)
open("run.id", "w").write(r["id"])
wait_for(lambda: api("GET", "/runs/" + r["id"])[1]["chart_time"] > 20, 30, "B-A under way")
'
kill -STOP "$device"
sleep 3
kill -CONT "$device"
py "the device lost in the middle of B-A: the run goes on and ends at grade A, every write confirmed" '
import sys; sys.path.insert(0, ".")
from rest import *
rid = open("run.id").read()
wait_for(lambda: api("GET", "/runs/" + rid)[1]["run_state"] == "complete", 90, "B-A complete")
at = lambda: all(abs(tag(n)["value"] - b) < 0.05 for n, b in (("x1", 7.0), ("x2", 12.0)))
wait_for(at, 60, "x1 = 7, x2 = 12 (grade A) within 0.05 cm: x1 = %g, x2 = %g" % (tag("x1")["value"], tag("x2")["value"]))
s, p = api("GET", "/plant")
assert p["field"]["refused_writes"] == 0, p["field"]
for name, sp in (("LC1.sp", 7.0), ("LC2.sp", 12.0)):
    t = tag(name)
    assert t["quality"] == "good" and abs(t["value"] - sp) < 1e-6, t
s, ev = api("GET", "/runs/" + rid + "/events?limit=10000")
io = [e for e in ev["events"] if e["type"] == "io"]
assert any("lost" in e["message"] for e in io), io
everything = [e for e in api("GET", "/events?limit=10000")[1]["events"] if e["type"] == "io"]
lost = next(e["seq"] for e in everything if "lost" in e["message"] and e.get("run") == rid)
assert any(e["message"].endswith("connected") and e["seq"] > lost for e in everything), everything
assert not any("not confirmed" in e["message"] or "refused" in e["message"] for e in everything), everything
'

kill "$server" 2>/dev/null
wait "$server" 2>/dev/null
rc=$?
if [[ "$rc" == 0 ]]; then ok "the server stops cleanly (exit 0)"; else bad "the server exit $rc"; cat serve.err; fi
server=""

# ---- recovery with field I/O: kill -9 in the middle of A-B, restart, resume -----------------------
# (The journal holds the runs, alarms and the tags' owners; the device keeps the plant.)
(umask 077; echo "io-serve-password-1" >pw)
"$bin" users add eng --role engineer --password-file pw --store records.db >out 2>err || bad "users add: $(cat err)"
"$bin" approve --library "$library" --user eng --password-file pw --store records.db >out 2>err || bad "approve: $(cat err)"
"$bin" users key add --name t --role operator --store records.db 2>err | tail -n 1 >key
[[ -s key ]] || bad "no API key: $(cat err)"
start_server() {  # start_server LOG: serve --io with the store, its HTTP port in http.port
  "$bin" serve --plant quadtank --io modbus --map client.json --library "$library" --speed 20 --port 0 \
    --store records.db >"$1" 2>&1 &
  server=$!
  http=""
  for _ in $(seq 1 400); do
    http="$(sed -n 's/.*http:\/\/127.0.0.1:\([0-9]*\)\/.*/\1/p' "$1")"
    [[ -n "$http" ]] && break
    sleep 0.05
  done
  echo "$http" >http.port
  [[ -n "$http" ]]
}
if start_server serve-store.log; then ok "serve --io with a store"; else bad "serve --io with a store did not start"; cat serve-store.log; fi
py "A-B under way" '
import sys; sys.path.insert(0, ".")
from rest import *
wait_for(lambda: api("GET", "/plant")[1]["current_grade"] == "A", 20, "grade A")
s, r = api("POST", "/runs", {"chart": "A-B", "mode": "auto"})
assert s == 201, (s, r)
open("run.id", "w").write(r["id"])
wait_for(lambda: api("GET", "/runs/" + r["id"])[1]["chart_time"] > 15, 30, "A-B under way")
owner = tag("LC1.sp")["owner"]
assert owner.startswith("chart:"), owner
open("owner", "w").write(owner)
'
kill -9 "$server"
wait "$server" 2>/dev/null
server=""
if start_server serve-restart.log; then ok "serve --io restarts on its journal"; else bad "no restart"; cat serve-restart.log; fi
has "reports the restored run" serve-restart.log "restored held"
py "restored held, its tags owned again; resumed, it ends at grade B" '
import sys; sys.path.insert(0, ".")
from rest import *
rid = open("run.id").read()
s, run = api("GET", "/runs/" + rid)
assert s == 200 and run["run_state"] == "held", (s, run.get("run_state"))
assert tag("LC1.sp")["owner"] == open("owner").read(), tag("LC1.sp")
wait_for(lambda: api("GET", "/plant")[1]["field"]["connected"], 20, "the device connected")
s, b = api("POST", "/runs/" + rid + "/commands", {"cmd": "resume", "user": "op1"})
assert s == 200, (s, b)
wait_for(lambda: api("GET", "/runs/" + rid)[1]["run_state"] == "complete", 60, "A-B complete")
at = lambda: all(abs(tag(n)["value"] - b) < 0.05 for n, b in (("x1", 9.0), ("x2", 12.0)))
wait_for(at, 60, "grade B: x1 = %g, x2 = %g" % (tag("x1")["value"], tag("x2")["value"]))
'
kill "$server" 2>/dev/null
wait "$server" 2>/dev/null
server=""
checks_done
