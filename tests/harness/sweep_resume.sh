#!/usr/bin/env bash
# A sweep killed by SIGKILL in the middle resumes: the same command run again skips the recorded
# variants, finishes, and leaves a database equal to an uninterrupted run's (wall times aside).
# With an MPI launcher, the killed process is rank 0 (a lost rank: the launcher ends the job),
# and the resumed sweep runs under the launcher again; the reference is the threaded sweep.
#   sweep_resume.sh DAECTL SPEC OUT_DIR [LAUNCHER ARGS...]   (SPEC: a few seconds on 2 threads)
set -u
daectl="$1" spec="$2" out="$3"
shift 3
launch=("$@")
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rows() { if [ -s "$1" ]; then sqlite3 "$1" "SELECT count(*) FROM variants" 2>/dev/null || echo 0; else echo 0; fi; }
rm -rf "$out"
mkdir -p "$out"

"$daectl" sweep "$spec" --out "$out/uninterrupted" --threads 2 >"$out/uninterrupted.log" 2>&1 || fail "uninterrupted sweep: exit $?"
total=$(sqlite3 "$out/uninterrupted/sweep.sqlite" "SELECT variants FROM sweep")

"${launch[@]}" "$daectl" sweep "$spec" --out "$out/killed" --threads 2 >"$out/killed.log" 2>&1 &
pid=$!
for _ in $(seq 1 1000); do  # until 3 variants are committed (at most 20 s)
  [ "$(rows "$out/killed/sweep.sqlite")" -ge 3 ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.02
done
# The process that writes the database (rank 0 under MPI) holds the lock and wrote its pid there.
writer=$(cat "$out/killed/sweep.lock" 2>/dev/null)
[ -n "$writer" ] || fail "no process id in $out/killed/sweep.lock"
kill -KILL "$writer" 2>/dev/null
wait "$pid"
rc=$?
if [ ${#launch[@]} -eq 0 ]; then
  [ "$rc" -eq 137 ] || fail "the sweep ended with exit $rc before it could be killed (make SPEC longer)"
else
  [ "$rc" -ne 0 ] || fail "the launcher exited 0: the sweep ended before it could be killed (make SPEC longer)"
fi
killed=$(rows "$out/killed/sweep.sqlite")
[ "$killed" -ge 3 ] && [ "$killed" -lt "$total" ] || fail "after SIGKILL $killed of $total variants are recorded: not the middle of the sweep"
# The lock file stays behind; the kernel released the lock with the process.
[ -e "$out/killed/sweep.lock" ] || fail "no sweep.lock"

"${launch[@]}" "$daectl" sweep "$spec" --out "$out/killed" --threads 2 >"$out/resumed.log" 2>&1 || fail "resumed sweep: exit $?"
grep -q "$killed already in .*sweep.sqlite; running $((total - killed)) on" "$out/resumed.log" ||
  fail "the resumed sweep does not say it skips the $killed recorded variants"
[ ! -e "$out/killed/tmp" ] || fail "the variants' temporary folders were left in $out/killed/tmp"
bash "$here/sweep_db_equal.sh" "$out/uninterrupted/sweep.sqlite" "$out/killed/sweep.sqlite" || fail "the resumed database differs"
echo "killed after $killed of $total variants; resumed to the uninterrupted run's database"
