#!/usr/bin/env bash
# Static analysis (docs/testing.md, "Static analysis"): clang-tidy-14 with the checked-in
# .clang-tidy on the library's headers and the program's sources. Zero findings is the bar.
#
#   scripts/run-tidy.sh               analyse include/ and src/ (build-tidy/, configured only)
#   scripts/run-tidy.sh --self-test   prove that it fails: tests/tidy/finding.cpp (a known
#                                     finding) must be reported and fail, tests/tidy/clean.cpp
#                                     (the same code fixed) must pass
#   BUILD_DIR=../bt JOBS=4 CLANG_TIDY=clang-tidy-15 scripts/run-tidy.sh
#
# What is analysed: every translation unit under src/ in the compile database (the daectl
# program: harness, scenario loader, sweeps), which instantiates the library's templates for the
# three robots, and the two umbrella-header TUs that tests/CMakeLists.txt generates for the
# header self-containment check (daectl/daectl.hpp and daectl/sim.hpp: every public header,
# including the SUNDIALS part). Findings in headers count through HeaderFilterRegex
# (include/daectl and src/), each reported once however many TUs include it.
#
# Exit status: 0 no finding; 1 findings (or a TU that does not compile); 2 usage or setup.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD

tidy=${CLANG_TIDY:-clang-tidy-14}
build=${BUILD_DIR:-$root/build-tidy}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}

usage() { echo "usage: $0 [--self-test]" >&2; }
mode=run
case "${1:-}" in
  "") ;;
  --self-test) mode=self-test ;;
  -h|--help) usage; exit 0 ;;
  *) echo "run-tidy: unknown argument '$1'" >&2; usage; exit 2 ;;
esac

if ! command -v "$tidy" >/dev/null 2>&1; then
  echo "run-tidy: $tidy not found (Debian: apt-get install clang-tidy-14, or scripts/install-deps.sh --tidy)" >&2
  exit 2
fi

# analyse LABEL DATABASE_DIR TU... : runs clang-tidy on each TU (JOBS at a time), prints every
# distinct finding once; returns 1 on a finding or error.
analyse() {
  local label=$1 db=$2
  shift 2
  local logs
  logs=$(mktemp -d)
  local start=$SECONDS
  local i=0
  for tu in "$@"; do
    i=$((i + 1))
    printf '%s\0%s\0' "$logs/$(printf %03d "$i").log" "$tu"
  done | xargs -0 -P "$jobs" -n 2 sh -c '"$0" -p "$1" --quiet "$3" >"$2" 2>&1 || true' "$tidy" "$db"
  local findings
  findings=$(cat "$logs"/*.log 2>/dev/null |
    grep -E '^/[^:]+:[0-9]+:[0-9]+: (warning|error): |^Error while processing|^Skipping .*[Cc]ompile command' |
    sed "s|^$root/||" | sort -u || true)
  local elapsed=$((SECONDS - start))
  if [ -n "$findings" ]; then
    echo "run-tidy: $label: $(printf '%s\n' "$findings" | grep -c .) finding(s) in $# translation units (${elapsed} s):"
    printf '%s\n' "$findings" | sed 's/^/  /'
    echo "run-tidy: by check:"
    printf '%s\n' "$findings" | grep -oE '\[[^]]+\]$' | sort | uniq -c | sort -rn | sed 's/^/  /'
    rm -rf "$logs"
    return 1
  fi
  echo "run-tidy: $label: no findings in $# translation units (${elapsed} s, $jobs at a time)"
  rm -rf "$logs"
  return 0
}

if [ "$mode" = self-test ]; then
  # A compile database of the two fixtures, analysed with the repository's .clang-tidy (found
  # from tests/tidy/ upwards) through the same function as a normal run.
  db=$(mktemp -d)
  trap 'rm -rf "$db"' EXIT
  {
    echo "["
    echo "  {\"directory\": \"$root\", \"file\": \"$root/tests/tidy/finding.cpp\", \"command\": \"clang++ -std=c++20 -c $root/tests/tidy/finding.cpp\"},"
    echo "  {\"directory\": \"$root\", \"file\": \"$root/tests/tidy/clean.cpp\", \"command\": \"clang++ -std=c++20 -c $root/tests/tidy/clean.cpp\"}"
    echo "]"
  } >"$db/compile_commands.json"
  out=$db/finding.out
  if analyse "tests/tidy/finding.cpp" "$db" "$root/tests/tidy/finding.cpp" >"$out" 2>&1; then
    cat "$out"
    echo "run-tidy: self-test FAILED: the known finding in tests/tidy/finding.cpp was not reported" >&2
    exit 1
  fi
  cat "$out"
  for expect in "tests/tidy/finding.cpp:[0-9]+:[0-9]+: warning: .*\[performance-unnecessary-value-param\]" \
                "tests/tidy/finding.cpp:[0-9]+:[0-9]+: warning: .*\[bugprone-use-after-move\]"; do
    if ! grep -Eq "$expect" "$out"; then
      echo "run-tidy: self-test FAILED: no finding matching '$expect'" >&2
      exit 1
    fi
  done
  if ! analyse "tests/tidy/clean.cpp" "$db" "$root/tests/tidy/clean.cpp"; then
    echo "run-tidy: self-test FAILED: the fixed fixture tests/tidy/clean.cpp has findings" >&2
    exit 1
  fi
  echo "run-tidy: self-test passed: the known findings fail the run, the fixed code passes"
  exit 0
fi

# Configure only: clang-tidy needs the compile database and the generated header TUs, no build.
cxx=g++
command -v clang++-14 >/dev/null 2>&1 && cxx=clang++-14
if ! cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
    -DCMAKE_CXX_COMPILER="$cxx" -DDAECTL_BUILD_EXAMPLES=OFF -DDAECTL_BUILD_BENCHMARKS=OFF >"$build.configure.log" 2>&1; then
  cat "$build.configure.log" >&2
  echo "run-tidy: configuring $build failed" >&2
  exit 2
fi
rm -f "$build.configure.log"

mapfile -t tus < <(grep -oE '"file": *"[^"]*"' "$build/compile_commands.json" | sed -E 's/"file": *"([^"]*)"/\1/' |
  grep -E "^$root/src/.*\.cpp$" | sort -u)
tus+=("$build/tests/header_check/daectl_daectl_hpp.cpp" "$build/tests/header_check/daectl_sim_hpp.cpp")
for tu in "${tus[@]}"; do
  [ -f "$tu" ] || { echo "run-tidy: $tu is missing (tests/CMakeLists.txt's header check?)" >&2; exit 2; }
done
echo "run-tidy: $tidy on ${#tus[@]} translation units, $jobs at a time"
analyse "include/ and src/" "$build" "${tus[@]}"
