#!/usr/bin/env bash
# End-to-end tests of the gradeflow command line (docs/cli.md): exit codes of `run` and
# `validate`, problem listings, the --json summary, the --events log, the --trend CSV, --set,
# scripts and tag tables. Small charts are written to a temporary directory.
#
#   tests/cli/cli_test.sh PATH/TO/gradeflow
#
# Needs python3 (JSON checks); exits 77 (skipped) without it. Prints one line per check and
# exits non-zero when any check fails.
set -uo pipefail

if [[ $# -ne 1 || ! -x "$1" ]]; then
  echo "usage: $0 PATH/TO/gradeflow" >&2
  exit 2
fi
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
suite=cli_test.sh
# shellcheck source=tests/lib/checks.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")/../lib" && pwd)/checks.sh"

# ---- Charts and inputs --------------------------------------------------------------------------

# Completes: S0 (sets y = 2x) -[go or 1 s]-> S1 (ramp u 0 -> 10 over 2 s) -[2 s]-> S2 (no way out).
cat >complete.xml <<'EOF'
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="complete">
  <variable name="n" type="int"/>
  <step id="S0" initial="true">
    <action qualifier="S">y = x * 2; n = n + 1</action>
  </step>
  <transition id="T1" from="S0" to="S1" condition="go or S0.t &gt;= 1"/>
  <ramp id="S1" tag="u" target="10" duration="2"/>
  <transition id="T2" from="S1" to="S2" condition="S1.t &gt;= 2"/>
  <step id="S2"/>
</chart>
EOF

# Never completes: A <-> B every second.
cat >forever.xml <<'EOF'
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="forever">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="A.t &gt;= 1"/>
  <step id="B"/>
  <transition id="T2" from="B" to="A" condition="B.t &gt;= 1"/>
</chart>
EOF

# Never stabilises under until-stable evolution: a runtime error.
cat >unstable.xml <<'EOF'
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="unstable" evolution="until-stable" max-iterations="10">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B"/>
  <step id="B"/>
  <transition id="T2" from="B" to="A"/>
</chart>
EOF

# Three errors, on lines 3, 4 and 6.
cat >broken.xml <<'EOF'
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="broken">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="Nowhere"/>
  <step id="B" initial="maybe"/>
  <transition id="T2" from="A" to="B"/>
  <transition id="T3" from="B" to="A" condition="B.t &gt;="/>
</chart>
EOF

# Valid, with a warning (two alternatives on the same condition).
cat >warning.xml <<'EOF'
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="warning">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="go"/>
  <transition id="T2" from="A" to="C" condition="go"/>
  <step id="B"/>
  <step id="C"/>
</chart>
EOF

# Uses h9, which the tag table below does not have.
cat >unknown-tag.xml <<'EOF'
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="unknown tag">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="h1 &gt; 3 and h9 &lt; 2"/>
  <step id="B"/>
</chart>
EOF

cat >tags.json <<'EOF'
{"tags": [
  {"name": "go", "type": "bool"},
  {"name": "x", "value": 1.5},
  {"name": "y"},
  {"name": "u", "unit": "V", "min": 0, "max": 10},
  {"name": "h1", "value": 4}
]}
EOF

printf '{"tags": [{"name": "x", "colour": "red"}]}\n' >bad-tags.json

printf '# stop the chart at 0.5 s\n\n{"t": 0.5, "cmd": "stop"}\n' >stop.jsonl
printf '{"t": 0.5, "cmd": "abort"}\n' >abort.jsonl
# A breakpoint before T2, then single scans (docs/semantics.md "Breakpoints and single scans").
printf '{"t": 0, "cmd": "break", "step": "S1"}\n{"t": 2, "cmd": "advance", "scans": 3}\n{"t": 3, "cmd": "resume"}\n' >break.jsonl
printf '# set go at 0.3 s\n{"t": 0.3, "cmd": "set", "tag": "go", "value": true}\n' >go.jsonl
printf '# line 1\n{"t": 0.5, "cmd": "stop"}\n\n{"t": 1, "cmd": "jump"}\n{"t": 1, "cmd": "set", "tag": "x"}\nnot json\n' \
  >bad-script.jsonl

# ---- validate -----------------------------------------------------------------------------------

run "validate: a valid chart" 0 validate complete.xml
has "validate: ok line" out "complete.xml: ok (3 steps, 2 transitions, 4 tags)"

run "validate: a chart with errors" 1 validate broken.xml
has "validate: error 1 with file:line" err "broken.xml:3: error: [T1] to names unknown step 'Nowhere'"
has "validate: error 2 with file:line" err 'broken.xml:4: error: [B] attribute initial="maybe" on <step>: expected true or false'
has "validate: error 3 with file:line" err "broken.xml:6: error: [T3] condition, column"
has "validate: error count" err "broken.xml: 3 error(s)"
py "validate: exactly three error lines" '
import sys
n = sum(1 for l in open("err") if ": error: " in l)
sys.exit(0 if n == 3 else f"{n} error lines")'

run "validate: several files, one bad" 1 validate complete.xml broken.xml forever.xml
has "validate: first good file reported" out "complete.xml: ok"
has "validate: last good file reported" out "forever.xml: ok"
has "validate: bad file reported" err "broken.xml: 3 error(s)"

run "validate: warnings only" 0 validate warning.xml
has "validate: warning listed with file:line" err "warning.xml:4: warning: [T2] non-exclusive alternatives"

run "validate: missing file" 1 validate does-not-exist.xml
has "validate: missing file named" err "does-not-exist.xml"

printf '<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="x">\n<step id="A" initial="true">\n</chart>\n' \
  >malformed.xml
run "validate: malformed XML" 1 validate malformed.xml
has "validate: malformed XML with line" err "malformed.xml:2: error: malformed XML"

run "validate: unknown tag with --tags" 1 validate unknown-tag.xml --tags tags.json
has "validate: unknown tag named" err "unknown-tag.xml:3: error: [T1] condition: unknown tag 'h9' (not in the tag table)"
hasnt "validate: known tag not reported" err "'h1'"
run "validate: same chart without --tags" 0 validate unknown-tag.xml
run "validate: bad tag table" 1 validate complete.xml --tags bad-tags.json
has "validate: tag table problem named" err "bad-tags.json"
run "validate: no file (usage)" 2 validate
run "validate: unknown option (usage)" 2 validate complete.xml --bogus

# ---- run: exit codes ----------------------------------------------------------------------------

run "run: chart completes" 0 run complete.xml --quiet
has "run: completion reason" err "chart completed"
run "run: --until" 0 run forever.xml --quiet --until 3
has "run: --until reason" err "reached --until"
run "run: invalid chart" 1 run broken.xml
has "run: problems listed" err "broken.xml:3: error: [T1]"
run "run: missing chart file" 1 run does-not-exist.xml
run "run: no chart (usage)" 2 run
run "run: unknown option (usage)" 2 run complete.xml --bogus
run "run: bad --mode (usage)" 2 run complete.xml --mode fast
run "run: negative --period (usage)" 2 run complete.xml --period -1
run "run: --every without --trend (usage)" 2 run complete.xml --every 1
run "no subcommand (usage)" 2
run "unknown subcommand (usage)" 2 frobnicate
run "run: does not stabilise" 3 run unstable.xml --quiet
has "run: runtime error reason" err "runtime error"
run "run: time limit" 4 run forever.xml --quiet --limit 5
has "run: time limit reason" err "time limit of 5 s"
run "run: stopped by the script" 5 run forever.xml --quiet --script stop.jsonl
has "run: stopped reason" err "chart stopped"
run "run: aborted by the script" 5 run forever.xml --quiet --script abort.jsonl
has "run: aborted reason" err "chart aborted"
run "run: events file cannot be written" 1 run complete.xml --quiet --events no-such-dir/e.jsonl
run "run: trend file cannot be written" 1 run complete.xml --quiet --trend no-such-dir/t.csv

# ---- run: tags, --set, scripts ------------------------------------------------------------------

run "run: unknown tag with --tags" 1 run unknown-tag.xml --tags tags.json
has "run: unknown tag named" err "unknown tag 'h9'"
run "run: bad tag table" 1 run complete.xml --tags bad-tags.json
run "run: with a tag table" 0 run complete.xml --tags tags.json --json
py "run: tag table initial values and set order" '
import json, sys
j = json.load(open("out"))
t = j["tags"]
if list(t) != ["go", "x", "y", "u", "h1"]: sys.exit(f"tags {list(t)}")
if t["x"] != 1.5 or t["y"] != 3.0: sys.exit("x %r y %r" % (t["x"], t["y"]))'

run "run: --set before the first scan" 0 run complete.xml --set x=3 --set go=true --json
py "run: --set seen by the S action of the initial step" '
import json, sys
j = json.load(open("out"))
t = j["tags"]
if t["x"] != 3 or t["y"] != 6: sys.exit("x %r y %r, expected 3 and 6" % (t["x"], t["y"]))
# go was true from the start: T1 fires at the second scan, S1 ramps 2 s, T2 fires 2 s later.
if abs(j["end_time"] - 2.01) > 1e-9: sys.exit("end_time %r" % j["end_time"])'

run "run: --set with a tag table" 0 run complete.xml --tags tags.json --set x=-2 --json
py "run: --set overrides the table value" '
import json, sys
t = json.load(open("out"))["tags"]
sys.exit(0 if (t["x"], t["y"]) == (-2, -4) else "x %r y %r" % (t["x"], t["y"]))'

run "run: --set without =" 1 run complete.xml --set x
has "run: --set without = message" err "--set x: expected TAG=NUMBER"
run "run: --set with a bad number" 1 run complete.xml --set x=abc
has "run: --set bad number message" err "--set x=abc: expected TAG=NUMBER"
run "run: --set with trailing junk" 1 run complete.xml --set x=1.5V
run "run: --set with an infinite value" 1 run complete.xml --set x=1e999
run "run: --set of an unknown tag" 1 run complete.xml --set nosuch=1
has "run: --set unknown tag message" err "unknown tag 'nosuch'"
run "run: --set of an unknown tag with --tags" 1 run complete.xml --tags tags.json --set h9=1

run "run: malformed script" 1 run complete.xml --script bad-script.jsonl
has "run: script error names file:line (unknown command)" err "bad-script.jsonl:4: "
has "run: script error names file:line (missing field)" err "bad-script.jsonl:5: "
has "run: script error names file:line (not JSON)" err "bad-script.jsonl:6: "
hasnt "run: comment and blank lines are not errors" err "bad-script.jsonl:1:"
hasnt "run: a valid line is not an error" err "bad-script.jsonl:2:"
run "run: missing script file" 1 run complete.xml --script no-such-script.jsonl
run "run: script sets a tag" 0 run complete.xml --script go.jsonl --json
py "run: script command applied at its time" '
import json, sys
j = json.load(open("out"))
# go at 0.3 s: T1 fires in the scan at 0.3 s (S0 active since 0), S2 at 2.3 s.
if abs(j["end_time"] - 2.3) > 1e-9: sys.exit("end_time %r" % j["end_time"])'

# ---- run --json ---------------------------------------------------------------------------------

run "run: --json" 0 run complete.xml --json
py "run: --json summary fields" '
import json, sys
j = json.load(open("out"))
want = ["end_time", "reason", "exit_code", "base_scans", "events", "run_state", "mode",
        "active_steps", "tags", "variables", "requests", "alarms"]
missing = [k for k in want if k not in j]
if missing: sys.exit(f"missing {missing}")
checks = {
  "reason": j["reason"] == "chart completed",
  "exit_code": j["exit_code"] == 0,
  "run_state": j["run_state"] == "complete",
  "mode": j["mode"] == "auto",
  "active_steps": j["active_steps"] == ["S2"],
  "end_time": abs(j["end_time"] - 3.0) < 1e-9,
  "base_scans": j["base_scans"] == 301,
  "events": isinstance(j["events"], int) and j["events"] > 0,
  "tags": j["tags"].get("u") == 10 and set(j["tags"]) == {"x", "y", "u", "go"},
  "variables": j["variables"] == {"n": 1},
  "requests": j["requests"] == [],
  "alarms": j["alarms"] == [],
}
bad = [k for k, v in checks.items() if not v]
sys.exit(f"wrong {bad}: {json.dumps(j)}" if bad else 0)'
hasnt "run: --json prints no trace" out "activate"
hasnt "run: --json prints no warnings" err "warning"

run "run: --json on a time limit" 4 run forever.xml --json --limit 2
py "run: --json exit code and reason on a time limit" '
import json, sys
j = json.load(open("out"))
sys.exit(0 if j["exit_code"] == 4 and "time limit" in j["reason"] and j["run_state"] == "running"
         else json.dumps(j))'

run "run: --json in semi-automatic mode" 0 run forever.xml --json --mode semi --until 2
py "run: --json requests in semi mode" '
import json, sys
j = json.load(open("out"))
if j["mode"] != "semi": sys.exit("mode %r" % j["mode"])
if len(j["requests"]) != 1: sys.exit("requests %r" % j["requests"])
if j["active_steps"] != ["A"]: sys.exit("active %r" % j["active_steps"])'

# ---- run --events -------------------------------------------------------------------------------

run "run: a breakpoint and single scans from the script" 0 run complete.xml --script break.jsonl --events events.jsonl --json
py "run: held at S1 from 1 s, three scans advanced at 2 s, resumed at 3 s: T2 fires 1.96 s of chart time later" '
import json, sys
events = [json.loads(l) for l in open("events.jsonl")]
seq = [(round(e["t"], 6), e["type"], e.get("transition") or e.get("step") or e.get("state") or e.get("advanced"))
       for e in events if e["type"] in ("breakpoint", "firing", "run-state")]
# S1.t: 0.03 s after the three advanced scans, 0.04 s at the first scan after the resume (3.0 s).
want = [(0, "run-state", "running"), (1.0, "firing", "T1"), (1.0, "breakpoint", "S1"),
        (1.0, "run-state", "held"), (2.02, "breakpoint", 3), (3.0, "run-state", "running"),
        (4.96, "firing", "T2"), (4.96, "run-state", "complete")]
if seq != want: sys.exit(f"events {seq}")
j = json.load(open("out"))
if abs(j["end_time"] - 4.96) > 1e-9 or j["tags"]["u"] != 10: sys.exit("end %r u %r" % (j["end_time"], j["tags"]["u"]))'
run "run: a breakpoint in the text log" 0 run complete.xml --script break.jsonl
has "run: the breakpoint and the advance in the text log" out "breakpoint  advanced 3 scans: held"

run "run: --events" 0 run complete.xml --quiet --events events.jsonl
py "run: --events is JSON lines with t, scan and type" '
import json, sys
types = {"activation", "deactivation", "abort", "firing", "request", "withdrawal",
         "acknowledgement", "alarm", "alarm-acknowledgement", "command", "refusal", "run-state",
         "mode", "warning", "error", "lapse"}
events = []
for n, line in enumerate(open("events.jsonl"), 1):
    try:
        e = json.loads(line)
    except ValueError as x:
        sys.exit(f"line {n}: not JSON: {x}: {line!r}")
    if not isinstance(e, dict): sys.exit(f"line {n}: not an object")
    if not isinstance(e.get("t"), (int, float)) or isinstance(e.get("t"), bool):
        sys.exit("line %d: t %r" % (n, e.get("t")))
    if not isinstance(e.get("scan"), int) or isinstance(e.get("scan"), bool):
        sys.exit("line %d: scan %r" % (n, e.get("scan")))
    if e.get("type") not in types: sys.exit("line %d: type %r" % (n, e.get("type")))
    events.append(e)
if not events: sys.exit("no events")
ts = [e["t"] for e in events]
if ts != sorted(ts): sys.exit("times not in order")
seq = [(e["type"], e.get("step") or e.get("transition") or e.get("state")) for e in events
       if e["type"] != "command"]
want = [("run-state", "running"), ("activation", "S0"), ("firing", "T1"), ("deactivation", "S0"),
        ("activation", "S1"), ("firing", "T2"), ("deactivation", "S1"), ("activation", "S2"),
        ("warning", "S2"), ("run-state", "complete")]
if seq != want: sys.exit(f"events {seq}")
# complete.xml marks no final step: the run completes by the structural rule and says so.
fallback = [e for e in events if e["type"] == "warning"][0]
if "marks no final step" not in fallback["message"]: sys.exit(f"fallback warning {fallback}")
first = [e for e in events if e["type"] == "activation"][0]
if (first["t"], first["scan"]) != (0, 1): sys.exit(f"first activation {first}")
t1 = [e for e in events if e["type"] == "firing"][0]
if abs(t1["t"] - 1.0) > 1e-9: sys.exit("T1 fired at %r" % t1["t"])'

run "run: trace on standard output" 0 run complete.xml
has "run: trace lists the activation" out "activate    S0"
has "run: trace lists the firing" out "fire        T1"

# ---- run --trend --------------------------------------------------------------------------------

run "run: --trend --every 0.5" 0 run complete.xml --quiet --trend trend.csv --every 0.5
py "run: --trend header, rows at 0, every 0.5 s and at the end" '
import csv, sys
rows = list(csv.reader(open("trend.csv")))
if rows[0] != ["t", "y", "x", "u", "go"]: sys.exit(f"header {rows[0]}")
t = [float(r[0]) for r in rows[1:]]
want = [0, 0.5, 1, 1.5, 2, 2.5, 3]
if len(t) != len(want) or any(abs(a - b) > 1e-9 for a, b in zip(t, want)): sys.exit(f"t {t}")
if any(len(r) != 5 for r in rows): sys.exit("ragged rows")
u = {float(r[0]): float(r[3]) for r in rows[1:]}
# The ramp starts at 1.0 s (S1 activated when T1 fires), 5 V/s, ends on 10.
if abs(u[0]) > 1e-9 or abs(u[1.5] - 2.5) > 1e-9 or u[3] != 10: sys.exit(f"u {u}")'

run "run: --trend default period and end row" 0 run complete.xml --quiet --trend trend2.csv --set go=1
py "run: --trend every 1 s by default, and a row at the end" '
import csv, sys
rows = list(csv.reader(open("trend2.csv")))
t = [float(r[0]) for r in rows[1:]]
want = [0, 1, 2, 2.01]
if len(t) != len(want) or any(abs(a - b) > 1e-9 for a, b in zip(t, want)): sys.exit(f"t {t}")'

run "run: --trend with --tags" 0 run complete.xml --quiet --tags tags.json --trend trend3.csv --until 1 --every 0.25
py "run: --trend columns in tag table order, rows at 0 .. 1 every 0.25" '
import csv, sys
rows = list(csv.reader(open("trend3.csv")))
if rows[0] != ["t", "go", "x", "y", "u", "h1"]: sys.exit(f"header {rows[0]}")
t = [float(r[0]) for r in rows[1:]]
want = [0, 0.25, 0.5, 0.75, 1]
if len(t) != len(want) or any(abs(a - b) > 1e-9 for a, b in zip(t, want)): sys.exit(f"t {t}")
if rows[1][2] != "1.5" or rows[1][3] != "3": sys.exit(f"row 0 {rows[1]}")'

run "run: --trend --until 0" 0 run complete.xml --quiet --trend trend4.csv --until 0
py "run: --trend one row when the run is one scan" '
import csv, sys
rows = list(csv.reader(open("trend4.csv")))
sys.exit(0 if [r[0] for r in rows] == ["t", "0"] else f"rows {rows}")'

# ---- files that are not files: a directory, a FIFO, an unreadable file -------------------------

# Every command that reads a file answers at once with "PATH: is a directory" (etc.) and a
# non-zero exit; a FIFO is not opened for reading (that would wait for a writer forever).
mkdir -p adir
mkfifo afifo.xml afifo.json
printf 'x' >unreadable.xml
chmod 000 unreadable.xml
refuse_path() {  # refuse_path NAME TEXT ARGS...: exits non-zero within 20 s, saying TEXT
  local what="$1" text="$2"
  shift 2
  timeout 20 "$bin" "$@" >out 2>err </dev/null
  local rc=$?
  if [[ "$rc" == 124 ]]; then bad "$what: still running after 20 s"
  elif [[ "$rc" == 0 ]]; then bad "$what: exit 0"
  elif grep -qF -- "$text" err out; then ok "$what (exit $rc)"
  else bad "$what: '$text' not said"; fi
}
refuse_path "validate: a directory" "adir: error: is a directory" validate adir
refuse_path "validate: a FIFO" "afifo.xml: error: is a FIFO" validate afifo.xml
refuse_path "validate --tags: a directory" "adir: is a directory" validate complete.xml --tags adir
refuse_path "run: a directory" "adir: error: is a directory" run adir
refuse_path "run: a FIFO" "afifo.xml: error: is a FIFO" run afifo.xml
refuse_path "run --script: a directory" "adir: is a directory" run complete.xml --script adir
refuse_path "run --script: a FIFO" "afifo.json: is a FIFO" run complete.xml --script afifo.json
refuse_path "run --tags: a FIFO" "afifo.json: is a FIFO" run complete.xml --tags afifo.json
refuse_path "simulate --script: a directory" "adir: is a directory" simulate --plant quadtank --until 1 --script adir
refuse_path "simulate --dcs: a FIFO" "afifo.json: is a FIFO" simulate --plant quadtank --until 1 --dcs afifo.json
refuse_path "optimize --problem: a directory" "adir: is a directory" optimize --problem adir
refuse_path "optimize --problem: a FIFO" "afifo.json: is a FIFO" optimize --problem afifo.json
refuse_path "export plcopen: a FIFO" "afifo.xml: is a FIFO" export plcopen afifo.xml -o out.xml
mkdir -p lib/index.json
refuse_path "library list: a directory as the index" "lib/index.json: cannot read the library index: is a directory" \
  library list --dir lib
if [[ "$(id -u)" != 0 ]]; then
  refuse_path "validate: an unreadable file" "unreadable.xml: error: permission denied" validate unreadable.xml
  refuse_path "run: an unreadable file" "unreadable.xml: error: permission denied" run unreadable.xml
else
  ok "unreadable files: not checked as root (root reads every file)"
fi
chmod 600 unreadable.xml

checks_done
