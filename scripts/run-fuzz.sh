#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang-14 (ASan + UBSan, -O1) in their own build
# folder and runs each for SECONDS on a temporary copy of its seed corpus (docs/testing.md,
# "Fuzzing"). The repository's corpus is never modified; what a run finds is saved to a findings
# folder, named at the end.
#
#   scripts/run-fuzz.sh SECONDS [TARGET...]   targets: fuzz_rbf_network fuzz_scenario (default: both)
#   scripts/run-fuzz.sh --self-test           proves the job can fail: the deliberately broken
#                                             fixture must be reported with its crashing corpus
#                                             entry, the same parser with its check must pass
#
# Exit status: 0 nothing found; 1 a finding (target and input named; reproduce with the printed
# command); 2 usage, missing packages or a build failure.
# Environment: BUILD_DIR (default build-fuzz), JOBS (default 2: build jobs, and with 2 or more the
# targets run side by side, one core each), FINDINGS_DIR (default
# $BUILD_DIR/findings/<date-time>), RSS_LIMIT_MB (default 2048), MALLOC_LIMIT_MB (default 512: a
# single allocation above it is a finding), TIMEOUT_S (default 10: an input that takes longer is
# a finding).
set -euo pipefail

repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo_root"
usage() {
  sed -n '7,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

self_test=0
if [ "${1:-}" = "--self-test" ]; then
  [ $# -eq 1 ] || usage
  self_test=1
  shift
else
  [ $# -ge 1 ] || usage
  case "$1" in '' | *[!0-9]*) echo "run-fuzz: SECONDS must be a whole number of seconds, got '$1'" >&2; usage ;; esac
  seconds=$1
  shift
fi
all_targets=(fuzz_rbf_network fuzz_scenario)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  case " ${all_targets[*]} " in *" $t "*) ;; *) echo "run-fuzz: unknown target '$t' (known: ${all_targets[*]})" >&2; exit 2 ;; esac
done

build_dir=${BUILD_DIR:-build-fuzz}
jobs=${JOBS:-2}
rss_limit_mb=${RSS_LIMIT_MB:-2048}
malloc_limit_mb=${MALLOC_LIMIT_MB:-512}
timeout_s=${TIMEOUT_S:-10}

# --- prerequisites: clang-14 and its libFuzzer runtime (Debian: clang-14 libclang-rt-14-dev) ------
cxx=clang++-14
missing=()
if ! command -v "$cxx" >/dev/null 2>&1; then
  missing+=(clang-14 libclang-rt-14-dev)
else
  fuzzer_rt="$("$cxx" -print-resource-dir)/lib/linux/libclang_rt.fuzzer-$(uname -m).a"
  [ -f "$fuzzer_rt" ] || missing+=(libclang-rt-14-dev)
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "run-fuzz: missing Debian packages: ${missing[*]}" >&2
  echo "run-fuzz: install them with: sudo apt-get install ${missing[*]}" >&2
  exit 2
fi

configure_and_build() {
  local self=$1
  shift
  if ! cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=None \
      -DDAECTL_BUILD_FUZZERS=ON -DDAECTL_FUZZ_SELF_TEST="$self" -DDAECTL_BUILD_TESTS=OFF \
      -DDAECTL_BUILD_EXAMPLES=OFF -DDAECTL_BUILD_BENCHMARKS=OFF -DDAECTL_INSTALL=OFF >"$build_dir.configure.log" 2>&1; then
    cat "$build_dir.configure.log" >&2
    echo "run-fuzz: configuring $build_dir failed (log above)" >&2
    exit 2
  fi
  rm -f "$build_dir.configure.log"
  for t in "$@"; do
    if [ "$t" = fuzz_scenario ] && [ ! -d "$build_dir/tests/fuzz/CMakeFiles/fuzz_scenario.dir" ]; then
      echo "run-fuzz: fuzz_scenario is not configured: the daectl program's libraries need toml++ and CLI11" \
           "(Debian: libtomlplusplus-dev libcli11-dev; scripts/install-deps.sh installs them)" >&2
      exit 2
    fi
  done
  if ! cmake --build "$build_dir" -j "$jobs" --target "$@"; then
    echo "run-fuzz: building $* failed" >&2
    exit 2
  fi
}

# Temporary folders (corpus copies, working directories) go when the script ends, however it ends.
temporaries=()
trap 'rm -rf "${temporaries[@]}"' EXIT

export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}

# run_target TARGET SECONDS CORPUS FINDINGS [LABEL]: runs one fuzzer on a copy of CORPUS in an empty
# working directory; 0 if it found nothing, 1 otherwise (the input and the command that reproduces
# it printed). The fuzzer's output is left in FINDINGS/TARGET.log; last_stats holds its summary.
last_stats=""
last_findings=()
run_target() {
  local target=$1 secs=$2 corpus=$3 findings=$4 label=${5:-$3}
  local exe="$repo_root/$build_dir/tests/fuzz/$target"
  [[ "$build_dir" = /* ]] && exe="$build_dir/tests/fuzz/$target"
  local work
  work=$(mktemp -d "${TMPDIR:-/tmp}/daectl-fuzz.XXXXXX")
  temporaries+=("$work")
  mkdir -p "$work/corpus" "$work/cwd" "$findings/$target"
  cp -R "$corpus/." "$work/corpus/"
  local seeds
  seeds=$(find "$work/corpus" -type f | wc -l)
  local log="$findings/$target.log"
  local status=0
  echo "run-fuzz: $target for ${secs} s on a copy of $label ($seeds seeds)"
  local t0=$SECONDS
  (cd "$work/cwd" && "$exe" -max_total_time="$secs" -rss_limit_mb="$rss_limit_mb" -malloc_limit_mb="$malloc_limit_mb" \
      -timeout="$timeout_s" -print_final_stats=1 -artifact_prefix="$findings/$target/" "$work/corpus") >"$log" 2>&1 || status=$?
  local took=$((SECONDS - t0))
  local runs cov ft corpus_after
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  corpus_after=$(find "$work/corpus" -type f | wc -l)
  last_stats="$target: ${runs:-?} executions in ${took} s, coverage ${cov:-?} edges (${ft:-?} features), corpus $seeds -> $corpus_after inputs"
  echo "$last_stats" >"$findings/.$target.stats"
  mapfile -t last_findings < <(find "$findings/$target" -type f | sort)
  rm -rf "$work"
  if [ "$status" -ne 0 ] || [ ${#last_findings[@]} -gt 0 ]; then
    grep -E '^(==[0-9]+==ERROR|==fuzz==|SUMMARY|.*runtime error:|.*deadly signal|.*(crash|leak|timeout|oom|slow-unit)-)' "$log" | head -20 >&2 || true
    echo "run-fuzz: FINDING in $target (fuzzer exit status $status); full output: $log" >&2
    local f
    for f in "${last_findings[@]}"; do
      echo "run-fuzz:   input $f   reproduce: $exe $f" >&2
    done
    [ ${#last_findings[@]} -gt 0 ] || echo "run-fuzz:   no input was saved (see the log)" >&2
    return 1
  fi
  return 0
}

corpus_digest() { (cd tests/fuzz/corpus && find . -type f -print0 | sort -z | xargs -0 sha256sum | sha256sum); }

if [ "$self_test" = 1 ]; then
  start=$SECONDS
  configure_and_build ON fuzz_broken_fixture fuzz_fixed_fixture
  before=$(corpus_digest)
  findings=$(mktemp -d "${TMPDIR:-/tmp}/daectl-fuzz-self-test.XXXXXX")
  corpus=tests/fuzz/corpus/fuzz_broken_fixture
  failed=()
  # 1. The broken fixture: the job must fail, with ASan's out-of-bounds read, on the corpus entry
  #    that crashes an unchecked parser (saved as the finding, byte for byte).
  if run_target fuzz_broken_fixture 20 "$corpus" "$findings" 2>"$findings/broken.stderr"; then
    failed+=("the broken fixture was not reported")
  else
    grep -q 'ERROR: AddressSanitizer: heap-buffer-overflow' "$findings/fuzz_broken_fixture.log" ||
      failed+=("no AddressSanitizer heap-buffer-overflow report for the broken fixture")
    grep -q 'READ of size' "$findings/fuzz_broken_fixture.log" || failed+=("the report is not of an out-of-bounds read")
    grep -q "FINDING in fuzz_broken_fixture" "$findings/broken.stderr" || failed+=("the finding does not name the target")
    if [ ${#last_findings[@]} -ne 1 ] || ! cmp -s "${last_findings[0]}" "$corpus/oob_index"; then
      failed+=("the saved finding is not the corpus entry $corpus/oob_index (found: ${last_findings[*]:-none})")
    fi
    grep -q "input ${last_findings[0]:-none}" "$findings/broken.stderr" || failed+=("the finding does not name the input")
  fi
  # 2. The same parser with its check, on the same corpus: the job must pass.
  if ! run_target fuzz_fixed_fixture 5 "$corpus" "$findings" 2>"$findings/fixed.stderr"; then
    cat "$findings/fixed.stderr" >&2
    failed+=("the fixed fixture was reported")
  fi
  # 3. Neither run touched the repository's corpus.
  [ "$(corpus_digest)" = "$before" ] || failed+=("a run modified tests/fuzz/corpus")
  elapsed=$((SECONDS - start))
  if [ ${#failed[@]} -gt 0 ]; then
    printf 'run-fuzz --self-test: FAILED: %s\n' "${failed[@]}" >&2
    echo "run-fuzz --self-test: logs in $findings" >&2
    exit 1
  fi
  rm -rf "$findings"
  echo "run-fuzz --self-test: passed in ${elapsed} s (the broken fixture's out-of-bounds read reported with its corpus entry; the checked parser passed; the corpus unchanged)"
  exit 0
fi

start=$SECONDS
configure_and_build OFF "${targets[@]}"
findings=${FINDINGS_DIR:-$build_dir/findings/$(date +%Y%m%d-%H%M%S)}
mkdir -p "$findings"
findings=$(cd "$findings" && pwd)
before=$(corpus_digest)
found=()
summary=()
# The targets run side by side when JOBS allows (one core each; each is a single process), so
# the stage costs SECONDS once, not once per target.
run_one() { run_target "$1" "$seconds" "$2" "$findings" "$3" >"$findings/.$1.stdout" 2>"$findings/.$1.stderr"; }
pids=()
corpora=()
for t in "${targets[@]}"; do
  corpus="tests/fuzz/corpus/$t"
  label=$corpus
  if [ "$t" = fuzz_scenario ]; then
    label="$corpus and scenarios/*.toml"
    # Every shipped scenario is a seed, also one added to scenarios/ since the corpus was written.
    corpus=$(mktemp -d "${TMPDIR:-/tmp}/daectl-fuzz-seeds.XXXXXX")
    temporaries+=("$corpus")
    cp scenarios/*.toml "$corpus/"
    cp -f tests/fuzz/corpus/fuzz_scenario/* "$corpus/"  # the copies of the shipped ones are the same files
  fi
  corpora+=("$corpus")
  if [ "$jobs" -ge 2 ]; then
    run_one "$t" "$corpus" "$label" &
    pids+=($!)
  else
    status=0
    run_one "$t" "$corpus" "$label" || status=$?
    pids+=("status:$status")
  fi
done
for i in "${!targets[@]}"; do
  t=${targets[$i]}
  status=0
  case "${pids[$i]}" in
    status:*) status=${pids[$i]#status:} ;;
    *) wait "${pids[$i]}" || status=$? ;;
  esac
  cat "$findings/.$t.stdout"
  cat "$findings/.$t.stderr" >&2
  if [ "$status" -ne 0 ]; then
    found+=("$t")
  else
    rmdir "$findings/$t" 2>/dev/null || true
  fi
  summary+=("$(cat "$findings/.$t.stats" 2>/dev/null || echo "$t: no statistics (see $findings/$t.log)")")
  rm -f "$findings/.$t.stdout" "$findings/.$t.stderr" "$findings/.$t.stats"
  [ "${corpora[$i]}" = "tests/fuzz/corpus/$t" ] || rm -rf "${corpora[$i]}"
done
[ "$(corpus_digest)" = "$before" ] || { echo "run-fuzz: tests/fuzz/corpus was modified during the run" >&2; exit 2; }
elapsed=$((SECONDS - start))
printf 'run-fuzz: %s\n' "${summary[@]}"
if [ ${#found[@]} -gt 0 ]; then
  echo "run-fuzz: FAILED after $((elapsed / 60))m$(printf %02d $((elapsed % 60)))s: findings in ${found[*]}, saved under $findings" >&2
  echo "run-fuzz: keep each fixed finding as a corpus entry (docs/testing.md, \"Fuzzing\")" >&2
  exit 1
fi
echo "run-fuzz: passed in $((elapsed / 60))m$(printf %02d $((elapsed % 60)))s (logs in $findings)"
