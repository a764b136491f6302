#!/usr/bin/env bash
# The MPC's QPs against other solvers, in one run on the same problems (docs/benchmarks.md
# "MPC"): `gradeflow mpc qp --dump` writes each sample's QP of the quadruple tank (Table 4.2,
# the Fig. 4.6 scenario) and of the helicopter (Table 4.4); bench/mpc_qp_replay solves them
# with gradeflow's active set (warm and cold) and interior point; CVXOPT (Debian python3-cvxopt,
# solvers.qp) and R's quadprog (Debian r-cran-quadprog, solve.QP: Goldfarb-Idnani) solve the
# same ones, each QP timed alone inside the peer's process (no process start). Prints each
# solver's median and worst per QP, the ratios of the medians, and checks that every solver
# found the same objective (to 1e-6, relative).
#
#   bench/mpc_peers.sh BUILD [REPEATS]      (apt-get install python3-cvxopt r-cran-quadprog)
set -euo pipefail
build="$(cd "$1" && pwd)"
repeats="${2:-20}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
/usr/bin/python3 -c 'import cvxopt' 2>/dev/null || { echo "mpc_peers.sh: needs python3-cvxopt (apt-get install python3-cvxopt)" >&2; exit 2; }
Rscript -e 'library(quadprog)' >/dev/null 2>&1 || { echo "mpc_peers.sh: needs r-cran-quadprog (apt-get install r-cran-quadprog)" >&2; exit 2; }
work="$(mktemp -d "${TMPDIR:-/tmp}/gradeflow-mpc-peers.XXXXXX")"
trap 'rm -rf "$work"' EXIT

for case in quadtank helicopter; do
  dir="$work/$case"
  "$build/cli/gradeflow" mpc qp --controller "$root/examples/mpc/$case-mpc.json" \
    --scenario "$root/examples/mpc/$case-scenario.json" --dump "$dir" >/dev/null
  echo "== $case: $(wc -l <"$dir/g.csv") QPs, $(wc -l <"$dir/H.csv") variables, $(wc -l <"$dir/A.csv") rows"
  "$build/bench/mpc_qp_replay" "$dir" "$repeats" "$dir/ours.csv" | tee "$dir/ours.txt"
  /usr/bin/python3 - "$dir" "$repeats" <<'PY' | tee "$dir/cvxopt.txt"
import sys, time, csv
import cvxopt
from cvxopt import matrix, solvers
d, repeats = sys.argv[1], int(sys.argv[2])
rd = lambda n: [[float(v) for v in r] for r in csv.reader(open(f"{d}/{n}"))]
H, A, G, B = rd("H.csv"), rd("A.csv"), rd("g.csv"), rd("b.csv")
P, Gm = matrix([list(r) for r in H]).T, matrix([list(r) for r in A]).T  # cvxopt matrices are column-major: from rows, transposed
solvers.options.update({"show_progress": False, "abstol": 1e-10, "reltol": 1e-10, "feastol": 1e-10})
per, obj = [], []
for g, b in zip(G, B):
    q, h = matrix(g), matrix(b)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter(); s = solvers.qp(P, q, Gm, h); ts.append(time.perf_counter() - t0)
    assert s["status"] == "optimal", s["status"]
    x = s["x"]
    obj.append(0.5 * (x.T * P * x)[0] + (q.T * x)[0])
    ts.sort(); per.append(ts[len(ts) // 2] * 1e6)
with open(f"{d}/cvxopt.csv", "w") as f:
    f.write("\n".join(repr(v) for v in obj) + "\n")
s = sorted(per)
print(f"{'cvxopt':18s} median {s[len(s)//2]:9.2f} us  worst {s[-1]:9.2f} us  ({len(per)} QPs, {repeats} repeats)")
PY
  Rscript - "$dir" "$repeats" <<'R' | tee "$dir/quadprog.txt"
suppressMessages(library(quadprog))
args <- commandArgs(trailingOnly = TRUE)
d <- args[1]; repeats <- as.integer(args[2])
rd <- function(n) as.matrix(read.csv(file.path(d, n), header = FALSE))
H <- rd("H.csv"); A <- rd("A.csv"); G <- rd("g.csv"); B <- rd("b.csv")
dimnames(H) <- NULL; dimnames(A) <- NULL
Amat <- -t(A)
per <- numeric(nrow(G)); obj <- numeric(nrow(G))
for (k in seq_len(nrow(G))) {
  g <- as.numeric(G[k, ]); b <- as.numeric(B[k, ])
  ts <- numeric(repeats)
  for (r in seq_len(repeats)) {
    t0 <- as.numeric(Sys.time())
    s <- solve.QP(H, -g, Amat, -b)
    ts[r] <- as.numeric(Sys.time()) - t0
  }
  per[k] <- median(ts) * 1e6
  obj[k] <- s$value
}
writeLines(format(obj, digits = 17), file.path(d, "quadprog.csv"))
cat(sprintf("%-18s median %9.2f us  worst %9.2f us  (%d QPs, %d repeats)\n", "quadprog (R)", median(per), max(per), nrow(G), repeats))
R
  /usr/bin/python3 - "$dir" <<'PY'
import sys, re
d = sys.argv[1]
def med(name):
    for line in open(f"{d}/{name}.txt"):
        yield line.split("median")[0].strip(), float(re.search(r"median +([0-9.]+)", line).group(1))
ours = dict(med("ours")); peers = dict(list(med("cvxopt")) + list(med("quadprog")))
best_peer = min(peers.values())
for name, t in ours.items():
    print(f"  {name:18s} {best_peer / t:7.1f}x faster than the faster peer ({min(peers, key=peers.get)})")
ob = [[float(v) for v in l.split(",")] for l in open(f"{d}/ours.csv")]
cv = [float(l) for l in open(f"{d}/cvxopt.csv")]
qp = [float(l) for l in open(f"{d}/quadprog.csv")]
worst = max(abs(o - p) / (1 + abs(p)) for row, c, q in zip(ob, cv, qp) for o in row for p in (c, q))
print(f"  objectives: the five solvers agree to {worst:.1e} (relative)")
assert worst < 1e-6, worst
PY
done
