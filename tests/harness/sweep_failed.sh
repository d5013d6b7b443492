#!/usr/bin/env bash
# A variant that fails is recorded with its reason and simulated time and the sweep goes on:
# SPEC (tests/harness/data/sweeps/failing.toml) has 2 variants with a filter time constant of
# 1e-7 s, on which IDA gives up within a few ms, and 2 that complete. Exit status 1.
#   sweep_failed.sh DAECTL SPEC OUT_DIR
set -u
daectl="$1" spec="$2" out="$3"
fail() { echo "FAIL: $*"; echo "--- stdout"; cat "$out.log"; echo "--- stderr"; cat "$out.err"; exit 1; }
rm -rf "$out"
mkdir -p "$(dirname "$out")"
"$daectl" sweep "$spec" --out "$out" --export-csv >"$out.log" 2>"$out.err"
rc=$?
[ "$rc" -eq 1 ] || fail "exit $rc, expected 1"
grep -q "2 of 4 variants failed" "$out.err" || fail "the failures are not reported on stderr"
grep -q "4 of 4 variants recorded: 2 ok, 2 failed" "$out.log" || fail "no summary of the counts"
db="$out/sweep.sqlite"
q() { sqlite3 "$db" "$1"; }
[ "$(q "SELECT count(*) FROM variants WHERE status = 'failed' AND \"controller.filter_time_constant_s\" = 1e-7
         AND message LIKE 'IDA failed at t = %' AND failure_time_s > 0 AND failure_time_s < 0.2
         AND max_joint_error_rad IS NULL")" = 2 ] || fail "the failed variants are not recorded with their reason and time"
[ "$(q "SELECT count(*) FROM variants WHERE status = 'ok' AND \"controller.filter_time_constant_s\" = 0.005
         AND message IS NULL AND failure_time_s IS NULL AND max_joint_error_rad > 0 AND samples = 200")" = 2 ] ||
  fail "the other variants did not complete"
[ "$(q "SELECT ok || ' ' || failed FROM sweep")" = "2 2" ] || fail "the counts of the sweep table"
# The CSV quotes the messages (they hold commas): one line per variant.
[ "$(wc -l <"$out/variants.csv")" -eq 5 ] || fail "variants.csv does not have 4 rows"
grep -q '^2,.*,failed,"IDA failed at t = ' "$out/variants.csv" || fail "variants.csv lacks the quoted failure of variant 2"
echo "2 variants failed with their reasons, 2 completed"
