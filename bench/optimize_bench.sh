#!/bin/sh
# Benchmark (not a test): the whole `gradeflow optimize` process, naive start, for PWC-2 and
# PWL-4 (equal segments) on the three grade changes of Table 3.3, median of RUNS runs, beside
# the scipy reference solution's own timings (best of 3, exact sensitivities) from the same run.
#
# Usage: bench/optimize_bench.sh GRADEFLOW REFERENCE.py [RUNS]
#   GRADEFLOW     the gradeflow binary (a release build, e.g. build/cli/gradeflow)
#   REFERENCE.py  the scipy reference script (needs python3-scipy, python3-numpy); it is copied
#                 to a temporary directory and run there (it writes results.json beside itself)
#   RUNS          runs per case for the median (default 9)
# Prints one row per case: gradeflow median [s], reference [s], ratio, both costs, |difference|,
# then the ratios' minimum and median and the process start-up time (`gradeflow --version`).
set -eu
G="$1"
REF="$2"
RUNS="${3:-9}"
PY="${PYTHON:-/usr/bin/python3}"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cp "$REF" "$T/reference.py"

echo "running the reference (about 1.5 min) ..." >&2
(cd "$T" && "$PY" reference.py > reference.log 2>&1) || { cat "$T/reference.log" >&2; exit 1; }

"$PY" - "$G" "$RUNS" "$T/results.json" <<'PY'
import json, statistics, subprocess, sys, time
g, runs, ref_file = sys.argv[1], int(sys.argv[2]), sys.argv[3]
ref = json.load(open(ref_file))["timings"]
cases = [("AB", "A", "B", 50), ("BC", "B", "C", 100), ("CA", "C", "A", 70)]
kinds = [("pwc2", ["--control", "pwc", "--segments", "2", "--free-times"]),
         ("pwl4", ["--control", "pwl", "--segments", "4", "--fixed-times"])]
print("%-3s %-5s %12s %12s %8s %12s %12s %9s" % ("gc", "case", "gradeflow_s", "reference_s", "ratio",
                                                  "cost", "ref_cost", "|dcost|"))
ratios = []
for gc, a, b, tf in cases:
    for name, opts in kinds:
        cmd = [g, "optimize", "--from", a, "--to", b, "--horizon", str(tf), "--json", "--sample", "1"] + opts
        times, cost = [], None
        for _ in range(runs):
            t0 = time.perf_counter()
            out = subprocess.run(cmd, capture_output=True, text=True)
            times.append(time.perf_counter() - t0)
            s = json.loads(out.stdout)["summary"]
            if out.returncode != 0 or s["status"] != "converged":
                sys.exit("%s %s: %s" % (gc, name, s["message"]))
            cost = s["cost"]
        med = statistics.median(times)
        r = ref["%s/%s/sens" % (gc, name)]
        ratios.append(r["best_s"] / med)
        print("%-3s %-5s %12.4f %12.4f %8.1f %12.8f %12.8f %9.1e" % (gc, name, med, r["best_s"], r["best_s"] / med,
                                                                     cost, r["cost"], abs(cost - r["cost"])))
startup = []
for _ in range(runs):
    t0 = time.perf_counter()
    subprocess.run([g, "--version"], capture_output=True)
    startup.append(time.perf_counter() - t0)
print("ratio (reference / gradeflow): min %.1f, median %.1f; gradeflow: median of %d runs of the whole process"
      % (min(ratios), statistics.median(ratios), runs))
print("process start-up (gradeflow --version, median of %d): %.4f s" % (runs, statistics.median(startup)))
PY
