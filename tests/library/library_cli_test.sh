#!/usr/bin/env bash
# End-to-end test of `gradeflow library`: a job array run with a local stand-in for Slurm (a
# shell loop setting SLURM_ARRAY_TASK_ID, as `sbatch --array` does), merged into a library; the
# same library built in threads; idempotence; list; bad input; the repository's quadruple-tank
# library run on a mismatched, noisy plant.
# Usage: library_cli_test.sh path/to/gradeflow [SOURCE_DIR]
set -u
GF=${1:?usage: library_cli_test.sh GRADEFLOW [SOURCE_DIR]}
SRC=${2:-}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
check() {  # check DESCRIPTION COMMAND...: the command must succeed
  local what=$1; shift
  if ! "$@" >"$T/out" 2>"$T/err"; then
    echo "FAIL: $what"; cat "$T/out" "$T/err"; fail=1
  fi
}
refuse() {  # refuse DESCRIPTION EXPECTED-TEXT COMMAND...: the command must fail, saying TEXT
  local what=$1 text=$2; shift 2
  if "$@" >"$T/out" 2>"$T/err"; then
    echo "FAIL: $what (succeeded)"; fail=1
  elif ! grep -qF -- "$text" "$T/err"; then
    echo "FAIL: $what: expected '$text' in:"; cat "$T/err"; fail=1
  fi
}

# Two grades, both directions, PWC-2 with free switching times (quick to solve).
OPTS=(--plant quadtank --config thesis-ch3 --grades A,B --horizon 50 --control pwc --segments 2)

# 1. Emit the jobs, run them as array tasks 0..1, merge.
check "emit jobs" "$GF" library build "${OPTS[@]}" --emit-jobs "$T/jobs"
[ -f "$T/jobs/job-0.json" ] && [ -f "$T/jobs/job-1.json" ] && [ ! -f "$T/jobs/job-2.json" ] \
  || { echo "FAIL: expected job-0.json and job-1.json"; ls "$T/jobs"; fail=1; }
refuse "--array needs the task id" "SLURM_ARRAY_TASK_ID is not set" \
  env -u SLURM_ARRAY_TASK_ID "$GF" library build --job "$T/jobs" --array
for SLURM_ARRAY_TASK_ID in 0 1; do
  export SLURM_ARRAY_TASK_ID
  check "array task $SLURM_ARRAY_TASK_ID" "$GF" library build --job "$T/jobs" --array
done
unset SLURM_ARRAY_TASK_ID
check "merge" "$GF" library merge --jobs "$T/jobs" --dir "$T/array"
grep -q "merged 2 results (A-B, B-A)" "$T/out" || { echo "FAIL: merge said:"; cat "$T/out"; fail=1; }
check "list --check" "$GF" library list --dir "$T/array" --check
grep -q "^A-B " "$T/out" && grep -q "^B-A " "$T/out" || { echo "FAIL: list:"; cat "$T/out"; fail=1; }
check "list --json" "$GF" library list --dir "$T/array" --json
python3 - "$T/out" <<'EOF' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
assert j["plant"] == "quadtank" and j["plant_config"] == "thesis-ch3", j
pairs = [(e["from"], e["to"]) for e in j["entries"]]
assert pairs == [("A", "B"), ("B", "A")], pairs
for e in j["entries"]:
    assert e["status"] == "converged" and e["max_residual"] < 1e-6, e
    assert e["parameterization"] == "pwc-2-free" and e["horizon"] == 50, e
    assert len(e["problem_hash"]) == 16 and e["file"] == e["from"] + "-" + e["to"] + ".xml", e
ab = [e for e in j["entries"] if e["to"] == "B"][0]
assert abs(ab["cost"] - 1.53088) < 2e-4, ab["cost"]  # Table 3.3, A->B PWC-2 (thesis and reference)
EOF

# 2. The same library in threads gives the same pairs and costs; a second build computes nothing.
check "build -j 2" "$GF" library build "${OPTS[@]}" -j 2 --dir "$T/threads"
grep -q "2 computed, 0 unchanged, 0 failed" "$T/out" || { echo "FAIL: build said:"; cat "$T/out"; fail=1; }
check "build again" "$GF" library build "${OPTS[@]}" -j 2 --dir "$T/threads"
grep -q "0 computed, 2 unchanged, 0 failed" "$T/out" || { echo "FAIL: rebuild said:"; cat "$T/out"; fail=1; }
python3 - "$T/array/index.json" "$T/threads/index.json" <<'EOF' || fail=1
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for x, y in zip(a["entries"], b["entries"]):
    assert x["problem_hash"] == y["problem_hash"], (x, y)
    assert abs(x["cost"] - y["cost"]) < 1e-9, (x["cost"], y["cost"])
EOF
# A changed problem is recomputed (one more pair: only the new ones are computed).
# Per-pair horizons (the thesis's, and the same for the reverse changes).
echo '{"A-B": 50, "B-A": 50, "B-C": 100, "C-B": 100, "default": 70}' > "$T/horizons.json"
check "build with a new grade" "$GF" library build --plant quadtank --grades A,B,C \
  --horizons "$T/horizons.json" --control pwc --segments 2 -j 2 --dir "$T/threads"
grep -q "4 computed, 2 unchanged, 0 failed" "$T/out" || { echo "FAIL: build A,B,C said:"; cat "$T/out"; fail=1; }
# The charts run: the generated A-B chart against the plant brings it to grade B.
check "run A-B" "$GF" run "$T/threads/A-B.xml" --plant quadtank --grade A --until 150 --json
python3 - "$T/out" <<'EOF' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
assert j["active_steps"] == ["Grade_B"], j["active_steps"]
x = j["plant"]["state"]
assert abs(x["x1"] - 9) < 0.09 and abs(x["x2"] - 12) < 0.12, x
EOF

# 3. Bad input: clear messages, nothing written.
refuse "unknown grade" "unknown grade 'Z'" "$GF" library build --plant quadtank --grades A,Z --horizon 50 --dir "$T/bad"
[ ! -e "$T/bad" ] || { echo "FAIL: a refused build wrote $T/bad"; fail=1; }
refuse "no horizon" "no horizon for A-B" "$GF" library build --plant quadtank --grades A,B --dir "$T/bad"
refuse "list of nothing" "cannot read the library index" "$GF" library list --dir "$T/none"
echo '{"format": 1, "plant": "quadtank", "entries": [{"from": "A"}]}' > "$T/threads/index.json"
refuse "broken index" "entries[0]: \"to\" is missing" "$GF" library list --dir "$T/threads"
refuse "build keeps a broken index" "entries[0]: \"to\" is missing" \
  "$GF" library build "${OPTS[@]}" --dir "$T/threads"
grep -q '"from": "A"}' "$T/threads/index.json" || { echo "FAIL: the broken index was overwritten"; fail=1; }

# 4. The repository's library: every chart starts from its old grade on a plant with pump gains
#    off by 5 % and 0.05 cm of noise on every level, after 600 s in auto there (the start check
#    covers all four levels, the upper tanks' too), and ends at the new grade within 3 % at tf.
if [ -n "$SRC" ]; then
  echo '{"t": 600, "cmd": "start"}' > "$T/start.jsonl"
  "$GF" plant quadtank --grades --json > "$T/grades.json" || fail=1
  for pair in A-B:50 B-C:100 C-A:70 B-A:50 C-B:100 A-C:70; do
    p=${pair%%:*} tf=${pair##*:} from=${p%%-*} to=${p##*-}
    until=$(python3 -c "print(600 + $tf + 0.2)")
    check "library $p, mismatched and noisy" "$GF" run "$SRC/library/quadtank/$p.xml" --plant quadtank \
      --grade "$from" --mismatch k1=1.05 --mismatch k2=0.95 --noise 0.05 --seed 4 --no-start \
      --script "$T/start.jsonl" --until "$until" --json
    python3 - "$T/out" "$T/grades.json" "$to" <<'EOF' || { echo "FAIL: library $p"; fail=1; }
import json, sys
j, g, to = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
assert j["active_steps"] == ["Grade_" + to], j["active_steps"]
want = next(e["x"] for e in g["grades"] if e["name"] == to)
x = j["plant"]["state"]
worst = max(abs(x[k] - v) / v for k, v in want.items())
assert worst < 0.03, (x, want, worst)
EOF
  done
fi

[ $fail = 0 ] && echo "library_cli_test: ok"
exit $fail
