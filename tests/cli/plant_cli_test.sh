#!/usr/bin/env bash
# End-to-end tests of the plant side of the command line (docs/plants.md "Command line"):
# `gradeflow plant`, `gradeflow simulate`, and `run` / `validate` with --plant: exit codes, JSON
# output, the trend, disturbances, mismatch, noise and DCS configuration files.
#
#   tests/cli/plant_cli_test.sh PATH/TO/gradeflow SOURCE_DIR
#
# Needs python3 (JSON checks); exits 77 (skipped) without it. Prints one line per check and
# exits non-zero when any check fails.
set -uo pipefail

if [[ $# -ne 2 || ! -x "$1" || ! -d "$2" ]]; then
  echo "usage: $0 PATH/TO/gradeflow SOURCE_DIR" >&2
  exit 2
fi
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
src="$(cd "$2" && pwd)"
suite=plant_cli_test.sh
# shellcheck source=tests/lib/checks.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")/../lib" && pwd)/checks.sh"

chart="$src/examples/quadtank-a-to-b.xml"

# ---- gradeflow plant ---------------------------------------------------------------------
run "plant: the catalogue" 0 plant
has "plant: lists quadtank" out "quadtank"
has "plant: lists the DCS configurations" out "quadtank-straight"

run "plant quadtank --grades" 0 plant quadtank --grades
has "plant: pairing" out "LC1    x1 -> u2"
has "plant: grade A's upper tanks" out "x3 = 3.1720"
has "plant: loop values at grade B" out "LC1.sp = 9.0000"

run "plant --plant quadtank --grades --json" 0 plant --plant quadtank --grades --json
py "plant --json: tags, units, writers, grades" '
import json, sys
j = json.load(open("out"))
assert j["plant"] == "quadtank" and j["config"] == "thesis-ch3", j["config"]
tags = {t["name"]: t for t in j["tags"]}
for n, unit in [("x1", "cm"), ("u2", "V"), ("y1", "V"), ("LC1.sp", "cm"), ("LC1.pv", "cm"),
                ("LC1.ff", "V"), ("LC1.out", "V"), ("LC2.mode", ""), ("LC2.alarm", ""),
                ("x3_overflow", "")]:
    assert n in tags, n
    assert tags[n]["unit"] == unit, (n, tags[n]["unit"])
assert tags["x1"]["min"] == 0 and tags["x1"]["max"] == 20
assert tags["LC1.mode"]["type"] == "int" and tags["x3_overflow"]["type"] == "bool"
assert tags["u2"]["writer"].startswith("plant (the output of LC1")
assert j["dcs"]["loops"][0]["output"] == "u2" and j["dcs"]["loops"][1]["output"] == "u1"
g = {x["name"]: x for x in j["grades"]}
assert set(g) == {"A", "B", "C"}
a = g["A"]
assert abs(a["x"]["x3"] - 3.1720) < 5e-5 and abs(a["x"]["x4"] - 6.3169) < 5e-5, a["x"]
assert abs(a["u"]["u1"] - 2.8870) < 5e-5 and abs(a["u"]["u2"] - 2.4321) < 5e-5, a["u"]
assert a["residual"] < 1e-10
assert a["tags"]["LC1.sp"] == 7 and abs(a["tags"]["LC1.ff"] - a["u"]["u2"]) < 1e-12
assert abs(g["C"]["u"]["u1"] - 3.2776) < 5e-5
'
run "plant: unknown plant" 1 plant nosuch
has "plant: unknown plant lists the plants" err "plants: quadtank"
run "plant: unknown configuration" 1 plant quadtank --config nosuch
has "plant: unknown configuration lists them" err "thesis-ch3"
run "plant: other configuration warns" 0 plant quadtank --config thesis-ch4 --grades
has "plant: the warning" err "was tuned for quadtank (thesis-ch3)"
has "plant: thesis-ch4 grade P0" out "P0"
run "plant: unknown DCS configuration" 1 plant quadtank --dcs nosuch
run "plant: a plant without a DCS file" 0 plant double-integrator --grades

# ---- gradeflow simulate --------------------------------------------------------------------
run "simulate: holds grade A" 0 simulate --plant quadtank --grade A --until 120 --json
py "simulate: still at grade A" '
import json
j = json.load(open("out"))
assert j["exit_code"] == 0 and j["reason"] == "reached --until" and j["end_time"] == 120
assert j["base_scans"] == 12001, j["base_scans"]
for k, v in {"x1": 7, "x2": 12, "x3": 3.17196, "x4": 6.31689}.items():
    assert abs(j["state"][k] - v) < 1e-4, (k, j["state"][k])
assert j["tags"]["LC1.mode"] == 1 and j["integrator"]["steps"] > 0
'
run "simulate: setpoint step" 0 simulate --plant quadtank --until 2000 --set LC1.sp=8 --json
py "simulate: x1 follows its setpoint, x2 holds" '
import json
j = json.load(open("out"))
assert abs(j["state"]["x1"] - 8) < 1e-3 and abs(j["state"]["x2"] - 12) < 1e-3, j["state"]
'
run "simulate: disturbance and mismatch" 0 simulate --plant quadtank --grade A --until 3000 \
    --disturb u1:step:100:+0.2 --disturb x3:ramp:50:-0.01:60 --mismatch a1=1.05 --mismatch 'k2*0.97' --json
py "simulate: rejected with zero steady-state error" '
import json
j = json.load(open("out"))
assert abs(j["state"]["x1"] - 7) < 2e-3 and abs(j["state"]["x2"] - 12) < 2e-3, j["state"]
assert abs(j["tags"]["LC2.out"] - 2.887) > 0.05   # the loop compensates u1 + 0.2 and the model error
'
run "simulate: bad disturbance" 1 simulate --plant quadtank --until 10 --disturb u1:jump:1:2
has "simulate: the disturbance syntax" err "TARGET:step:TIME:AMOUNT"
run "simulate: disturbance of an unknown target" 1 simulate --plant quadtank --until 10 --disturb q:step:1:2
run "simulate: bad mismatch" 1 simulate --plant quadtank --until 10 --mismatch a1
has "simulate: the mismatch syntax" err "PARAM=FACTOR"
run "simulate: mismatch of an unknown parameter" 1 simulate --plant quadtank --until 10 --mismatch zz=2
run "simulate: unknown grade" 1 simulate --plant quadtank --until 10 --grade Z
has "simulate: unknown grade lists the grades" err "grades: A, B, C"
run "simulate: --until is required" 2 simulate --plant quadtank
run "simulate: --plant is required" 2 simulate --until 10
run "simulate: bad --set" 1 simulate --plant quadtank --until 10 --set LC9.sp=1

run "simulate: trend" 0 simulate --plant quadtank --until 60 --trend trend.csv --every 10
py "simulate: trend has every plant and DCS tag" '
import csv
rows = list(csv.reader(open("trend.csv")))
head = rows[0]
for n in ["t", "x1", "x4", "u1", "u2", "y1", "x1_overflow", "LC1.sp", "LC1.pv", "LC1.ff",
          "LC1.out", "LC1.mode", "LC1.alarm", "LC2.sp", "LC2.out"]:
    assert n in head, n
assert [r[0] for r in rows[1:]] == ["0", "10", "20", "30", "40", "50", "60"], [r[0] for r in rows[1:]]
'

run "simulate: noise, seed 3" 0 simulate --plant quadtank --until 30 --noise x1=0.1 --noise 0.02 --seed 3 --json
cp out noise3a.json
run "simulate: noise, seed 3 again" 0 simulate --plant quadtank --until 30 --noise x1=0.1 --noise 0.02 --seed 3 --json
cp out noise3b.json
run "simulate: noise, seed 4" 0 simulate --plant quadtank --until 30 --noise x1=0.1 --noise 0.02 --seed 4 --json
py "simulate: the noise is seeded" '
import json
a, b, c = (json.load(open(f)) for f in ["noise3a.json", "noise3b.json", "out"])
assert a["tags"] == b["tags"] and a["state"] == b["state"]
assert a["tags"]["x1"] != c["tags"]["x1"]
assert abs(a["state"]["x1"] - 7) < 0.05
'
run "simulate: bad noise" 1 simulate --plant quadtank --until 10 --noise x1=-1

run "simulate: pumps at 10 V for an hour" 0 simulate --plant quadtank --until 3600 --period 0.1 \
    --set LC1.mode=0 --set LC2.mode=0 --set LC1.out=10 --set LC2.out=10 --json
py "simulate: full tanks hold at 20 cm and raise the overflow alarm" '
import json
j = json.load(open("out"))
for i in "1234":
    assert j["state"]["x" + i] == 20, j["state"]
    assert j["tags"]["x" + i + "_overflow"] == 1
assert j["integrator"]["limit_events"] >= 4
'

run "simulate: the straight pairing runs away" 0 simulate --plant quadtank --dcs quadtank-straight \
    --until 2000 --set LC1.sp=7.5 --set LC2.sp=12.5 --json
py "simulate: a level or a pump at its limit" '
import json
j = json.load(open("out"))
x, t = j["state"], j["tags"]
assert max(x.values()) >= 19.99 or min(x.values()) <= 1e-3 or t["u1"] in (0, 10) or t["u2"] in (0, 10), (x, t)
'

cat > mydcs.json <<'EOF'
{"plant": "quadtank", "period": 0, "loops": [
  {"name": "LIC7", "pv": "x1", "output": "u2", "kp": 0.3, "ti": 60}]}
EOF
run "simulate: a DCS file" 0 simulate --plant quadtank --dcs mydcs.json --until 10 --json
py "simulate: its loop is in the table" '
import json
j = json.load(open("out"))
assert "LIC7.sp" in j["tags"] and "LC1.sp" not in j["tags"]
assert j["dcs"] == "mydcs"
'
echo '{"plant": "quadtank", "loops": [{"name": "L", "pv": "x9", "output": "u2"}], "x": 1}' > baddcs.json
run "simulate: a bad DCS file" 1 simulate --plant quadtank --dcs baddcs.json --until 10
has "simulate: names the file and the key" err 'baddcs.json: unknown key "x"'

printf '{"t": 100, "cmd": "set", "tag": "LC1.sp", "value": 7.5}\n{"t": 100, "cmd": "set", "tag": "LC2.sp", "value": 99}\n' > sets.jsonl
run "simulate: a script of set commands" 0 simulate --plant quadtank --until 1500 --script sets.jsonl --json
has "simulate: a set outside the bounds is refused" err "outside [0, 20]"
py "simulate: the script applied" '
import json
j = json.load(open("out"))
assert j["tags"]["LC1.sp"] == 7.5 and j["tags"]["LC2.sp"] == 12
'
printf '{"t": 1, "cmd": "hold"}\n' > hold.jsonl
run "simulate: a script with chart commands" 1 simulate --plant quadtank --until 10 --script hold.jsonl
has "simulate: says why" err 'only "set" commands'

# ---- run and validate with --plant -----------------------------------------------------------
run "validate --plant" 0 validate "$chart" --plant quadtank
run "validate --plant: a chart with other tags" 1 validate "$src/examples/demo-gradechange.xml" --plant quadtank
has "validate --plant: names the tag" err "unknown tag 'h1_sp'"
run "validate: --plant and --tags exclude each other" 2 validate "$chart" --plant quadtank --tags x.json

run "run --plant: grade change A to B" 0 run "$chart" --plant quadtank --grade A --json --trend ab.csv --every 5
py "run --plant: completes at grade B" '
import json
j = json.load(open("out"))
assert j["reason"] == "chart completed" and j["exit_code"] == 0, j["reason"]
assert j["active_steps"] == ["Grade_B"], j["active_steps"]
p = j["plant"]
assert p["name"] == "quadtank" and p["dcs"] == "quadtank" and p["grade"] == "A"
assert abs(p["state"]["x1"] - 9) < 0.05 and abs(p["state"]["x2"] - 12) < 0.05, p["state"]
assert j["tags"]["LC1.sp"] == 9 and abs(j["tags"]["LC2.ff"] - 2.6209) < 1e-9
'
py "run --plant: the trend has plant and DCS tags" '
import csv
rows = list(csv.reader(open("ab.csv")))
head = rows[0]
assert "x3" in head and "LC2.ff" in head and "u1" in head
col = head.index("LC1.ff")
vals = [float(r[col]) for r in rows[1:]]
assert max(vals) > 5 and min(vals) < 0.5   # the feedforward ramp of pump 2
'
run "run --plant: with noise and a disturbance" 0 run "$chart" --plant quadtank --noise 0.02 \
    --disturb u2:step:30:-0.3 --until 600 --quiet --json
run "run: --plant and --tags exclude each other" 2 run "$chart" --plant quadtank --tags x.json
run "run --plant: a chart with other tags" 1 run "$src/examples/demo-gradechange.xml" --plant quadtank
run "run --plant: speed-up pacing" 0 run "$chart" --plant quadtank --until 2 --speedup 20 --quiet

checks_done
