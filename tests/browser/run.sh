#!/bin/sh
# Browser tests of the operator interface: playwright-core drives Debian's Chromium, headless,
# against a real `gradeflow serve`. Usage: run.sh GRADEFLOW SOURCE_DIR ARTIFACT_DIR
# Installs the npm packages (web/package-lock.json) when web/node_modules is missing; after
# that it needs no network. Exit 77 (skipped) only when Chromium is not installed.
set -eu
gradeflow=$1
src=$2
artifacts=$3
chromium=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then
  echo "SKIP: Chromium is not installed ($chromium); install Debian's chromium package to run the browser tests"
  exit 77
fi
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "FAIL: node and npm are needed for the browser tests (Debian packages nodejs and npm)"
  exit 1
fi
if [ ! -f "$src/web/node_modules/playwright-core/package.json" ]; then
  echo "installing the npm packages of web/package-lock.json (once)"
  (cd "$src/web" && npm ci --ignore-scripts --no-audit --no-fund)
fi
mkdir -p "$artifacts"
rm -f "$artifacts"/*.png  # this run's screenshots only
export GRADEFLOW="$gradeflow" GRADEFLOW_SOURCE="$src" ARTIFACTS="$artifacts" CHROMIUM="$chromium"
tests="$src/tests/browser/operator.test.mjs $src/tests/browser/access.test.mjs"
[ -f "$src/tests/browser/records.test.mjs" ] && tests="$tests $src/tests/browser/records.test.mjs"
tests="$tests $src/tests/browser/mpc.test.mjs $src/tests/browser/field.test.mjs $src/tests/browser/defects.test.mjs $src/tests/browser/change.test.mjs $src/tests/browser/debug.test.mjs"
# One file after the other (each starts its own server and browser).
# shellcheck disable=SC2086
exec node --test --test-concurrency=1 --test-reporter=spec $tests
