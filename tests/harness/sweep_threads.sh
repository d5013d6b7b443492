#!/usr/bin/env bash
# The results do not depend on the number of threads: --threads 1 and --threads 2 give databases
# equal in every column but the wall times (sweep_db_equal.sh).
#   sweep_threads.sh DAECTL SPEC OUT_DIR
set -u
daectl="$1" spec="$2" out="$3"
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
for n in 1 2; do
  "$daectl" sweep "$spec" --out "$out/threads$n" --threads "$n" >"$out/threads$n.log" 2>&1 || fail "--threads $n: exit $?"
  grep -Eq "on $n threads?$" "$out/threads$n.log" || fail "--threads $n did not run on $n threads"
done
bash "$here/sweep_db_equal.sh" "$out/threads1/sweep.sqlite" "$out/threads2/sweep.sqlite" || fail "the databases differ"
