#!/usr/bin/env bash
# Installs missing dependencies, configures build/ (Release), builds everything and runs ctest.
# Extra arguments go to ctest, e.g.:
#   scripts/run-tests.sh -L unit
#   scripts/run-tests.sh -R 'sim\.'
# Environment: BUILD_DIR (default build), JOBS (default $(nproc); parallel compile jobs and
# parallel tests), DAECTL_SKIP_DEPS=1.
set -euo pipefail

repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo_root"

start=$SECONDS
report_time() {
  local rc=$?
  local elapsed=$((SECONDS - start))
  if [[ $rc -eq 0 ]]; then
    printf 'run-tests: passed in %dm%02ds\n' $((elapsed / 60)) $((elapsed % 60))
  else
    printf 'run-tests: FAILED (exit %d) after %dm%02ds\n' "$rc" $((elapsed / 60)) $((elapsed % 60)) >&2
  fi
}
trap report_time EXIT

build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
# Also used by the header_self_containment test, which drives a nested build.
export CMAKE_BUILD_PARALLEL_LEVEL=$jobs

bash scripts/install-deps.sh

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j "$jobs"
# The tests are independent (each writes below its own folder of the build tree), so they run
# $jobs at a time; the longest ones (header_self_containment, the consumer projects) are builds.
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
