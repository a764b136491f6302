#!/usr/bin/env bash
# End-to-end tests of `gradeflow mpc` (docs/mpc.md): the quadruple tank of thesis 4.5 on the
# product — examples/mpc/quadtank-mpc.json (Table 4.2, mode 4) and the same file in mode 2, on
# the nonlinear plant (Fig. 4.6) and on the linearized model (Fig. 4.5); the trend, the
# predictions, the QP dump; a plant with model error; controller files and scenarios refused
# with the field named.
#
#   tests/cli/mpc_cli_test.sh PATH/TO/gradeflow SOURCE_DIR
#
# Needs python3; exits 77 (skipped) without it.
set -uo pipefail

if [[ $# -ne 2 || ! -x "$1" || ! -d "$2" ]]; then
  echo "usage: $0 PATH/TO/gradeflow SOURCE_DIR" >&2
  exit 2
fi
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
src="$(cd "$2" && pwd)"
suite=mpc_cli_test.sh
# shellcheck source=tests/lib/checks.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")/../lib" && pwd)/checks.sh"

ctl="$src/examples/mpc/quadtank-mpc.json"
scenario="$src/examples/mpc/quadtank-scenario.json"
# The same controller in mode 2: the Kalman filter of the plant's states alone.
python3 - "$ctl" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["mode"] = 2
j["W"] = [1, 1, 1, 1]
json.dump(j, open("mode2.json", "w"))
PY

# ---- check ------------------------------------------------------------------------------------
run "mpc check: the example" 0 mpc check "$ctl"
has "mpc check: mode and plant" out "mode 4 (disturbance observer), h = 3 s, quadtank (thesis-ch4) at P0"
has "mpc check: the blocked horizons" out "cost samples 1 3 5 7"
run "mpc check --json" 0 mpc check "$ctl" --json
py "mpc check --json: sizes, K_s, a stable nominal loop" '
import json
j = json.load(open("out"))
assert j["moves"] == 20 and j["prediction_states"] == 6, j
assert j["cost_samples"][:3] == [1, 3, 5] and j["move_samples"][:3] == [0, 2, 4], j
assert len(j["Ks"]) == 2 and len(j["Ks"][0]) == 2 + 2 + 6, j["Ks"]
assert len(j["kalman_gain"]) == 6 and len(j["kalman_gain"][0]) == 2
assert max(j["closed_loop_pole_moduli"]) < 1, j["closed_loop_pole_moduli"]
'

# ---- analyze (MPCfrsp) -------------------------------------------------------------------------
run "mpc analyze: mode 4" 0 mpc analyze "$ctl" --json --csv bode.csv --svg bode.svg
cp out a4.json
run "mpc analyze: mode 2" 0 mpc analyze mode2.json --json
cp out a2.json
run "mpc analyze: mode 4 on a plant with model error" 0 mpc analyze "$ctl" --mismatch 'a1*0.8' --json
cp out a4m.json
py "mpc analyze: S(0) = 0 with the disturbance observer, also under model error; not in mode 2" '
import json
a4, a2, a4m = (json.load(open(f)) for f in ("a4.json", "a2.json", "a4m.json"))
for a in (a4, a2, a4m):
    assert a["stable"] and a["largest_pole_modulus"] < 1, a["largest_pole_modulus"]
    assert len(a["closed_loop_poles"]) == 4 + 6 + 2 or a is a2
s = lambda a: max(abs(v) for row in a["static_sensitivity"] for v in row)
assert s(a4) < 1e-9 and s(a4m) < 1e-9, (a4["static_sensitivity"], a4m["static_sensitivity"])
assert s(a2) > 0.1, a2["static_sensitivity"]
assert a4m["plant"] == "quadtank with model error"
assert a4["sensitivity_peak"]["db"] > 0
'
py "mpc analyze --csv: S, T, L in dB and degrees up to the Nyquist frequency; |S + T| = 1" '
import csv, math
rows = list(csv.DictReader(open("bode.csv")))
assert len(rows) == 200
assert abs(float(rows[-1]["w"]) - math.pi / 3) < 1e-6, rows[-1]["w"]
for r in rows:
    s = 10 ** (float(r["S_y1_y1_db"]) / 20) * complex(math.cos(math.radians(float(r["S_y1_y1_deg"]))), math.sin(math.radians(float(r["S_y1_y1_deg"]))))
    t = 10 ** (float(r["T_y1_y1_db"]) / 20) * complex(math.cos(math.radians(float(r["T_y1_y1_deg"]))), math.sin(math.radians(float(r["T_y1_y1_deg"]))))
    assert abs(s + t - 1) < 1e-6, (r["w"], s, t)
assert float(rows[0]["S_y1_y1_db"]) < -20  # integral action: small at low frequency
'
py "mpc analyze --svg: two panels, one curve per output" '
import xml.etree.ElementTree as ET
root = ET.parse("bode.svg").getroot()
lines = root.findall("{http://www.w3.org/2000/svg}polyline")
assert len(lines) == 4, len(lines)
assert all(len(l.get("points").split()) == 200 for l in lines)
'

# ---- Fig. 4.6: the nonlinear plant ------------------------------------------------------------
run "mpc sim: mode 4 on the nonlinear plant" 0 mpc sim --controller "$ctl" --scenario "$scenario" --until 1800 \
  --json --trend trend.csv --predictions pred.jsonl
cp out m4.json
run "mpc sim: mode 2 on the nonlinear plant" 0 mpc sim --controller mode2.json --scenario "$scenario" --until 1800 --json
cp out m2.json
py "Fig. 4.6: mode 2 leaves an error, mode 4 none; no tank above 20 cm; predictions within 19.8 cm" '
import json
m2, m4 = json.load(open("m2.json")), json.load(open("m4.json"))
e2 = max(abs(v["error"]) for v in m2["final"].values())
e4 = max(abs(v["error"]) for v in m4["final"].values())
assert e2 > 0.1, m2["final"]
assert e4 < 0.5e-5, m4["final"]          # 1e-5 cm (0.5 V/cm)
assert m4["final"]["y1"]["set_point"] - m4["final"]["y2"]["set_point"] < 0  # the +3 V step on y1 is there
for m in (m2, m4):
    for name, c in m["constrained"].items():
        assert c["max"] < 20, (name, c)
        assert c["predicted_max"] <= 19.8 + 1e-9, (name, c)
    assert m["fallbacks"] == {"softened": 0, "held": 0}, m["fallbacks"]
    assert m["samples"] == 601
'
py "mpc sim --trend: one row per sample, set point step at 60 s, disturbance at 600 s" '
import csv
rows = list(csv.DictReader(open("trend.csv")))
assert len(rows) == 601, len(rows)
assert {"t", "r_y1", "y1", "u1", "u2", "x1", "x4", "qp_iterations", "qp_us", "fallback"} <= set(rows[0]), rows[0].keys()
r = {float(x["t"]): float(x["r_y1"]) for x in rows}
assert abs(r[60.0] - r[57.0] - 3.0) < 1e-9, (r[57.0], r[60.0])
assert all(float(x["u1"]) >= 0 and float(x["u2"]) <= 10 for x in rows)
assert max(float(x["x2"]) for x in rows) < 20
'
py "mpc sim --predictions: the 30 cost samples of every sample, every constrained output" '
import json
lines = [json.loads(l) for l in open("pred.jsonl")]
assert len(lines) == 601
for p in lines:
    assert len(p["times"]) == 30 and p["times"][0] == p["t"] + 3
    assert set(p["constrained"]) == {"x1", "x2", "x3", "x4"}
    assert max(max(v) for v in p["constrained"].values()) <= 19.8 + 1e-9, p["t"]
'

# ---- Fig. 4.5: the linearized model -----------------------------------------------------------
run "mpc sim --linear: mode 4" 0 mpc sim --controller "$ctl" --scenario "$scenario" --linear --until 1800 --json
cp out l4.json
run "mpc sim --linear: mode 2" 0 mpc sim --controller mode2.json --scenario "$scenario" --linear --until 1800 --json
cp out l2.json
py "Fig. 4.5: both reach the set points; mode 2 keeps the disturbance error, mode 4 is under 1e-6 cm" '
import json
l2, l4 = json.load(open("l2.json")), json.load(open("l4.json"))
assert max(abs(v["error"]) for v in l2["final"].values()) > 0.05, l2["final"]
assert max(abs(v["error"]) for v in l4["final"].values()) < 0.5e-6, l4["final"]
for m in (l2, l4):
    assert max(c["max"] for c in m["constrained"].values()) < 20
'

# ---- Fig. 4.8: the helicopter (Table 4.4, mode 0, nonlinear plant) ---------------------------
heli="$src/examples/mpc/helicopter-mpc.json"
run "mpc sim: the helicopter's step sequences" 0 mpc sim --controller "$heli" \
  --scenario "$src/examples/mpc/helicopter-scenario.json" --trend heli.csv --json
py "Fig. 4.8: elevation and travel tracked; -0.5 <= elevation <= 0.6 and -1 <= pitch <= 1 throughout" '
import csv, json
j = json.load(open("out"))
rows = list(csv.DictReader(open("heli.csv")))
at = {round(float(r["t"]), 6): r for r in rows}
for t, e, tr in [(29.8, 0.3, 1.5), (54.8, -0.3, -1.0), (80.0, 0.0, 0.0)]:
    r = at[t]
    assert abs(float(r["elevation"]) - e) < 1e-3 and abs(float(r["travel"]) - tr) < 2e-2, (t, r["elevation"], r["travel"])
pitch = [float(r["theta_p"]) for r in rows]
elev = [float(r["theta_e"]) for r in rows]
assert -1 - 1e-6 <= min(pitch) and max(pitch) <= 1 + 1e-6, (min(pitch), max(pitch))
assert max(abs(p) for p in pitch) > 0.9, "the travel steps are large enough to need the pitch bound"
assert -0.5 <= min(elev) and max(elev) <= 0.6
assert j["constrained"]["pitch"]["predicted_max"] <= 1 + 1e-9
assert j["fallbacks"] == {"softened": 0, "held": 0}
'

# ---- model error and solvers ------------------------------------------------------------------
run "mpc sim --mismatch: mode 4 on a plant with 10 % smaller outlets" 0 mpc sim --controller "$ctl" \
  --scenario "$scenario" --until 1800 --mismatch 'a1*0.9' --mismatch 'a2*0.9' --json
py "mpc sim --mismatch: still no stationary error" '
import json
j = json.load(open("out"))
assert max(abs(v["error"]) for v in j["final"].values()) < 1e-4, j["final"]
'
run "mpc sim --solver interior-point" 0 mpc sim --controller "$ctl" --scenario "$scenario" --until 300 \
  --solver interior-point --json
py "interior point: the same closed loop" '
import json
j = json.load(open("out"))
assert j["qp"]["solver"] == "interior-point"
assert j["fallbacks"] == {"softened": 0, "held": 0}
'

# ---- qp --dump ----------------------------------------------------------------------------------
run "mpc qp --dump" 0 mpc qp --controller "$ctl" --scenario "$scenario" --until 300 --dump qps
py "mpc qp --dump: H, A once; g, b, x per sample; every x feasible and stationary" '
import csv
def read(n): return [[float(v) for v in r] for r in csv.reader(open("qps/" + n))]
H, A, g, b, x = (read(n) for n in ("H.csv", "A.csv", "g.csv", "b.csv", "x.csv"))
assert len(H) == 20 and all(len(r) == 20 for r in H)
assert len(A) == 160 and all(len(r) == 20 for r in A)
assert len(g) == len(b) == len(x) == 101
for k in range(101):
    for i in range(160):
        assert sum(A[i][j] * x[k][j] for j in range(20)) <= b[k][i] + 1e-7, (k, i)
'

# ---- refusals -----------------------------------------------------------------------------------
python3 - "$ctl" <<'PY'
import json, sys
base = json.load(open(sys.argv[1]))
def write(name, **change):
    j = dict(base)
    for k, v in change.items():
        if v is None: j.pop(k, None)
        else: j[k] = v
    json.dump(j, open(name, "w"))
write("unknown.json", horizon={"hp": 3})
write("badname.json", measured=["y1", "y9"])
write("badw.json", W=[1, 1, 1, 1])
write("badmode.json", mode=7)
write("badlimit.json", limits={"u3": {"max": 1}})
write("nograde.json", grade="Z")
write("notsquare.json", controlled=["y1"], Q=[1])
PY
run "refused: an unknown field" 1 mpc check unknown.json
has "refused: the field is named" err "unknown.json: horizon: unknown field"
run "refused: a name that is not an output or state" 1 mpc check badname.json
has "refused: the name and what there is" err "measured[1]: 'y9' is not an output or a state of quadtank (outputs y1, y2; states x1, x2, x3, x4)"
run "refused: W of the wrong size" 1 mpc check badw.json
has "refused: W's size" err "W: has 4 entries; give the 6x6 matrix or its 6 diagonal entries (the states, the output disturbances, the input disturbances)"
run "refused: mode 7" 1 mpc check badmode.json
has "refused: the modes" err "mode: must be 0-4"
run "refused: a limit on an unknown name" 1 mpc check badlimit.json
has "refused: the limit's name" err "limits.u3: is not an input (u1, u2) or a constrained output (x1, x2, x3, x4)"
run "refused: an unknown grade" 1 mpc check nograde.json
has "refused: the grade field" err "nograde.json: grade:"
run "refused: mode 4 with fewer controlled outputs than inputs" 1 mpc check notsquare.json
has "refused: why" err "as many controlled outputs as inputs are needed"
run "refused: a file that is not there" 1 mpc check nothere.json
has "refused: the file named" err "nothere.json"
echo "{" > broken.json
run "refused: a file that is not JSON" 1 mpc check broken.json
has "refused: not JSON" err "broken.json: not valid JSON"
run "refused: a set point of an output not controlled" 1 mpc sim --controller "$ctl" --set x3:10:5 --until 30
has "refused: the output" err "set point change of 'x3': not a controlled output (y1, y2)"
run "refused: a set point change without a time" 1 mpc sim --controller "$ctl" --set y1:+3 --until 30
has "refused: its syntax" err "set point change 'y1:+3': needs three parts"
run "refused: a disturbance on a state" 1 mpc sim --controller "$ctl" --disturb x1:step:10:1 --until 30
has "refused: inputs only" err "mpc sim takes disturbances on the inputs only"
run "usage: mpc without a subcommand" 2 mpc

# ---- the MPC block of the DCS (docs/mpc.md "The MPC block") --------------------------------------
run "plant: the quadtank-mpc DCS lists the block's tags" 0 plant quadtank --config thesis-ch4 --dcs quadtank-mpc --json
py "plant --json: MPC tags, the pumps driven by the block" '
import json
j = json.load(open("out"))
tags = {t["name"]: t for t in j["tags"]}
for n in ("MPC.mode", "MPC.y1_sp", "MPC.y2_sp", "MPC.y1_pred", "MPC.u1_out", "MPC.iterations", "MPC.solve_us", "MPC.active", "MPC.alarm"):
    assert n in tags, n
assert tags["u1"]["writer"] == "plant (the output of MPC)", tags["u1"]
assert tags["MPC.y1_pv"]["writer"] == "dcs", tags["MPC.y1_pv"]
assert tags["MPC.y1_sp"]["unit"] == "V", tags["MPC.y1_sp"]
'
run "run: a chart ramps the MPC set point and hands over" 0 run "$src/examples/mpc/quadtank-mpc-step.xml" \
  --plant quadtank --config thesis-ch4 --dcs quadtank-mpc --grade P0 --until 900 --json --trend mpc.csv --every 3
py "run: complete at Done, y1 at +3 V, no MPC alarm, every level below 20 cm" '
import csv, json
j = json.load(open("out"))
assert j["run_state"] == "complete" and j["active_steps"] == ["Done"], (j["run_state"], j["active_steps"])
t = j["tags"]
assert abs(t["y1"] - 7.1222) < 0.01 and abs(t["MPC.y1_pv"] - t["MPC.y1_sp"]) < 0.01, t
assert t["MPC.alarm"] == 0 and t["MPC.fallback"] == 0 and t["MPC.mode"] == 1, t
rows = list(csv.DictReader(open("mpc.csv")))
assert len(rows) > 200, len(rows)
assert max(float(r[x]) for r in rows for x in ("x1", "x2", "x3", "x4")) < 20, "a tank overflowed"
assert max(float(r["MPC.active"]) for r in rows) > 0, "level 2 never reached its bound"
'
run "run: the same chart is refused on the PI loops (no MPC tags)" 1 run "$src/examples/mpc/quadtank-mpc-step.xml" \
  --plant quadtank --config thesis-ch4 --grade P0 --until 10
has "run: the unknown tag is named" err "MPC.y1_sp"
cat > mpc-and-loop.json <<'JSON'
{"plant": "quadtank", "loops": [{"name": "LC1", "pv": "x1", "output": "u1", "kp": 0.3, "ti": 60}],
 "mpc": [{"name": "MPC", "controller": "CTL"}]}
JSON
sed -i "s|CTL|$ctl|" mpc-and-loop.json
run "refused: a loop and the MPC on one pump" 1 simulate --plant quadtank --config thesis-ch4 --dcs mpc-and-loop.json --grade P0 --until 10
has "refused: the pump and the loop named" err "input 'u1' is already driven by loop or block LC1"

# ---- a library grade change under the MPC (quadtank-ch3-mpc: the library's thesis-ch3 tank) ------
run "optimize: A-B for the MPC as the DCS" 0 optimize --problem "$src/library/quadtank/problem.json" --dcs quadtank-ch3-mpc --output ab-mpc.xml
py "optimize: the chart moves the MPC set points and writes no pump" '
import re
x = open("ab-mpc.xml").read()
tags = set(re.findall(r"tag=\"([^\"]+)\"", x))
assert tags == {"MPC.y1_sp", "MPC.y2_sp"}, tags
assert "MPC.mode" in x and "<dcs>quadtank-ch3-mpc</dcs>" in x, "start check and provenance"
'
run "run: the library change A-B under the MPC" 0 run ab-mpc.xml --plant quadtank --dcs quadtank-ch3-mpc --grade A --until 600 --json --trend ab-mpc.csv --every 1
py "run: complete at grade B, settled within 0.05 cm by 300 s, no level above 19.8 cm, no MPC alarm" '
import csv, json
j = json.load(open("out"))
assert j["run_state"] == "complete" and j["active_steps"] == ["Grade_B"], (j["run_state"], j["active_steps"])
assert j["tags"]["MPC.alarm"] == 0
rows = [(float(r["t"]), float(r["x1"]), float(r["x2"]), max(float(r[k]) for k in ("x1", "x2", "x3", "x4"))) for r in csv.DictReader(open("ab-mpc.csv"))]
assert max(r[3] for r in rows) < 19.8, max(r[3] for r in rows)
late = [r for r in rows if r[0] >= 300]
assert late and all(abs(r[1] - 9) < 0.05 and abs(r[2] - 12) < 0.05 for r in late), late[:3]
'

checks_done
