#!/usr/bin/env bash
# Recovery of a real `gradeflow serve` process killed with SIGKILL (docs/recovery.md): a store
# with an engineer, the library approved, an operator API key; A -> B started semi-automatically
# over REST and its start acknowledged; kill -9 while the change waits for its next
# acknowledgement; the restarted server has the run held with the same active steps, pending
# requests, mode and plant levels, the acknowledgement among its events, no event lost; resumed,
# the change completes. A journal whose chart changed is refused (exit 6) unless
# --discard-journal, which the audit trail records; so is a journal of another plant
# configuration. An unapproved chart is refused (403). A key revoked with `gradeflow users key
# revoke` is refused by the running server at the next request.
#
#   tests/recovery/recovery_test.sh PATH/TO/gradeflow SOURCE_DIR
#
# Needs python3; exits 77 (skipped) without it.
set -uo pipefail
if [[ $# -ne 2 || ! -x "$1" ]]; then
  echo "usage: $0 PATH/TO/gradeflow SOURCE_DIR" >&2
  exit 2
fi
gf="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
src="$(cd "$2" && pwd)"
command -v python3 >/dev/null 2>&1 || { echo "recovery_test.sh: python3 not found; skipped" >&2; exit 77; }

tmp="$(mktemp -d "${TMPDIR:-/tmp}/gradeflow-recovery.XXXXXX")"
pid=""
cleanup() {
  [[ -n "$pid" ]] && kill -9 "$pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp" || exit 2
fail() { echo "FAIL: $*"; for f in serve*.log; do [[ -f $f ]] && sed "s/^/  $f: /" "$f" | tail -n 20; done; exit 1; }

db="$tmp/records.db"
cp -r "$src/library/quadtank" lib
(umask 077; echo "engineer-password-1" > pw)
"$gf" users add eng --role engineer --password-file pw --store "$db" >out 2>err || fail "users add: $(cat err)"
"$gf" approve --library lib --user eng --password-file pw --store "$db" >out 2>err || fail "approve: $(cat err)"
key="$("$gf" users key add --name t --role operator --store "$db" 2>err | tail -n 1)"
[[ -n "$key" ]] || fail "users key add printed no key: $(cat err)"
echo "ok      store, engineer, approvals, operator key"

# start_server LOG [ARGS...]: starts serve in the background; sets pid and port.
start_server() {
  local log="$1"
  shift
  "$gf" serve --plant quadtank --grade A --library lib --chart "$src/examples/quadtank-a-to-b.xml" \
    --store "$db" --port 0 --speed 20 "$@" >"$log" 2>&1 &
  pid=$!
  port=""
  for _ in $(seq 1 1200); do  # up to 60 s: a loaded machine starts slowly
    port=$(sed -n 's|.*http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' "$log")
    [[ -n "$port" ]] && return 0
    kill -0 "$pid" 2>/dev/null || return 1
    sleep 0.05
  done
  return 1
}

start_server serve1.log || fail "serve did not start"
echo "ok      serve started on port $port"

# Phase 1: start, acknowledge, wait for the next request, save what the operator sees.
python3 - "$port" "$key" <<'PY' || fail "phase 1"
import json, sys, time, urllib.request, urllib.error
base, key = f"http://127.0.0.1:{sys.argv[1]}", sys.argv[2]
def call(method, path, body=None, auth=True):
    data = None if body is None else json.dumps(body).encode()
    h = {"Content-Type": "application/json"} if data else {}
    if auth: h["Authorization"] = "Bearer " + key
    req = urllib.request.Request(base + path, data=data, method=method, headers=h)
    try:
        with urllib.request.urlopen(req, timeout=10) as r: return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e: return e.code, json.loads(e.read() or b"null")
s, b = call("GET", "/api/v1/runs", auth=False)
assert s == 401, ("access control is on with a store", s, b)
s, b = call("POST", "/api/v1/runs", {"chart": "quadtank-a-to-b", "mode": "auto"})
assert s == 403 and "is not approved" in b["error"] and "gradeflow approve" in b["error"], (s, b)
print("ok      an unapproved chart is refused:", b["error"])
s, b = call("POST", "/api/v1/runs", {"chart": "A-B", "mode": "semi"})
assert s == 201, (s, b)
run = b
for _ in range(400):
    s, run = call("GET", "/api/v1/runs/r1")
    if run["requests"]: break
    time.sleep(0.02)
first = run["requests"][0]
assert first["transition"] == "Start", run
s, b = call("POST", "/api/v1/runs/r1/commands", {"cmd": "acknowledge", "request": first["request"]})
assert s == 200, (s, b)
for _ in range(1000):
    s, run = call("GET", "/api/v1/runs/r1")
    if any(a["id"] == "Change" for a in run["active_steps"]) and run["requests"] and \
       run["requests"][0]["request"] != first["request"]:
        break
    time.sleep(0.02)
else:
    raise SystemExit("the change did not reach its next request: %s" % run)
time.sleep(0.3)  # the recorder commits within 0.05 s; the journal is at most 1 s of plant time old
s, run = call("GET", "/api/v1/runs/r1")
s, ev = call("GET", "/api/v1/runs/r1/events?limit=1000")
s, tags = call("GET", "/api/v1/tags")
levels = {t["name"]: t["value"] for t in tags["tags"] if t["name"] in ("x1", "x2", "x3", "x4")}
json.dump({"run": run, "events": ev["events"], "levels": levels, "wall": time.time()}, open("before.json", "w"))
print("ok      A-B running, start acknowledged, waiting for", run["requests"][0]["transition"])
PY
kill -9 "$pid"
killed_at=$(python3 -c 'import time; print(time.time())')
wait "$pid" 2>/dev/null
pid=""
echo "ok      server killed with SIGKILL"

# Phase 2: a changed chart makes the journal refused; the server does not start.
cp lib/A-B.xml A-B.orig
echo "<!-- edited -->" >> lib/A-B.xml
"$gf" serve --plant quadtank --grade A --library lib --store "$db" --port 0 --speed 20 >serve2.log 2>&1
rc=$?
[[ $rc -eq 6 ]] || fail "a journal whose chart changed: exit $rc, expected 6"
grep -q "the recovery journal does not fit this server: run r1: chart 'A-B' has changed since the run started" serve2.log ||
  fail "the refusal does not say why"
grep -q -- "--discard-journal" serve2.log || fail "the refusal does not name --discard-journal"
"$gf" serve --plant quadtank --config thesis-ch4 --grade P0 --library lib --store "$db" --port 0 \
  --speed 20 >serve2b.log 2>&1
rc=$?
[[ $rc -eq 6 ]] || fail "a journal of another plant configuration: exit $rc, expected 6"
grep -q "the recovery journal does not fit this server: it was saved for config 'thesis-ch3', this server runs config 'thesis-ch4'" serve2b.log ||
  fail "the refusal does not name the configuration: $(cat serve2b.log)"
cp A-B.orig lib/A-B.xml
echo "ok      a journal that does not fit is refused (exit 6): changed chart, other configuration"

# Phase 3: restart; the run is held where it was; resume; it completes.
start_server serve3.log || fail "serve did not restart"
grep -q "run r1 (A-B) restored held" serve3.log || fail "the restart does not report the restored run"
python3 - "$port" "$key" "$killed_at" <<'PY' || fail "phase 3"
import json, sys, time, urllib.request, urllib.error
base, key = f"http://127.0.0.1:{sys.argv[1]}", sys.argv[2]
killed_at = float(sys.argv[3])
def call(method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    h = {"Authorization": "Bearer " + key}
    if data: h["Content-Type"] = "application/json"
    req = urllib.request.Request(base + path, data=data, method=method, headers=h)
    try:
        with urllib.request.urlopen(req, timeout=10) as r: return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e: return e.code, json.loads(e.read() or b"null")
before = json.load(open("before.json"))
b_run = before["run"]
s, run = call("GET", "/api/v1/runs/r1")
assert s == 200, (s, run)
assert run["run_state"] == "held", run["run_state"]
assert run["mode"] == b_run["mode"] == "semi", run["mode"]
ids = lambda r: [a["id"] for a in r["active_steps"]]
assert ids(run) == ids(b_run), (ids(run), ids(b_run))
strip = lambda r: [(q["request"], q["transition"], q["acknowledged"]) for q in r["requests"]]
assert strip(run) == strip(b_run), (run["requests"], b_run["requests"])
# The journal holds the scan that made the pending request, or a later one (the journal is
# saved after every scan that emits events), and nothing after the kill; the server ran on
# between the snapshot above and the kill (speed 20). How much older than the kill it is
# depends on the store's last commit: about one second of plant time on an idle machine, more
# when the disk or the CPUs are loaded, so that is reported, not asserted.
ran_on = 20 * (killed_at - before["wall"])
# (A request's `since` is on the engine's clock; the chart time stands still while held.)
made = b_run["requests"][0]["since"] - (b_run["time"] - b_run["chart_time"])
assert made - 1e-6 <= run["chart_time"] <= b_run["chart_time"] + ran_on + 0.5, \
    (run["chart_time"], made, b_run["chart_time"], ran_on)
print("ok      the journal was %.2f s of plant time older than the kill" %
      (b_run["chart_time"] + ran_on - run["chart_time"]))
s, tags = call("GET", "/api/v1/tags")
for t in tags["tags"]:
    if t["name"] in before["levels"]:
        assert abs(t["value"] - before["levels"][t["name"]]) < 0.3 + 0.05 * (ran_on + abs(b_run["chart_time"] - run["chart_time"])), (t["name"], t["value"], before["levels"])
print("ok      restored held: steps", ids(run), "requests", strip(run), "chart time", run["chart_time"])
s, ev = call("GET", "/api/v1/runs/r1/events?limit=1000")
events = ev["events"]
seqs = [e["seq"] for e in events]
assert seqs == sorted(set(seqs)), "event sequence numbers unique and increasing"
by_seq = {e["seq"]: e for e in events}
for e in before["events"]:
    assert by_seq.get(e["seq"]) == e, ("an event seen before the kill is lost or changed", e)
assert any(e["type"] == "acknowledgement" for e in events), "the acknowledgement is in the events"
restored = [e for e in events if e["type"] == "restored"]
assert len(restored) == 1 and "restored after restart" in restored[0]["message"], restored
assert restored[0]["seq"] > before["events"][-1]["seq"]
old = [e for e in events if e["seq"] < restored[0]["seq"]]
olds = [e["seq"] for e in old]
assert olds == list(range(olds[0], olds[-1] + 1)), ("no event lost: the run's events are continuous", olds)
print("ok      %d events before the kill kept, %d in all, seqs continuous; %s" % (len(before["events"]), len(events), restored[0]["message"]))
s, b = call("POST", "/api/v1/runs/r1/commands", {"cmd": "resume"})
assert s == 200, (s, b)
for _ in range(3000):
    s, run = call("GET", "/api/v1/runs/r1")
    if run["run_state"] == "complete": break
    for q in run["requests"]:
        if not q["acknowledged"]:
            call("POST", "/api/v1/runs/r1/commands", {"cmd": "acknowledge", "request": q["request"]})
    time.sleep(0.02)
else:
    raise SystemExit("the resumed run did not complete: %s" % run["run_state"])
print("ok      resumed and completed")
# A new change (B -> A) for phase 4, killed once it runs. Semi-automatic, with only its start
# acknowledged: it then waits for the next acknowledgement however slow the machine is, so it
# is still unfinished (journaled) when it is killed.
s, b = call("POST", "/api/v1/runs", {"chart": "B-A", "mode": "semi"})
assert s == 201 and b["id"] == "r2", (s, b)
for _ in range(3000):
    s, run = call("GET", "/api/v1/runs/r2")
    if any(a["id"] == "Change" for a in run["active_steps"]): break
    for q in run["requests"]:
        if not q["acknowledged"] and q["transition"] == "Start":
            call("POST", "/api/v1/runs/r2/commands", {"cmd": "acknowledge", "request": q["request"]})
    time.sleep(0.02)
else:
    raise SystemExit("B-A did not reach its step Change: %s" % run)
time.sleep(0.3)
assert run["run_state"] == "running", run["run_state"]
PY
# A key revoked with the command line stops working at the running server's next request.
key2="$("$gf" users key add --name t2 --role viewer --store "$db" 2>err | tail -n 1)"
[[ -n "$key2" ]] || fail "users key add printed no key: $(cat err)"
status() { python3 -c 'import sys, urllib.request, urllib.error
req = urllib.request.Request(sys.argv[1], headers={"Authorization": "Bearer " + sys.argv[2]})
try: print(urllib.request.urlopen(req, timeout=10).status)
except urllib.error.HTTPError as e: print(e.code)' "http://127.0.0.1:$port/api/v1/tags" "$1"; }
[[ "$(status "$key2")" == 200 ]] || fail "a new key is refused"
[[ "$(status "$key2")" == 200 ]] || fail "a known key is refused"
"$gf" users key revoke "${key2%%.*}" --store "$db" >out 2>err || fail "users key revoke: $(cat err)"
[[ "$(status "$key2")" == 401 ]] || fail "a key revoked with the command line still works"
[[ "$(status "$key")" == 200 ]] || fail "the other key stopped working"
echo "ok      a key revoked with the command line is refused at the next request"
kill -9 "$pid"
wait "$pid" 2>/dev/null
pid=""

# Phase 4: B-A changed; --discard-journal starts anyway and says so in the audit trail.
echo "<!-- edited -->" >> lib/B-A.xml
start_server serve4.log --discard-journal || fail "serve --discard-journal did not start"
grep -q "discarded (--discard-journal)" serve4.log || fail "the discarding is not reported"
kill -TERM "$pid"
wait "$pid"
rc=$?
pid=""
[[ $rc -eq 0 ]] || fail "SIGTERM: exit $rc"
"$gf" audit export --store "$db" --format json >audit.json 2>err || fail "audit export: $(cat err)"
python3 - <<'PY' || fail "phase 4"
import json
a = json.load(open("audit.json"))
entries = a["entries"] if isinstance(a, dict) else a
disc = [e for e in entries if e["action"] == "journal.discard"]
assert len(disc) == 1 and "chart 'B-A' has changed" in disc[0]["message"], disc
rest = [e for e in entries if e["action"] == "journal.restore"]
assert len(rest) == 1, rest
print("ok      the audit trail records the restore and the discarding")
PY
"$gf" audit verify --store "$db" >out 2>err || fail "audit verify: $(cat out err)"
echo "ok      audit chain intact"
echo "recovery_test: all checks passed"
