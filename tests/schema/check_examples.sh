#!/usr/bin/env bash
# Validates chart XML files against schema/chart.xsd with xmllint.
#
#   tests/schema/check_examples.sh [REPO_ROOT]      (default: this script's ../..)
#
# Must be valid:   examples/**/*.xml, library/**/*.xml (if present), tests/conformance/*.xml
#                  (if present).
# Must be INVALID: tests/schema/invalid/*.xml. Each of these is well-formed XML carrying a comment
#                  `expect-error: TEXT`; it passes only when xmllint reports a schema validation
#                  error whose message contains TEXT (so a snippet cannot "fail" for the wrong
#                  reason, e.g. a typo that makes it malformed, or a schema that does not compile).
#
# Prints one line per file and exits non-zero on any failure.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "${1:-$here/../..}" && pwd)"
schema="$root/schema/chart.xsd"

if ! command -v xmllint >/dev/null 2>&1; then
  echo "check_examples.sh: xmllint not found (apt-get install libxml2-utils, or scripts/setup.sh)" >&2
  exit 2
fi
if [[ ! -f "$schema" ]]; then
  echo "check_examples.sh: schema not found: $schema" >&2
  exit 2
fi

failures=0
valid_count=0
invalid_count=0
tmp="$(mktemp)"
trap 'rm -f "$tmp"' EXIT

rel() { echo "${1#"$root"/}"; }

# Schema validation; output (errors) in $tmp, xmllint's exit code echoed.
validate() {
  local rc=0
  xmllint --noout --nonet --schema "$schema" "$1" >"$tmp" 2>&1 || rc=$?
  local messages
  messages="$(<"$tmp")"
  printf '%s\n' "${messages//"$root/"/}" >"$tmp"  # paths relative to the repo root
  echo "$rc"
}

check_valid() {
  local f="$1" rc
  valid_count=$((valid_count + 1))
  rc="$(validate "$f")"
  if [[ "$rc" == 0 ]]; then
    printf 'ok       %s\n' "$(rel "$f")"
  else
    failures=$((failures + 1))
    printf 'FAIL     %s: %s\n' "$(rel "$f")" "$(grep -v ' fails to validate$' "$tmp" | head -n 3 | tr '\n' ' ')"
  fi
}

check_invalid() {
  local f="$1" rc expect
  invalid_count=$((invalid_count + 1))
  expect="$(sed -n 's/.*expect-error: *\(.*[^ ]\) *-->.*/\1/p; s/.*expect-error: *\(.*[^ ]\) *$/\1/p' "$f" | head -n 1)"
  if [[ -z "$expect" ]]; then
    failures=$((failures + 1))
    printf 'FAIL     %s: no "expect-error: TEXT" comment\n' "$(rel "$f")"
    return
  fi
  if ! xmllint --noout --nonet "$f" >"$tmp" 2>&1; then
    failures=$((failures + 1))
    printf 'FAIL     %s: not well-formed XML: %s\n' "$(rel "$f")" "$(head -n 1 "$tmp")"
    return
  fi
  rc="$(validate "$f")"
  if [[ "$rc" == 0 ]]; then
    failures=$((failures + 1))
    printf 'FAIL     %s: validates, but must be rejected (%s)\n' "$(rel "$f")" "$expect"
  elif [[ "$rc" != 3 && "$rc" != 4 ]]; then
    failures=$((failures + 1))
    printf 'FAIL     %s: xmllint exit %s, not a validation error: %s\n' "$(rel "$f")" "$rc" \
      "$(head -n 2 "$tmp" | tr '\n' ' ')"
  elif ! grep -v ' fails to validate$' "$tmp" | grep -qiF -- "$expect"; then
    failures=$((failures + 1))
    printf 'FAIL     %s: rejected, but not for "%s": %s\n' "$(rel "$f")" "$expect" \
      "$(grep -v ' fails to validate$' "$tmp" | head -n 2 | tr '\n' ' ')"
  else
    printf 'rejected %s (%s)\n' "$(rel "$f")" "$expect"
  fi
}

mapfile -t valid_files < <(
  {
    [[ -d "$root/examples" ]] && find "$root/examples" -type f -name '*.xml'
    [[ -d "$root/library" ]] && find "$root/library" -type f -name '*.xml'
    [[ -d "$root/tests/conformance" ]] && find "$root/tests/conformance" -maxdepth 1 -type f -name '*.xml'
  } | LC_ALL=C sort
)
mapfile -t invalid_files < <(
  [[ -d "$root/tests/schema/invalid" ]] && find "$root/tests/schema/invalid" -maxdepth 1 -type f -name '*.xml' | LC_ALL=C sort
)

for f in "${valid_files[@]}"; do check_valid "$f"; done
for f in "${invalid_files[@]}"; do check_invalid "$f"; done

# A check that checks nothing is a defect.
if ((valid_count == 0)); then
  echo "FAIL     no chart files found under $(rel "$root/examples")"
  failures=$((failures + 1))
fi
if ((invalid_count == 0)); then
  echo "FAIL     no invalid snippets found under tests/schema/invalid"
  failures=$((failures + 1))
fi

echo "check_examples.sh: $valid_count valid, $invalid_count invalid checked, $failures failure(s)"
((failures == 0))
