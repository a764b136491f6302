#!/bin/sh
# gradeflow optimize end to end: a Table 3.3 solve as JSON, the chart it writes (validated
# against the plant's tags), refusals before solving, and the exit codes (docs/optimizer.md).
# Usage: optimize_cli_test.sh GRADEFLOW_BINARY
set -u
G="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$G" optimize --from A --to B --horizon 50 --control pwc --segments 2 --json --output "$T/ab.xml" > "$T/ab.json"
rc=$?
[ $rc -eq 0 ] || fail "A->B PWC-2: exit $rc"
python3 - "$T/ab.json" <<'PY' || fail "A->B PWC-2 JSON"
import json, sys
d = json.load(open(sys.argv[1]))
s = d["summary"]
assert s["status"] == "converged", s
assert abs(s["cost"] - 1.5308757663) < 2e-4, s["cost"]
assert max(abs(v) for v in s["terminal_residual"].values()) < 1e-6
assert len(d["solution"]["controls"]) == 2
assert len(d["solution"]["controls"][0]["segments"]) == 2
t = d["solution"]["trajectories"]
assert t["t"][0] == 0 and abs(t["t"][-1] - 50) < 1e-9
assert abs(t["states"]["x1"][-1] - 9.0) < 1e-5
PY
"$G" validate "$T/ab.xml" --plant quadtank > "$T/validate.txt" 2>&1 || fail "the chart does not validate: $(cat "$T/validate.txt")"
grep -q "LC2.ff" "$T/ab.xml" || fail "the chart does not drive LC2.ff"

# Refused before solving: exit 1 and the field named.
"$G" optimize --from A --to Z --horizon 50 > /dev/null 2> "$T/err.txt"
[ $? -eq 1 ] || fail "unknown grade: exit code"
grep -q "to: unknown grade" "$T/err.txt" || fail "unknown grade message: $(cat "$T/err.txt")"
"$G" optimize --from A --to B --horizon -1 > /dev/null 2> "$T/err.txt"
[ $? -eq 1 ] || fail "negative horizon: exit code"
grep -q "horizon" "$T/err.txt" || fail "negative horizon message"
echo '{"from": "A", "to": "B", "horizon": 50, "segmnets": 2}' > "$T/bad.json"
"$G" optimize --problem "$T/bad.json" > /dev/null 2> "$T/err.txt"
[ $? -eq 1 ] || fail "unknown JSON field: exit code"
grep -q "segmnets: unknown field" "$T/err.txt" || fail "unknown JSON field message: $(cat "$T/err.txt")"
"$G" optimize --from A --to B --horizon 50 --control steps > /dev/null 2>&1
[ $? -eq 2 ] || fail "bad --control: usage exit code"

# A problem file, with an option overriding it; the canonical problem and its hash.
echo '{"from": "C", "to": "A", "horizon": 70, "parameterization": {"control": "pwl", "segments": 4, "times": "fixed"}}' > "$T/ca.json"
"$G" optimize --problem "$T/ca.json" --print-problem > "$T/canon.json" || fail "--print-problem"
grep -q '"hash"' "$T/canon.json" || fail "no hash"
"$G" optimize --problem "$T/ca.json" > "$T/ca.txt" || fail "C->A PWL-4: exit $?"
grep -q "cost 0.78636" "$T/ca.txt" || fail "C->A PWL-4 cost: $(cat "$T/ca.txt")"

# Not converged: exit 4 (an evaluation limit far too small), and the best point still printed.
"$G" optimize --from A --to B --horizon 50 --max-evaluations 2 > "$T/nc.txt"
rc=$?
[ $rc -eq 4 ] || [ $rc -eq 5 ] || fail "not converged: exit $rc"
grep -q "u1 (ramps)" "$T/nc.txt" || fail "no best point reported"
# Progress goes to a terminal only: none in a pipe.
"$G" optimize --from A --to B --horizon 50 2> "$T/progress.txt" > /dev/null
[ ! -s "$T/progress.txt" ] || fail "progress written to a non-terminal"

# The study (thesis 3.9): parameterizations against a fine discretization, JSON and table.
"$G" optimize --from B --to C --horizon 100 --study --study-cases pwc-2-free,pwl-4-fixed --study-segments 20 --json \
  > "$T/study.json" || fail "study: exit $?"
python3 - "$T/study.json" <<'PY' || fail "study JSON"
import json, sys
d = json.load(open(sys.argv[1]))["study"]
assert (d["from"], d["to"], d["horizon"]) == ("B", "C", 100), d
fine = d["fine"]
assert fine["parameterization"] == "pwl-20-fixed" and fine["status"] == "converged", fine
assert len(fine["controls"][0]["segments"]) == 20
names = [c["parameterization"] for c in d["cases"]]
assert names == ["pwc-2-free", "pwl-4-fixed"], names
for c in d["cases"]:
    assert c["status"] == "converged", c
    assert abs(c["suboptimality"] - (c["cost"] - fine["cost"])) < 1e-12, c
    assert abs(c["relative"] - c["suboptimality"] / fine["cost"]) < 1e-12, c
    assert c["suboptimality"] > 0, c
assert abs(d["cases"][0]["cost"] - 1.0672891653) < 2e-4 and abs(d["cases"][1]["cost"] - 0.8667296212) < 2e-4
PY
"$G" optimize --from A --to B --horizon 50 --study --study-cases pwl-4-fixed --study-segments 10 > "$T/study.txt" \
  || fail "study table: exit $?"
grep -q "pwl-10-fixed .*(reference)" "$T/study.txt" || fail "study table: $(cat "$T/study.txt")"
grep -q "pwl-4-fixed .*converged .*1.2147972" "$T/study.txt" || fail "study table: $(cat "$T/study.txt")"
"$G" optimize --from A --to B --horizon 50 --study --study-cases pwc-2-free,pwq-3-free > /dev/null 2> "$T/err.txt"
[ $? -eq 1 ] || fail "study with a bad case: exit code"
grep -q '"pwq-3-free" is not a parameterization' "$T/err.txt" || fail "study bad case message: $(cat "$T/err.txt")"
"$G" optimize --from A --to B --horizon 50 --study --output "$T/x.xml" > /dev/null 2>&1
[ $? -eq 2 ] || fail "--study with --output must be a usage error"
echo "ok"
