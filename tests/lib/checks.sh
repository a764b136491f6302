# What the command-line test scripts share (sourced, bash): a temporary working folder, one
# line per check, and the checks themselves. The script sets `bin` (the gradeflow binary) and
# `suite` (its own name, for messages) before sourcing, then calls `checks_done` at the end.
#
#   run NAME EXPECTED_RC ARGS...    gradeflow ARGS with stdout in ./out and stderr in ./err
#   has NAME FILE TEXT              FILE contains the fixed string TEXT
#   hasnt NAME FILE TEXT            FILE does not contain it
#   py NAME SCRIPT ARGS...          a python check that prints a reason and exits non-zero on failure
#   ok NAME / bad NAME              a check of the script's own

if ! command -v python3 >/dev/null 2>&1; then
  echo "$suite: python3 not found; skipped" >&2
  exit 77
fi

tmp="$(mktemp -d "${TMPDIR:-/tmp}/gradeflow-${suite%.sh}.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 2

checks=0
failures=0
ok() { checks=$((checks + 1)); printf 'ok      %s\n' "$1"; }
bad() {
  checks=$((checks + 1)); failures=$((failures + 1))
  printf 'FAIL    %s\n' "$1"
  if [[ -s out ]]; then sed 's/^/        stdout: /' out | head -n 20; fi
  if [[ -s err ]]; then sed 's/^/        stderr: /' err | head -n 20; fi
}

run() {
  local what="$1" want="$2"
  shift 2
  "$bin" "$@" >out 2>err
  local rc=$?
  if [[ "$rc" == "$want" ]]; then ok "$what (exit $rc)"; else bad "$what: exit $rc, expected $want"; fi
}

has() {
  if grep -qF -- "$3" "$2"; then ok "$1"; else bad "$1: '$3' not in $2"; fi
}
hasnt() {
  if grep -qF -- "$3" "$2"; then bad "$1: '$3' unexpectedly in $2"; else ok "$1"; fi
}

py() {
  local what="$1" script="$2"
  shift 2
  local why
  if why="$(python3 -c "$script" "$@" 2>&1)"; then ok "$what"; else bad "$what: $why"; fi
}

checks_done() {
  echo "$suite: $checks checks, $failures failure(s)"
  ((failures == 0))
}
