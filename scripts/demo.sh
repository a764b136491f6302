#!/usr/bin/env bash
# Sets up, builds and runs the main job: for now the grade change A -> B of the quadruple tank
# (thesis section 3.7) against the simulated plant and its DCS loops, headless in simulated
# time, printing the chart's event trace and writing a trend of every plant and DCS tag.
# Usage: scripts/demo.sh [extra `gradeflow run` options]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-release -j "${GRADEFLOW_JOBS:-2}" --target gradeflow
mkdir -p out
build-release/cli/gradeflow run examples/quadtank-a-to-b.xml --plant quadtank --grade A \
  --until 300 --events out/demo-events.jsonl --trend out/demo-trend.csv --every 5 "$@"
echo "event log: out/demo-events.jsonl   trend: out/demo-trend.csv"
