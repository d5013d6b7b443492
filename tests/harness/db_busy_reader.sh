#!/usr/bin/env bash
# A reader holding the database when daectl opens it (docs/sweeps.md, "Database"): an
# engineer's `sqlite3` or a plot script may have DIR/sweep.sqlite (or DIR/tune.sqlite) open at
# the moment daectl switches it to WAL, which needs the file to itself. daectl must wait for the
# reader (a busy timeout of 10 s) instead of failing with "database is locked". Forced here: the
# database exists in rollback-journal mode and an `sqlite3` process holds a SHARED lock on it for
# HOLD seconds while daectl starts. The run must succeed, and take at least most of HOLD, which
# proves the lock was in its way (without the busy timeout it fails at once).
#   db_busy_reader.sh DAECTL sweep|tune SPEC OUT_DIR
set -u
daectl=$1 kind=$2 spec=$3 out=$4
hold=2
fail() { echo "FAIL: $*"; [ -f "$out/run.log" ] && { echo "--- daectl:"; cat "$out/run.log"; }; exit 1; }
command -v sqlite3 >/dev/null || { echo "the sqlite3 program is not installed (Debian: sqlite3)"; exit 1; }
rm -rf "$out"
mkdir -p "$out/dir"
db="$out/dir/$kind.sqlite"
sqlite3 "$db" "PRAGMA journal_mode=DELETE; CREATE TABLE reader_probe(x);" >/dev/null || fail "cannot create $db"
# BEGIN (deferred) + SELECT takes a SHARED lock and keeps it until COMMIT.
sqlite3 "$db" >"$out/reader.log" 2>&1 <<EOF &
BEGIN;
SELECT count(*) FROM sqlite_schema;
.shell touch '$out/locked'; sleep $hold
COMMIT;
EOF
reader=$!
for _ in $(seq 100); do [ -f "$out/locked" ] && break; sleep 0.05; done
[ -f "$out/locked" ] || fail "the reader did not take its lock"
start=$(date +%s.%N)
"$daectl" "$kind" "$spec" --out "$out/dir" --threads 2 >"$out/run.log" 2>&1
status=$?
elapsed=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
wait "$reader"
[ "$status" -eq 0 ] || fail "daectl $kind exited $status while a reader held the database for $hold s"
grep -q 'database is locked' "$out/run.log" && fail "daectl reported a locked database"
awk -v e="$elapsed" -v h="$hold" 'BEGIN { exit !(e >= 0.75 * h) }' ||
  fail "daectl $kind took $elapsed s: the reader's lock (held $hold s) was not in its way, so this test proves nothing"
[ "$(sqlite3 "$db" 'PRAGMA journal_mode')" = wal ] || fail "$db is not in WAL mode after the run"
echo "daectl $kind waited for the reader and finished in $elapsed s (lock held $hold s)"
