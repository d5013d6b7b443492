#!/usr/bin/env bash
# Two sweeps never write one database: a second `daectl sweep` on the folder of a running one
# refuses (exit 2, naming the folder and the process holding DIR/sweep.lock) and changes nothing;
# SIGTERM then stops the first at its next sample (exit 143), keeping the finished variants.
#   sweep_lock.sh DAECTL SPEC OUT_DIR
set -u
daectl="$1" spec="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out".*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out" "$out".*.log
mkdir -p "$(dirname "$out")"
# 16 variants of 40 s on one thread: far longer than this test.
"$daectl" sweep "$spec" --out "$out" --threads 1 --set duration_s=40 >"$out.first.log" 2>&1 &
pid=$!
for _ in $(seq 1 500); do  # until the first holds the lock and has its database (at most 10 s)
  [ -s "$out/sweep.lock" ] && [ -s "$out/sweep.sqlite" ] && break
  sleep 0.02
done
[ -s "$out/sweep.sqlite" ] || fail "the first sweep did not start"
before=$(sqlite3 "$out/sweep.sqlite" "SELECT count(*) FROM variants")
"$daectl" sweep "$spec" --out "$out" --threads 1 >"$out.second.log" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "the second sweep: exit $rc, expected 2"
grep -q "another sweep is writing '$out' (process $pid holds '$out/sweep.lock')" "$out.second.log" ||
  fail "the second sweep does not name the folder and the process holding the lock"
kill -0 "$pid" 2>/dev/null || fail "the first sweep ended early"
kill -TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 143 ] || fail "the first sweep after SIGTERM: exit $rc, expected 143"
grep -Eq "interrupted by SIGTERM: .* [01] stopped in flight, .*the same command resumes" "$out.first.log" ||
  fail "no 'interrupted by SIGTERM' summary"
after=$(sqlite3 "$out/sweep.sqlite" "SELECT count(*) FROM variants")
counts=$(sqlite3 "$out/sweep.sqlite" "SELECT ok + failed FROM sweep")
[ "$after" -ge "$before" ] && [ "$counts" = "$after" ] || fail "rows $before -> $after, counts $counts"
[ ! -e "$out/tmp" ] || fail "temporary folders left in $out/tmp"
echo "the second sweep refused; SIGTERM kept $after finished variants"
