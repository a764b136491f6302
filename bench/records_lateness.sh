#!/usr/bin/env bash
# Cost of the durable records for the control loop (docs/recovery.md, "Cost"): the loop's
# lateness p50/p99 (GET /api/v1/plant, loop.lateness_us) and its own work per scan
# (loop.scan_us) over one grade change A -> B in automatic mode, with and without --store (run,
# events, trend and the recovery journal recorded), alternating, several runs each; prints every
# run and the medians as JSON. The lateness is the scheduler's as much as the loop's; the scan
# work is what the records add to the loop itself.
#
#   bench/records_lateness.sh BUILD_DIR [RUNS=5] [SPEED=10]
#   SERVE_OPTS=--realtime bench/records_lateness.sh ...   (extra options for gradeflow serve)
set -euo pipefail
build="${1:?usage: bench/records_lateness.sh BUILD_DIR [RUNS] [SPEED]}"
runs="${2:-5}"
speed="${3:-10}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
gf="$build/cli/gradeflow"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/gradeflow-records-bench.XXXXXX")"
pid=""
trap '[[ -n "$pid" ]] && kill -9 "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT

one_run() {  # one_run MODE: prints "p50 p99 max scans scan_p50 scan_p99 scan_max"
  local mode="$1" key="" args=()
  if [[ "$mode" == store ]]; then
    local db="$tmp/records-$RANDOM.db"
    (umask 077; echo "bench-password-1" >"$tmp/pw")
    "$gf" users add eng --role engineer --password-file "$tmp/pw" --store "$db" >/dev/null 2>&1
    "$gf" approve --library "$root/library/quadtank" --user eng --password-file "$tmp/pw" --store "$db" >/dev/null 2>&1
    key="$("$gf" users key add --name bench --role admin --store "$db" 2>/dev/null | tail -n 1)"
    args=(--store "$db")
  fi
  rm -f "$tmp/serve.log"  # the background job truncates it only once it runs
  "$gf" serve --plant quadtank --grade A --library "$root/library/quadtank" --port 0 \
    --speed "$speed" --read-rate 0 --write-rate 0 ${SERVE_OPTS:-} "${args[@]}" >"$tmp/serve.log" 2>&1 &
  pid=$!
  local port=""
  for _ in $(seq 200); do
    port=$(sed -n 's|.*http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' "$tmp/serve.log" 2>/dev/null)
    [[ -n "$port" ]] && break
    sleep 0.05
  done
  python3 - "$port" "$key" <<'PY'
import json, sys, time, urllib.request
base, key = f"http://127.0.0.1:{sys.argv[1]}", sys.argv[2]
def call(method, path, body=None):
    h = {"Authorization": "Bearer " + key} if key else {}
    data = None
    if body is not None:
        data = json.dumps(body).encode()
        h["Content-Type"] = "application/json"
    with urllib.request.urlopen(urllib.request.Request(base + path, data=data, method=method, headers=h)) as r:
        return json.loads(r.read() or b"null")
time.sleep(0.5)
call("POST", "/api/v1/stats/reset")
call("POST", "/api/v1/runs", {"chart": "A-B", "mode": "auto"})
while call("GET", "/api/v1/runs/r1")["run_state"] not in ("complete", "stopped", "aborted"):
    time.sleep(0.1)
l = call("GET", "/api/v1/plant")["loop"]
print(l["lateness_us"]["p50"], l["lateness_us"]["p99"], l["lateness_us"]["max"], l["scans"],
      l["scan_us"]["p50"], l["scan_us"]["p99"], l["scan_us"]["max"])
PY
  kill -TERM "$pid"
  wait "$pid" || true
  pid=""
}

plain=()
stored=()
for r in $(seq "$runs"); do
  plain+=("$(one_run plain)")
  stored+=("$(one_run store)")
  echo "run $r: lateness p50 p99 max, scans, scan work p50 p99 max (us): without store ${plain[-1]}; with store ${stored[-1]}" >&2
done
python3 - "$speed" "${plain[@]}" -- "${stored[@]}" <<'PY'
import json, statistics, sys
speed, rest = sys.argv[1], sys.argv[2:]
cut = rest.index("--")
parse = lambda xs: [list(map(float, x.split())) for x in xs]
plain, stored = parse(rest[:cut]), parse(rest[cut + 1:])
med = lambda rows, i: statistics.median(r[i] for r in rows)
summary = lambda rows: {"p50_us": med(rows, 0), "p99_us": med(rows, 1), "max_us": med(rows, 2),
                        "scan_p50_us": med(rows, 4), "scan_p99_us": med(rows, 5),
                        "scan_max_us": med(rows, 6), "runs": rows}
out = {"speed": float(speed), "runs": len(plain),
       "without_store": summary(plain), "with_store": summary(stored)}
out["p99_change_us"] = out["with_store"]["p99_us"] - out["without_store"]["p99_us"]
out["scan_p99_change_us"] = out["with_store"]["scan_p99_us"] - out["without_store"]["scan_p99_us"]
print(json.dumps(out, indent=1))
PY
