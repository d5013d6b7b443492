#!/usr/bin/env bash
# Installs the Debian 12 packages daectl needs, and only those that are missing.
#
#   scripts/install-deps.sh          build + test dependencies (toml++ and CLI11: the daectl program;
#                                    SQLite and OpenMPI: daectl sweep; NLopt: daectl tune)
#   scripts/install-deps.sh --plot   also python3, python3-matplotlib, python3-numpy
#   scripts/install-deps.sh --docs   also doxygen (the API reference, target `docs`)
#   scripts/install-deps.sh --sanitize  also clang-14, its sanitizer runtimes and llvm-14 (the
#                                    symbolizer): scripts/run-sanitizers.sh; .ci/run uses it
#   scripts/install-deps.sh --fuzz   also clang-14 and its sanitizer and libFuzzer runtimes
#                                    (scripts/run-fuzz.sh; .ci/run uses it)
#   scripts/install-deps.sh --tidy   also clang-14 and clang-tidy-14 (scripts/run-tidy.sh; .ci/run uses it)
#
# Uses apt-get directly as root, through sudo otherwise. Set DAECTL_SKIP_DEPS=1 to skip.
set -euo pipefail

usage() {
  echo "usage: $0 [--plot] [--docs] [--sanitize] [--fuzz] [--tidy]" >&2
}

want_plot=0
want_docs=0
want_sanitize=0
want_fuzz=0
want_tidy=0
for arg in "$@"; do
  case "$arg" in
    --plot) want_plot=1 ;;
    --docs) want_docs=1 ;;
    --sanitize) want_sanitize=1 ;;
    --fuzz) want_fuzz=1 ;;
    --tidy) want_tidy=1 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "install-deps: unknown argument '$arg'" >&2; usage; exit 2 ;;
  esac
done

if [[ "${DAECTL_SKIP_DEPS:-0}" == "1" ]]; then
  echo "install-deps: DAECTL_SKIP_DEPS=1, not checking packages"
  exit 0
fi

packages=(cmake g++ make libeigen3-dev libsundials-dev libgtest-dev libgmock-dev libbenchmark-dev libtomlplusplus-dev libcli11-dev libsqlite3-dev sqlite3 libopenmpi-dev openmpi-bin libnlopt-cxx-dev)
if [[ $want_plot -eq 1 ]]; then
  packages+=(python3 python3-matplotlib python3-numpy)
fi
if [[ $want_docs -eq 1 ]]; then
  packages+=(doxygen)
fi
if [[ $want_sanitize -eq 1 ]]; then
  packages+=(clang-14 libclang-rt-14-dev llvm-14)
fi
if [[ $want_fuzz -eq 1 ]]; then
  packages+=(clang-14 libclang-rt-14-dev)
fi
if [[ $want_tidy -eq 1 ]]; then
  packages+=(clang-14 clang-tidy-14)
fi

if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  echo "install-deps: dpkg-query/apt-get not found: this is not a Debian-based system." >&2
  echo "install-deps: make sure the equivalents of these are installed: ${packages[*]}" >&2
  echo "install-deps: continuing; CMake will report anything that is missing." >&2
  exit 0
fi

missing=()
for pkg in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
  if [[ "$status" != "installed" ]]; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all required packages are installed"
  exit 0
fi

echo "install-deps: missing packages: ${missing[*]}"

if [[ $(id -u) -eq 0 ]]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install-deps: not running as root and sudo is not available." >&2
  echo "install-deps: install them as root with:" >&2
  echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi

"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${missing[@]}"
echo "install-deps: installed ${missing[*]}"
