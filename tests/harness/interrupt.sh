#!/usr/bin/env bash
# SIGINT or SIGTERM during `daectl run` stops it at the next sample: exit 128 + signal, the
# message names the signal and the time, the CSV stays <name>.csv.partial (never a truncated
# <name>.csv) and no metrics.csv is written.
#   interrupt.sh DAECTL SCENARIO OUT_DIR SIGNAL(INT|TERM)
set -u
daectl="$1" scenario="$2" out="$3" sig="$4"
rm -rf "$out"
# 1000 s of simulated time: far longer than the wait below on any machine.
"$daectl" run "$scenario" --out "$out" --set duration_s=1000 --set output.every=1000 >"$out.stdout" 2>"$out.stderr" &
pid=$!
for _ in $(seq 1 200); do  # wait until the run writes its CSV (at most 20 s)
  [ -s "$out/backstepping.csv.partial" ] && break
  sleep 0.1
done
sleep 0.3
kill -"$sig" "$pid"
wait "$pid"
rc=$?
fail() { echo "FAIL: $*"; echo "--- stderr"; cat "$out.stderr"; exit 1; }
case "$sig" in INT) want=130 ;; TERM) want=143 ;; *) fail "unknown signal $sig" ;; esac
[ "$rc" -eq "$want" ] || fail "exit status $rc, expected $want"
grep -Eq "interrupted by SIG$sig at t = [0-9.]+ s" "$out.stderr" || fail "no 'interrupted by SIG$sig at t = ...' message"
grep -q "incomplete output left in .*backstepping.csv.partial" "$out.stderr" || fail "the partial CSV is not reported"
[ -s "$out/backstepping.csv.partial" ] || fail "no backstepping.csv.partial"
[ ! -e "$out/backstepping.csv" ] || fail "a complete-looking backstepping.csv was left"
[ ! -e "$out/metrics.csv" ] || fail "metrics.csv was written for an interrupted run"
echo "interrupted by SIG$sig: exit $rc, $(wc -l <"$out/backstepping.csv.partial") rows in backstepping.csv.partial"
