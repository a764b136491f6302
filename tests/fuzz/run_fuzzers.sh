#!/usr/bin/env bash
# Runs gradeflow's libFuzzer targets for a while each, on a copy of the seed corpora.
#
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]
#
# BUILD_DIR is a build configured for fuzzing, with the libraries instrumented too:
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DGRADEFLOW_FUZZ=ON \
#     -DGRADEFLOW_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer"
#   ninja -C build-fuzz fuzz_loader fuzz_expression fuzz_request fuzz_ws
#   tests/fuzz/run_fuzzers.sh build-fuzz 60
#
# (-fsanitize=fuzzer-no-link gives the libraries coverage instrumentation without a second main;
# the fuzz targets themselves link with -fsanitize=fuzzer,address,undefined.)
#
# TARGETs default to fuzz_loader, fuzz_expression, fuzz_request, fuzz_ws and fuzz_modbus, run GRADEFLOW_JOBS
# (default 2) at a time. Each runs SECONDS s
# (-max_total_time) with -timeout=10 -rss_limit_mb=2048 -detect_leaks=1, on a copy of
# tests/fuzz/corpus/<name> (the seed corpus is not modified), with tests/fuzz/<name>.dict.
# UBSan reports abort (halt_on_error). Crash, leak, timeout and OOM inputs are kept in
# BUILD_DIR/fuzz-artifacts/<target>/, the logs in BUILD_DIR/fuzz-logs/. Set
# GRADEFLOW_FUZZ_ROUNDTRIP=1 to make fuzz_loader also check the write/read round trip.
#
# Prints one summary line per target (runs, execs/s, coverage) and exits non-zero when a target
# failed (any crash, leak, timeout, OOM or sanitizer report) or could not be run.
set -uo pipefail

if [[ $# -lt 2 || ! "$2" =~ ^[0-9]+$ ]]; then
  sed -n '2,25p' "$0" >&2
  exit 2
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$(cd "$1" && pwd)" || exit 2
seconds="$2"
shift 2
targets=("$@")
((${#targets[@]})) || targets=(fuzz_loader fuzz_expression fuzz_request fuzz_ws fuzz_modbus)

export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}"

work="$(mktemp -d "${TMPDIR:-/tmp}/gradeflow-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir -p "$build/fuzz-artifacts" "$build/fuzz-logs"

# One target: runs it, prints its summary line (and what failed), exits non-zero on a failure.
fuzz_one() {
  local target="$1" name bin corpus artifacts log rc runs speed cov found f
  name="${target#fuzz_}"
  bin="$build/tests/fuzz/$target"
  if [[ ! -x "$bin" ]]; then
    echo "FAIL     $target: $bin not found (build it: ninja -C $build $target)"
    return 1
  fi
  corpus="$work/corpus-$name"
  mkdir -p "$corpus"
  [[ -d "$here/corpus/$name" ]] && cp -R "$here/corpus/$name/." "$corpus/"
  artifacts="$build/fuzz-artifacts/$target"
  rm -rf "$artifacts"
  mkdir -p "$artifacts"
  log="$build/fuzz-logs/$target.log"
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -detect_leaks=1
        -print_final_stats=1 -artifact_prefix="$artifacts/")
  [[ -f "$here/$name.dict" ]] && args+=(-dict="$here/$name.dict")

  rc=0
  "$bin" "${args[@]}" "$corpus" >"$log" 2>&1 || rc=$?

  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)"
  speed="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)"
  cov="$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9]+[a-zA-Z]*' "$log" | tail -n 1)"
  found="$(find "$artifacts" -type f | head -n 5)"
  if [[ "$rc" != 0 || -n "$found" ]] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$log"; then
    echo "FAIL     $target: exit $rc, ${runs:-?} runs, ${speed:-?} exec/s, ${cov:-no coverage line}"
    grep -m 3 -E 'ERROR:|runtime error:|invariant failed|SUMMARY:' "$log" | sed 's/^/         /'
    for f in $found; do echo "         artifact: $f"; done
    echo "         log: $log"
    return 1
  fi
  echo "ok       $target: ${runs:-?} runs in ${seconds} s, ${speed:-?} exec/s, ${cov:-no coverage line}"
}

# GRADEFLOW_JOBS targets at a time (default 2, one per core), each with its own output file so
# that the summary lines are not interleaved; printed in the targets' order.
jobs="${GRADEFLOW_JOBS:-2}"
failures=0
declare -a pids=() outs=()
for i in "${!targets[@]}"; do
  outs[i]="$work/summary-$i"
  fuzz_one "${targets[i]}" >"${outs[i]}" 2>&1 &
  pids[i]=$!
  if (( (i + 1) % jobs == 0 )); then
    for j in "${!pids[@]}"; do
      wait "${pids[j]}" || failures=$((failures + 1))
      cat "${outs[j]}"
    done
    pids=()
  fi
done
for j in "${!pids[@]}"; do
  wait "${pids[j]}" || failures=$((failures + 1))
  cat "${outs[j]}"
done

echo "run_fuzzers.sh: ${#targets[@]} target(s), $failures failure(s)"
((failures == 0))
