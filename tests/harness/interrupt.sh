#!/usr/bin/env bash
# SIGINT or SIGTERM during a long run stops it at the next sample: exit 128 + signal, the
# message names the signal and the time, the CSV stays <file>.partial (never a truncated
# <file>) and, where given, no metrics file is written.
#   interrupt.sh SIGNAL(INT|TERM) OUT_DIR CSV_NAME METRICS_NAME|- -- COMMAND ARGS...
# COMMAND must write OUT_DIR/CSV_NAME and run far longer than a few seconds.
set -u
sig="$1" out="$2" csv="$3" metrics="$4"
shift 4
[ "$1" = "--" ] && shift
rm -rf "$out"
mkdir -p "$(dirname "$out")"
"$@" >"$out.stdout" 2>"$out.stderr" &
pid=$!
for _ in $(seq 1 200); do  # wait until the run writes its CSV (at most 20 s)
  [ -s "$out/$csv.partial" ] && break
  sleep 0.1
done
sleep 0.3
kill -"$sig" "$pid"
wait "$pid"
rc=$?
fail() { echo "FAIL: $*"; echo "--- stderr"; cat "$out.stderr"; exit 1; }
case "$sig" in INT) want=130 ;; TERM) want=143 ;; *) fail "unknown signal $sig" ;; esac
[ "$rc" -eq "$want" ] || fail "exit status $rc, expected $want"
grep -Eq "interrupted by SIG$sig at t = [0-9.e+-]+ s" "$out.stderr" || fail "no 'interrupted by SIG$sig at t = ...' message"
grep -q "incomplete output left in .*$csv.partial" "$out.stderr" || fail "the partial CSV is not reported"
[ -s "$out/$csv.partial" ] || fail "no $csv.partial"
[ ! -e "$out/$csv" ] || fail "a complete-looking $csv was left"
[ "$metrics" = "-" ] || [ ! -e "$out/$metrics" ] || fail "$metrics was written for an interrupted run"
echo "interrupted by SIG$sig: exit $rc, $(wc -l <"$out/$csv.partial") rows in $csv.partial"
