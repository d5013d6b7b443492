#!/usr/bin/env bash
# A misspelt objective metric (tune_data/bad_metric.toml: rms_joint_error_radd) is bad input found
# with the first run: exit 2, the message names the spec's line, the name and the metrics that
# the runs report, and the tuning stops there (one evaluation at most is recorded).
#   tune_unknown_metric.sh DAECTL DATA_DIR OUT_DIR
set -u
daectl="$1" data="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
"$daectl" tune "$data/bad_metric.toml" --out "$out/t" --threads 2 >"$out/tune.log" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "exit $rc, expected 2"
grep -q "bad_metric.toml:39:1: no metric named 'rms_joint_error_radd' (the runs report: rms_joint_error_rad, " "$out/tune.log" ||
  fail "the message does not name the line, the metric and the reported ones"
[ "$(sqlite3 "$out/t/tune.sqlite" "SELECT count(*) FROM evaluations")" -le 1 ] || fail "the tuning went on"
echo "ok"
