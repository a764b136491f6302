#!/usr/bin/env bash
# Sets up and runs every gradeflow test:
#   1. release build, warnings as errors, all tests (unit, conformance, CLI, schema checks);
#   2. the libFuzzer targets (clang) for a bounded time each (GRADEFLOW_FUZZ_SECONDS, default 30);
#   3. a build with AddressSanitizer + UndefinedBehaviorSanitizer, all tests again.
# Usage: scripts/test.sh            (from anywhere; builds under build-release, build-fuzz, build-asan)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="${GRADEFLOW_JOBS:-2}"
fuzz_seconds="${GRADEFLOW_FUZZ_SECONDS:-30}"

scripts/setup.sh

echo "== release build (-Werror)"
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRADEFLOW_WERROR=ON >/dev/null
cmake --build build-release -j "$jobs"
ctest --test-dir build-release --output-on-failure -j "$jobs"

if [[ -f tests/fuzz/run_fuzzers.sh ]]; then
  echo "== fuzzers (${fuzz_seconds} s each)"
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DGRADEFLOW_FUZZ=ON -DGRADEFLOW_BENCH=OFF -DGRADEFLOW_TESTS=ON \
    -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined" >/dev/null
  cmake --build build-fuzz -j "$jobs" --target fuzz_loader fuzz_expression fuzz_request fuzz_ws
  tests/fuzz/run_fuzzers.sh build-fuzz "$fuzz_seconds"
fi

echo "== address + undefined sanitizers"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRADEFLOW_WERROR=ON \
  -DGRADEFLOW_SANITIZE="address;undefined" -DGRADEFLOW_BENCH=OFF >/dev/null
cmake --build build-asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs"
