#!/usr/bin/env bash
# Installs everything gradeflow's build, tests, fuzzers and benchmarks need, from Debian 12
# packages. Idempotent: when every package is already installed it only queries dpkg and exits.
# Usable on a fresh Debian 12 machine and in CI. Runs as root, or through sudo otherwise.
#
#   scripts/setup.sh            install what is missing
#   scripts/setup.sh --check    only report what is missing (exit 1 if anything is)
set -euo pipefail

PACKAGES=(
  # toolchain and build
  build-essential cmake ninja-build ccache pkg-config git g++
  clang libclang-rt-14-dev          # clang + compiler-rt: libFuzzer and sanitizers with clang
  # test and benchmark frameworks
  libgtest-dev libgmock-dev libbenchmark-dev
  # libraries
  libtinyxml2-dev nlohmann-json3-dev libcli11-dev
  libmuparser-dev                   # reference evaluator in tests/benchmarks
  libeigen3-dev                     # plants: linear algebra and AutoDiff Jacobians
  libsundials-dev                   # plants, optimizer: CVODES integration and forward sensitivities
  libnlopt-dev                      # optimizer: SLSQP and the other NLP algorithms
  libboost-dev                      # web: Boost.Beast HTTP/WebSocket server (header-only), Asio
  libsqlite3-dev                    # store: durable records (audit trail, runs, journal) in SQLite (WAL)
  libsodium-dev                     # store: Argon2id password hashes, HMAC-SHA-256 audit chain, random tokens
  libssl-dev                        # web: optional TLS (Boost.Asio SSL over OpenSSL)
  libmodbus-dev                     # io: field I/O over Modbus TCP (client and server)
  openssl                           # tests: a self-signed certificate for the HTTPS/WSS test
  # tools
  libxml2-utils                     # xmllint: schema checks (tests/schema/check_examples.sh)
  python3
  python3-pymodbus                  # tests: a Modbus TCP device to test the client against (tests/io/)
  python3-scipy python3-numpy       # benchmark only: bench/optimize_bench.sh runs the scipy reference beside gradeflow
  chromium                          # browser tests (playwright-core drives Debian's Chromium)
)

check_only=0
case "${1:-}" in
  --check) check_only=1 ;;
  "") ;;
  -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
  *) echo "setup.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
esac

# A package counts as present only when dpkg reports it fully installed.
missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Abbrev}' "$pkg" 2>/dev/null || true)
  if [[ "$status" != ii* ]]; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup.sh: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "setup.sh: missing: ${missing[*]}"
if ((check_only)); then
  exit 1
fi

if [[ "$(id -u)" -eq 0 ]]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
else
  echo "setup.sh: not root and sudo is not available; install as root: apt-get install ${missing[*]}" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
# Recommends are kept on purpose: clang's bring llvm-14 (llvm-symbolizer for sanitizer reports).
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"

# Verify: fail loudly if apt claimed success but something is still not installed.
still=()
for pkg in "${missing[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Abbrev}' "$pkg" 2>/dev/null || true)
  [[ "$status" == ii* ]] || still+=("$pkg")
done
if ((${#still[@]} > 0)); then
  echo "setup.sh: still missing after install: ${still[*]}" >&2
  exit 1
fi
echo "setup.sh: installed ${#missing[@]} package(s)"
