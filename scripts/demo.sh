#!/usr/bin/env bash
# Sets up, builds and runs the main job: for now the demo grade change of the quadruple tank,
# run headless in simulated time, printing its event trace and writing a trend.
# Usage: scripts/demo.sh [extra `gradeflow run` options]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-release -j "${GRADEFLOW_JOBS:-2}" --target gradeflow
mkdir -p out
build-release/cli/gradeflow run examples/demo-gradechange.xml --tags examples/demo-tags.json \
  --script examples/demo-script.jsonl --events out/demo-events.jsonl \
  --trend out/demo-trend.csv --every 5 "$@"
echo "event log: out/demo-events.jsonl   trend: out/demo-trend.csv"
