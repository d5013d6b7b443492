#!/usr/bin/env bash
# Builds tests and programs with AddressSanitizer and UndefinedBehaviorSanitizer (-O1, a
# separate build folder; UBSan aborts on the first report) and runs them with ctest.
#   scripts/run-sanitizers.sh            the parsers and programs: the daectl program (scenario
#                                        loader, its fuzz test), the example programs, the unit
#                                        tests (RBF file reader, CSV writer, models, laws)
#   scripts/run-sanitizers.sh --all      everything ctest runs (the sim tests too; about 50 min
#                                        on 2 cores)
# Environment: BUILD_DIR (default build-sanitize), JOBS (default $(nproc)).
# Never built here: the benchmarks (speed, not memory safety), the header self-containment
# check and the consumer projects (they compile, they do not run library code), the API docs.
set -euo pipefail

repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo_root"
build_dir=${BUILD_DIR:-build-sanitize}
jobs=${JOBS:-$(nproc)}
start=$SECONDS

flags="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DDAECTL_BUILD_BENCHMARKS=OFF >/dev/null
all=0
[ "${1:-}" = "--all" ] && { all=1; shift; }
if [ "$all" = 1 ]; then
  cmake --build "$build_dir" -j "$jobs"
  selection=()
else
  cmake --build "$build_dir" -j "$jobs" --target daectl_cli daectl_scenario_fuzz daectl_compare_csv daectl_unit_tests \
    delta_compare delta_backstepping delta_dsc_smc pkm_compare arm_force_position user_model
  selection=(-R '^(unit|harness|example)\.')
fi

# detect_leaks: the programs must not leak; halt_on_error: the first report fails the test.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ "$all" = 1 ]; then
  selection=(-E '^(header_self_containment|consumer|consumer_add_subdirectory|docs\.api_reference)$')
fi
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "${selection[@]}" "$@"
elapsed=$((SECONDS - start))
printf 'run-sanitizers: passed in %dm%02ds\n' $((elapsed / 60)) $((elapsed % 60))
