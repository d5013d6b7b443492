#!/usr/bin/env bash
# A worst_metrics name that no variant reports is found with the first finished variant: the
# sweep stops (exit 2) naming it and listing the metrics, keeps what it recorded, and the
# corrected spec (worst_metrics is not part of the spec's identity) resumes and completes.
#   sweep_worst_metric.sh DAECTL BAD_SPEC GOOD_SPEC OUT_DIR
set -u
daectl="$1" bad="$2" good="$3" out="$4"
fail() { echo "FAIL: $*"; for f in "$out".*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out" "$out".*.log
mkdir -p "$(dirname "$out")"
"$daectl" sweep "$bad" --out "$out" --threads 1 >"$out.bad.log" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "exit $rc, expected 2"
grep -q "sweep.worst_metrics: no metric named 'max_torque_N' (the variants report: .*max_torque_Nm" "$out.bad.log" ||
  fail "the message does not name the metric and list the reported ones"
total=$(sqlite3 "$out/sweep.sqlite" "SELECT variants FROM sweep")
kept=$(sqlite3 "$out/sweep.sqlite" "SELECT count(*) FROM variants")
[ "$kept" -ge 1 ] && [ "$kept" -lt "$total" ] || fail "$kept of $total variants recorded: the sweep did not stop early"
"$daectl" sweep "$good" --out "$out" >"$out.good.log" 2>&1 || fail "the corrected spec: exit $?"
grep -q "$kept already in" "$out.good.log" || fail "the corrected spec did not resume"
[ -s "$out/worst/worst.csv" ] || fail "no worst.csv"
echo "stopped after $kept of $total variants; the corrected spec resumed"
