#!/usr/bin/env bash
# Sets up, builds and runs the main job: the quadruple tank (thesis section 3.7) live, holding
# grade A, with its DCS loops, the grade-change library ready to start, the operator interface
# in the browser and the REST API at http://127.0.0.1:8080/ (docs/api.md). Ctrl-C stops it.
# Usage: scripts/demo.sh [extra `gradeflow serve` options, e.g. --speed 5 --port 8081]
#        scripts/demo.sh --headless   the headless A -> B run with its trace (no server)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" >/dev/null  # as scripts/test.sh
cmake --build build-release -j "${GRADEFLOW_JOBS:-2}" --target gradeflow
if [[ "${1:-}" == "--headless" ]]; then
  shift
  mkdir -p out
  build-release/cli/gradeflow run examples/quadtank-a-to-b.xml --plant quadtank --grade A \
    --until 300 --events out/demo-events.jsonl --trend out/demo-trend.csv --every 5 "$@"
  echo "event log: out/demo-events.jsonl   trend: out/demo-trend.csv"
  exit 0
fi
library=library/quadtank
extra=()
# Until the library has been generated, offer the hand-written example chart.
if ! compgen -G "$library/*.xml" >/dev/null; then
  extra=(--chart examples/quadtank-a-to-b.xml)
fi
# Records, users and approvals live in var/demo/ (created on first start, kept afterwards):
# the SQLite store with its audit key, one user per role with a generated password in
# var/demo/<user>.password, and the library charts approved by the demo engineer.
gf=build-release/cli/gradeflow
state=var/demo
db="$state/records.db"
if [[ ! -f "$db" ]]; then
  mkdir -p "$state"
  chmod 700 "$state"
  for user in admin engineer operator viewer; do
    (umask 077; head -c 18 /dev/urandom | base64 | tr '+/' '-_' >"$state/$user.password")
    "$gf" users add "$user" --role "$user" --store "$db" --password-file "$state/$user.password"
  done
  approve=("$library"/*.xml)
  if ((${#extra[@]})); then approve+=("${extra[1]}"); fi
  "$gf" approve --store "$db" --user engineer --password-file "$state/engineer.password" \
    --meaning "approved for operation (demo)" "${approve[@]}"
  echo "demo users created: admin, engineer, operator, viewer; passwords in $state/<user>.password"
fi
# The port: 8080 unless the options give another (--port N or --port=N).
port=8080
port_args=(--port 8080)
args=("$@")
for ((k = 0; k < ${#args[@]}; k++)); do
  case "${args[k]}" in
    --port) port="${args[k + 1]:-8080}"; port_args=() ;;
    --port=*) port="${args[k]#--port=}"; port_args=() ;;
  esac
done
if [[ "$port" =~ ^[1-9][0-9]*$ ]]; then where="http://127.0.0.1:$port/"; else where="the address gradeflow serve prints below"; fi
echo "open $where in a browser and log in, e.g. as operator with the password in $state/operator.password (Ctrl-C stops the server)"
exec "$gf" serve --plant quadtank --grade A --library "$library" --store "$db" \
  "${port_args[@]}" "${extra[@]}" "$@"
