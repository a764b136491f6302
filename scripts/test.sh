#!/usr/bin/env bash
# Sets up and runs every gradeflow test:
#   1. release build (g++), warnings as errors, all tests (unit, conformance, CLI, schema,
#      browser);
#   2. one clang build with AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer's
#      coverage instrumentation: all tests again, then every libFuzzer target for a bounded
#      time (GRADEFLOW_FUZZ_SECONDS, default 30). One build serves both, since the fuzz targets
#      of the server need nearly every library instrumented (a build of its own would double
#      the time); -O1 -g1, the sanitizers' usual trade of speed for build time;
#   3. one clang build with ThreadSanitizer of the parts with threads of their own (host, web,
#      store, recovery, the live core, the Modbus client and server) and their tests only
#      (GRADEFLOW_THREAD_TESTS_ONLY).
# Usage: scripts/test.sh            (from anywhere; builds under build-release, build-asan, build-tsan)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="${GRADEFLOW_JOBS:-2}"
fuzz_seconds="${GRADEFLOW_FUZZ_SECONDS:-30}"

scripts/setup.sh

echo "== release build (-Werror)"
# -g1 (line tables: backtraces name file and line) instead of -g: the full debug information
# costs build time on 2 cores and no test uses it.
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DGRADEFLOW_WERROR=ON >/dev/null
cmake --build build-release -j "$jobs"
ctest --test-dir build-release --output-on-failure -j "$jobs"

echo "== clang: address + undefined sanitizers, all tests; then the fuzzers (${fuzz_seconds} s each)"
CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link" \
  -DGRADEFLOW_SANITIZE="address;undefined" -DGRADEFLOW_FUZZ=ON -DGRADEFLOW_BENCH=OFF >/dev/null
cmake --build build-asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs"
tests/fuzz/run_fuzzers.sh build-asan "$fuzz_seconds"

echo "== clang: thread sanitizer, the tests of the threaded parts"
CC=clang CXX=clang++ cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DGRADEFLOW_SANITIZE=thread \
  -DGRADEFLOW_THREAD_TESTS_ONLY=ON -DGRADEFLOW_BENCH=OFF -DGRADEFLOW_WERROR=ON >/dev/null
cmake --build build-tsan -j "$jobs" --target host_parts_test host_views_test host_journal_test store_test live_test host_recovery_test web_api_test \
  web_auth_test web_server_test web_records_api_test web_modbus_gateway_test io_client_test io_server_test
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$root/tests/tsan.supp" \
  ctest --test-dir build-tsan --output-on-failure -j "$jobs"
