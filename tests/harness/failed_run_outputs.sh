#!/usr/bin/env bash
# A failing run into a folder that holds an earlier complete run: the new CSV stays
# <name>.csv.partial and is the only file reported incomplete (an older .partial and a
# directory named *.partial are not), and the earlier run's <name>.csv and metrics.csv are
# renamed to *.previous so that nothing complete-looking is left beside the failure.
#   failed_run_outputs.sh DAECTL SCENARIO OUT_DIR
set -u
daectl="$1" scenario="$2" out="$3"
fail() { echo "FAIL: $*"; echo "--- stderr"; cat "$out.stderr" 2>/dev/null; exit 1; }
rm -rf "$out"
"$daectl" run "$scenario" --out "$out" --set duration_s=0.05 >/dev/null 2>&1 || fail "the first run failed"
mkdir -p "$out/old_dir.partial" && echo "t" >"$out/older.csv.partial"
touch -d '2020-01-01' "$out/older.csv.partial"
# x amplitude 1.2 m: the reference leaves the workspace (the library names the time and the pose).
"$daectl" run "$scenario" --out "$out" --set duration_s=0.5 --set reference.amplitude_x_m=1.2 >/dev/null 2>"$out.stderr"
rc=$?
[ "$rc" -eq 1 ] || fail "exit status $rc, expected 1"
grep -q "simulation failed: .*t = " "$out.stderr" || fail "the failure does not name the time"
grep -q "incomplete output left in .*backstepping.csv.partial" "$out.stderr" || fail "the partial CSV is not reported"
! grep -q "older.csv.partial\|old_dir.partial" "$out.stderr" || fail "an earlier run's .partial or a directory is reported"
[ -f "$out/backstepping.csv.previous" ] && [ ! -e "$out/backstepping.csv" ] || fail "the earlier backstepping.csv was not renamed"
[ -f "$out/metrics.csv.previous" ] && [ ! -e "$out/metrics.csv" ] || fail "the earlier metrics.csv was not renamed"
grep -q "earlier run's backstepping.csv was renamed" "$out.stderr" || fail "the rename is not reported"
echo "failed run: exit 1, the partial CSV reported alone, the earlier outputs renamed to *.previous"
