#!/usr/bin/env bash
# The results do not depend on the number of threads or processes: --threads 1, --threads 2 and,
# given an MPI launcher, `LAUNCHER -n 2` and `LAUNCHER -n 3` (1 and 2 worker ranks) give
# databases equal in every column but the wall times (sweep_db_equal.sh).
#   sweep_threads.sh DAECTL SPEC OUT_DIR [LAUNCHER ARGS...]   (e.g. mpirun --oversubscribe)
set -u
daectl="$1" spec="$2" out="$3"
shift 3
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
for n in 1 2; do
  "$daectl" sweep "$spec" --out "$out/threads$n" --threads "$n" >"$out/threads$n.log" 2>&1 || fail "--threads $n: exit $?"
  grep -Eq "on $n threads?$" "$out/threads$n.log" || fail "--threads $n did not run on $n threads"
done
bash "$here/sweep_db_equal.sh" "$out/threads1/sweep.sqlite" "$out/threads2/sweep.sqlite" || fail "the databases differ"
if [ $# -gt 0 ]; then
  for n in 2 3; do
    "$@" -n $n "$daectl" sweep "$spec" --out "$out/ranks$n" >"$out/ranks$n.log" 2>&1 || fail "$* -n $n: exit $?"
    grep -Eq "on $((n - 1)) MPI worker ranks?$" "$out/ranks$n.log" || fail "-n $n did not run on $((n - 1)) worker ranks"
    bash "$here/sweep_db_equal.sh" "$out/threads1/sweep.sqlite" "$out/ranks$n/sweep.sqlite" || fail "-n $n differs from --threads 1"
  done
fi
