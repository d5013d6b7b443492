#!/usr/bin/env bash
# Builds tests and programs with AddressSanitizer and UndefinedBehaviorSanitizer (-O1, a
# separate build folder; UBSan aborts on the first report) and runs them with ctest.
#   scripts/run-sanitizers.sh [--ci]     what .ci/run runs: the unit tests (RBF file reader, CSV
#                                        writer, models, laws, with Eigen's assertions on), the
#                                        sim tests (IDA adapter, closed loops, user models), the
#                                        daectl program and the example programs with their tests
#                                        (scenario loader, sweeps, RBF network files, CSV output,
#                                        signals); not the MPI sweeps nor the allocation tests
#   scripts/run-sanitizers.sh --all      everything ctest runs, those two too
#   scripts/run-sanitizers.sh --self-test  proves the job can fail: builds the fixture of
#                                        tests/fuzz/self_test/sanitizer with the same compiler,
#                                        flags and options as the build above and succeeds only if
#                                        ASan reports its out-of-bounds read, UBSan its signed
#                                        overflow (stopping there), and the in-bounds copy passes
# Compiler: clang-14 (Debian packages clang-14 libclang-rt-14-dev llvm-14; scripts/install-deps.sh
# --sanitize), with line tables only (-gline-tables-only: file and line in every report, the
# symbolizer from llvm-14). Measured on a harness TU, ASan + UBSan -O1: g++ 12 with -g 291 s of
# CPU time and 4.3 GB, clang-14 with line tables 54 s and 1.2 GB (docs/testing.md, "Sanitizers").
# Environment: BUILD_DIR (default build-sanitize), JOBS (default $(nproc)).
# Never built here: the benchmarks (speed, not memory safety), the header self-containment
# check and the consumer projects (they compile, they do not run library code), the API docs.
set -euo pipefail

repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo_root"
build_dir=${BUILD_DIR:-build-sanitize}
jobs=${JOBS:-$(nproc)}
start=$SECONDS

cxx=clang++-14
symbolizer=/usr/lib/llvm-14/bin/llvm-symbolizer
missing=()
if ! command -v "$cxx" >/dev/null 2>&1; then
  missing+=(clang-14 libclang-rt-14-dev)
elif [ ! -f "$("$cxx" -print-resource-dir)/lib/linux/libclang_rt.asan-$(uname -m).a" ]; then
  missing+=(libclang-rt-14-dev)
fi
[ -x "$symbolizer" ] || missing+=(llvm-14)
if [ ${#missing[@]} -gt 0 ]; then
  echo "run-sanitizers: missing Debian packages: ${missing[*]}" >&2
  echo "run-sanitizers: install them with: scripts/install-deps.sh --sanitize" >&2
  exit 2
fi

flags="-O1 -gline-tables-only -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# The same settings for the build and for the self-test's fixture.
sanitize_args=(-DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="$flags"
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined")
# A build folder configured with another compiler (g++ before) is configured afresh.
for dir in "$build_dir" "$build_dir/sanitizer-self-test"; do
  if [ -f "$dir/CMakeCache.txt" ] && ! grep -q "^CMAKE_CXX_COMPILER:[A-Z]*=.*$cxx\$" "$dir/CMakeCache.txt"; then
    rm -f "$dir/CMakeCache.txt"
    rm -rf "$dir/CMakeFiles"
  fi
done
# detect_leaks: the programs must not leak; halt_on_error: the first report fails the test.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=1
export ASAN_SYMBOLIZER_PATH=$symbolizer
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

if [ "${1:-}" = "--self-test" ]; then
  fixture_dir="$build_dir/sanitizer-self-test"
  cmake -S tests/fuzz/self_test/sanitizer -B "$fixture_dir" "${sanitize_args[@]}" >/dev/null
  cmake --build "$fixture_dir" -j "$jobs" >/dev/null
  failed=()
  # expect_failure CASE PATTERN...: the fixture's ctest entry fails and its output matches each PATTERN.
  expect_failure() {
    local case=$1 out
    shift
    if out=$(ctest --test-dir "$fixture_dir" --output-on-failure -R "^sanitizer_fixture\\.$case\$" 2>&1); then
      failed+=("sanitizer_fixture.$case passed: its defect was not reported")
      return
    fi
    local p
    for p in "$@"; do
      grep -Eq -- "$p" <<<"$out" || failed+=("sanitizer_fixture.$case: no '$p' in its output")
    done
    if grep -q 'went on' <<<"$out"; then failed+=("sanitizer_fixture.$case ran on after the report"); fi
  }
  expect_failure oob_read 'ERROR: AddressSanitizer: heap-buffer-overflow' 'READ of size 4'
  expect_failure ub 'runtime error: signed integer overflow'
  if ! out=$(ctest --test-dir "$fixture_dir" --output-on-failure -R '^sanitizer_fixture\.clean$' 2>&1) ||
     ! grep -q '100% tests passed' <<<"$out"; then
    failed+=("sanitizer_fixture.clean failed: $out")
  fi
  elapsed=$((SECONDS - start))
  if [ ${#failed[@]} -gt 0 ]; then
    printf 'run-sanitizers --self-test: FAILED: %s\n' "${failed[@]}" >&2
    exit 1
  fi
  printf 'run-sanitizers --self-test: passed in %ds (ASan reported the out-of-bounds read, UBSan the overflow and stopped there, the in-bounds fixture passed)\n' "$elapsed"
  exit 0
fi

cmake -S . -B "$build_dir" "${sanitize_args[@]}" -DDAECTL_BUILD_BENCHMARKS=OFF >/dev/null
mode=ci
case "${1:-}" in
  --all) mode=all; shift ;;
  --ci) shift ;;
esac
programs=(daectl_cli daectl_scenario_fuzz daectl_sweep_unit_test daectl_compare_csv
  delta_compare delta_backstepping delta_dsc_smc pkm_compare arm_force_position user_model)
case "$mode" in
  all)
    cmake --build "$build_dir" -j "$jobs"
    selection=(-E '^(header_self_containment|consumer|consumer_add_subdirectory|docs\.api_reference)$')
    ;;
  ci)
    cmake --build "$build_dir" -j "$jobs" --target "${programs[@]}" daectl_unit_tests daectl_sim_tests
    # Not the MPI sweeps: OpenMPI itself is not built with the sanitizers (its start-up
    # allocations would be LeakSanitizer's to judge); its use is checked by the Release tests.
    # Not the allocation tests: they run the laws and loops that the unit and sim tests run
    # here, and what they add, counting heap calls, the Release build checks.
    selection=(-R '^(unit|sim|harness|example)\.' -E 'mpi')
    ;;
esac

ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "${selection[@]}" "$@"
elapsed=$((SECONDS - start))
printf 'run-sanitizers: passed in %dm%02ds\n' $((elapsed / 60)) $((elapsed % 60))
