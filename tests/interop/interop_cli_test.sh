#!/usr/bin/env bash
# End-to-end tests of `gradeflow import plcopen` and `gradeflow export plcopen`
# (docs/interop.md): the real TC6 files of tests/interop/data/, exit codes, problem listings,
# the written charts (checked with `gradeflow validate`) and the XML Schema validity of the
# export (xmllint against the TC6 v2.01 XSD).
#
#   tests/interop/interop_cli_test.sh PATH/TO/gradeflow SOURCE_DIR
#
# Exits 77 (skipped) without xmllint.
set -uo pipefail

if [[ $# -ne 2 || ! -x "$1" ]]; then
  echo "usage: $0 PATH/TO/gradeflow SOURCE_DIR" >&2
  exit 2
fi
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
src="$(cd "$2" && pwd)"
data="$src/tests/interop/data"
if ! command -v xmllint >/dev/null 2>&1; then
  echo "interop_cli_test.sh: xmllint not found; skipped" >&2
  exit 77
fi

suite=interop_cli_test.sh
# shellcheck source=tests/lib/checks.sh
source "$src/tests/lib/checks.sh"

# Import: every SFC POU of a project into a folder.
run "import matiec" 0 import plcopen "$data/matiec_SFC_TEST.xml" -o matiec
if [[ -f matiec/MAIN_TEST.xml ]]; then ok "matiec/MAIN_TEST.xml written"; else bad "matiec/MAIN_TEST.xml missing"; fi
has "import summary" out "POU 'MAIN_TEST', 12 steps, 13 transitions"
run "imported matiec chart validates" 0 validate matiec/MAIN_TEST.xml

run "import first_steps (one SFC POU of five)" 0 import plcopen "$data/beremiz_first_steps.xml" -o first
if [[ -f first/CounterSFC.xml && $(ls first | wc -l) -eq 1 ]]; then ok "only CounterSFC.xml written"; else bad "first/: $(ls first)"; fi

# --pou: one chart file.
run "import --pou" 0 import plcopen "$data/beremiz_first_steps.xml" --pou CounterSFC -o counter.xml
if [[ -f counter.xml ]]; then ok "counter.xml written"; else bad "counter.xml missing"; fi
run "import --pou of an FBD POU" 1 import plcopen "$data/beremiz_first_steps.xml" --pou plc_prg -o x.xml
has "FBD POU refused" err "has no SFC body"

# FBD/LD conditions: refused element by element, or false with --partial.
run "traffic light without --partial" 1 import plcopen "$data/beremiz_svghmi_traffic_light.xml" -o traffic
has "LD condition named" err "[localId 26] graphical (FBD/LD) condition"
has "FBD named transition named" err "[localId 16] condition refers to transition 'STOP'"
has "timer instance named" err "[TON1] variable 'TON1' has type derived type TON"
has "nothing written" err "nothing written"
if [[ ! -e traffic ]]; then ok "no output folder on failure"; else bad "traffic/ created on failure"; fi
run "traffic light with --partial" 0 import plcopen "$data/beremiz_svghmi_traffic_light.xml" --partial -o traffic
has "partial warns" err "warning: [localId 37] graphical (FBD/LD) condition is not translated (the condition is false)"
run "imported traffic chart validates" 0 validate traffic/traffic_light_sequence.xml

# The imported charts run headless and follow their SFC.
run "run imported traffic light" 0 run traffic/traffic_light_sequence.xml --until 10 --set SWITCH_BUTTON=1 --json
if python3 - out <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["active_steps"] == ["PEDESTRIAN_GREEN"], j["active_steps"]  # ORANGE 2 s, RED 2 s, then 10 s
v = j["variables"]
assert v["PEDESTRIAN_GREEN_LIGHT"] == 1 and v["RED_LIGHT"] == 1 and v["ORANGE_LIGHT"] == 0, v
PY
then ok "traffic light at t = 10 s: pedestrians green, cars red"; else bad "traffic light state at t = 10 s"; fi
printf '{"t": 1, "cmd": "set", "tag": "IX2", "value": 1}\n' >matiec-script.jsonl
run "run imported matiec chart" 0 run matiec/MAIN_TEST.xml --until 3 --script matiec-script.jsonl --events matiec-events.jsonl --quiet
if python3 - matiec-events.jsonl <<'PY'
import json, sys
ev = [json.loads(l) for l in open(sys.argv[1])]
act = [(e["t"], e["step"]) for e in ev if e["type"] == "activation"]
first = {}
for t, s in act:
    first.setdefault(s, t)
assert first["GO"] == 0 and first["STEP1"] < 0.1, first
assert first["STEP2"] >= 1 and first["STEP2"] < 1.1, first   # waits for IX2
assert "A1" in first or "A2" in first or "A3" in first or "D1" in first, first
PY
then ok "matiec chart: GO, STEP1, STEP2 when IX2 is set, then a branch"; else bad "matiec events"; fi

# Export: valid TC6 v2.01.
run "export every-element (warnings)" 0 export plcopen "$src/examples/every-element.xml" -o ee.tc6.xml
has "export names what TC6 cannot say" err "warning: [Outer] the actions of a macro step have no TC6 form"
for chart in "$src/examples/every-element.xml" "$src/examples/demo-gradechange.xml" "$src/library/quadtank/A-B.xml"; do
  name="$(basename "$chart" .xml)"
  run "export $name" 0 export plcopen "$chart" -o "$name.tc6.xml"
  if xmllint --noout --schema "$data/tc6_xml_v201.xsd" "$name.tc6.xml" >lint 2>&1; then
    ok "$name.tc6.xml validates against tc6_xml_v201.xsd"
  else
    cp lint err; bad "$name.tc6.xml does not validate"
  fi
  run "re-import $name" 0 import plcopen "$name.tc6.xml" -o "back-$name"
done
run "export of the imported matiec chart" 0 export plcopen matiec/MAIN_TEST.xml -o matiec.tc6.xml
if xmllint --noout --schema "$data/tc6_xml_v201.xsd" matiec.tc6.xml >lint 2>&1; then ok "matiec.tc6.xml validates"; else cp lint err; bad "matiec.tc6.xml does not validate"; fi

# Bad input.
printf '<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="bad"><step id="A" initial="true"/><transition id="T" from="A" to="B"/></chart>' >bad.xml
run "export of an invalid chart" 1 export plcopen bad.xml -o bad.tc6.xml
has "dangling id named" err "B"
printf '<project><types>' >broken.xml
run "import of malformed XML" 1 import plcopen broken.xml -o out-broken
has "malformed named" err "malformed XML"
run "import without -o" 2 import plcopen "$data/matiec_SFC_TEST.xml"

checks_done
