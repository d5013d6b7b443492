#!/usr/bin/env bash
# SIGINT or SIGTERM stop a tuning in the middle: exit 130 / 143, the message says how many
# evaluations were done, tune.sqlite and history.csv hold exactly those (at least one, fewer
# than the budget), no tuned.toml is written and the plants' temporary folders are gone.
#   tune_interrupt.sh DAECTL DATA_DIR OUT_DIR
set -u
daectl="$1" data="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
for sig in INT TERM; do
  d="$out/$sig"
  "$daectl" tune "$data/small.toml" --out "$d" --threads 2 --set duration_s=3 --set tune.budget=500 >"$out/$sig.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 100); do  # until the first evaluation is recorded (at most 10 s)
    [ "$(sqlite3 "$d/tune.sqlite" "SELECT count(*) FROM evaluations" 2>/dev/null || echo 0)" -ge 1 ] && break
    sleep 0.1
  done
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  want=$([ "$sig" = INT ] && echo 130 || echo 143)
  [ "$rc" -eq "$want" ] || fail "SIG$sig: exit $rc, expected $want"
  n=$(sqlite3 "$d/tune.sqlite" "SELECT count(*) FROM evaluations")
  [ "$n" -ge 1 ] && [ "$n" -lt 500 ] || fail "SIG$sig: $n evaluations recorded"
  grep -q "interrupted by SIG$sig after $n evaluations" "$out/$sig.log" || fail "SIG$sig: the message does not say $n evaluations"
  [ "$(wc -l <"$d/history.csv")" -eq $((n + 1)) ] || fail "SIG$sig: history.csv does not have $n rows"
  [ ! -e "$d/tuned.toml" ] || fail "SIG$sig: tuned.toml written"
  [ ! -e "$d/tmp" ] || fail "SIG$sig: the temporary folder is left"
done
echo "ok"
