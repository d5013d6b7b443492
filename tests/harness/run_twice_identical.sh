#!/usr/bin/env bash
# Run-to-run determinism of `daectl run` (issue 15): the same scenario and seed, with white
# noise on, run twice (the second time from another working directory, in the C locale) give a
# byte-identical CSV; a third run with another seed must give a different one, or the noise was
# not on and the comparison proved nothing. (The sweep's results across --threads:
# sweep_threads.sh; run -> resolved.toml -> run: roundtrip.cmake.)
#   run_twice_identical.sh DAECTL SCENARIO NAME SEED_KEY OUT_DIR [--set key=value ...]
set -u
daectl="$1" scenario="$2" name="$3" seed_key="$4" out="$5"
shift 5
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out/elsewhere"
"$daectl" run "$scenario" --out "$out/a" "$@" --set "$seed_key=11" >"$out/a.log" 2>&1 || fail "run a: exit $?"
(cd "$out/elsewhere" && LC_ALL=C "$daectl" run "$scenario" --out "$out/b" "$@" --set "$seed_key=11") >"$out/b.log" 2>&1 ||
  fail "run b: exit $?"
"$daectl" run "$scenario" --out "$out/c" "$@" --set "$seed_key=12" >"$out/c.log" 2>&1 || fail "run c: exit $?"
csv="$name.csv"
for r in a b c; do [ -s "$out/$r/$csv" ] || fail "run $r wrote no $csv"; done
rows=$(wc -l <"$out/a/$csv")
[ "$rows" -gt 100 ] || fail "only $rows lines in $csv: too short to compare"
cmp "$out/a/$csv" "$out/b/$csv" || fail "the same seed gave different CSVs ($out/a/$csv, $out/b/$csv)"
cmp -s "$out/a/$csv" "$out/c/$csv" && fail "seeds 11 and 12 gave the same CSV: the noise is not on"
echo "$csv: $rows lines, byte-identical across two runs with seed 11, different with seed 12"
