#!/usr/bin/env bash
# Builds the benchmark programs (benchmarks/*.cpp -> BUILD_DIR/benchmarks/<name>, CMake target
# daectl_benchmarks; they are not part of the default build) and runs them.
#   scripts/run-benchmarks.sh                  every program, Google Benchmark's default timing
#   scripts/run-benchmarks.sh bench_delta_loop bench_rbf -- --benchmark_repetitions=3
#                                              the named programs; arguments after -- go to each
#   scripts/run-benchmarks.sh --smoke          every benchmark of every program once
#                                              (--benchmark_min_time=0): what CI runs to show that
#                                              they build and run to the end; not a measurement
# A program that exits non-zero, or a benchmark that reports an error (SkipWithError, e.g. a
# loop whose integrator gave up), fails the run with its name. Measure on an idle machine and
# give the load (`uptime`) with every figure (docs/performance.md).
# Environment: BUILD_DIR (default build; configured as Release if it is not configured yet),
# JOBS (default $(nproc)).
set -euo pipefail

repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo_root"
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
start=$SECONDS

smoke=0
names=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --smoke) smoke=1 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "run-benchmarks: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) names+=("$1") ;;
  esac
  shift
done

if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
elif ! grep -q '^CMAKE_BUILD_TYPE:[A-Z]*=Release$' "$build_dir/CMakeCache.txt"; then
  echo "run-benchmarks: warning: $build_dir is not a Release build; its timings mean little" >&2
fi
if ! grep -q '^benchmark_DIR:PATH=/' "$build_dir/CMakeCache.txt"; then
  echo "run-benchmarks: Google Benchmark was not found when $build_dir was configured;" \
       "install it with: scripts/install-deps.sh (Debian package libbenchmark-dev)" >&2
  exit 2
fi

available=()
for src in benchmarks/*.cpp; do available+=("$(basename "$src" .cpp)"); done
if [ ${#names[@]} -eq 0 ]; then names=("${available[@]}"); fi
for name in "${names[@]}"; do
  if [[ " ${available[*]} " != *" $name "* ]]; then
    echo "run-benchmarks: no benchmark program '$name'; there are: ${available[*]}" >&2
    exit 2
  fi
done

cmake --build "$build_dir" -j "$jobs" --target "${names[@]}"

args=("${extra[@]}")
if [ "$smoke" = 1 ]; then args=(--benchmark_min_time=0 "${args[@]}"); fi
failed=()
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for name in "${names[@]}"; do
  echo "=== $name ${args[*]}"
  if ! "$build_dir/benchmarks/$name" "${args[@]}" 2>&1 | tee "$log"; then
    failed+=("$name exited with status ${PIPESTATUS[0]}")
  elif grep -q 'ERROR OCCURRED' "$log"; then
    failed+=("$name: $(grep -m1 'ERROR OCCURRED' "$log" | sed 's/  */ /g')")
  fi
done

elapsed=$((SECONDS - start))
if [ ${#failed[@]} -gt 0 ]; then
  printf 'run-benchmarks: FAILED: %s\n' "${failed[@]}" >&2
  exit 1
fi
printf 'run-benchmarks: %d programs ran in %dm%02ds\n' "${#names[@]}" $((elapsed / 60)) $((elapsed % 60))
