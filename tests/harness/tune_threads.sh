#!/usr/bin/env bash
# The same seed gives the same tuning whatever the number of threads: --threads 1 and
# --threads 2 record identical evaluation histories (every column but the wall time, compared
# exactly: the gains, objective and penalised objective as stored doubles) and write the same
# tuned.toml and validation.csv. A different tune.seed changes the history (the check can fail).
#   tune_threads.sh DAECTL DATA_DIR OUT_DIR
set -u
daectl="$1" data="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
for n in 1 2; do
  "$daectl" tune "$data/small.toml" --out "$out/threads$n" --threads "$n" --set tune.budget=10 >"$out/threads$n.log" 2>&1 ||
    fail "--threads $n: exit $?"
  grep -q ", $n threads\?$" "$out/threads$n.log" || fail "--threads $n did not say it runs on $n threads"
done
"$daectl" tune "$data/small.toml" --out "$out/seed4" --threads 2 --set tune.budget=10 --set tune.seed=4 >"$out/seed4.log" 2>&1 ||
  fail "tune.seed=4: exit $?"
history() {
  sqlite3 "$1/tune.sqlite" "SELECT evaluation, stage, quote(\"controller.epsilon\"), quote(\"controller.lambda1_per_s\"), quote(objective),
    quote(penalised_objective), status, reason, failed_plants FROM evaluations ORDER BY evaluation"
}
a=$(history "$out/threads1") b=$(history "$out/threads2") c=$(history "$out/seed4")
[ "$(echo "$a" | wc -l)" -ge 5 ] || fail "fewer than 5 evaluations: $a"
[ "$a" = "$b" ] || fail "the histories differ:"$'\n'"$a"$'\n'"---"$'\n'"$b"
[ "$a" != "$c" ] || fail "tune.seed=4 gives the history of tune.seed=3"
cmp -s "$out/threads1/tuned.toml" "$out/threads2/tuned.toml" || fail "tuned.toml differs"
cmp -s "$out/threads1/validation.csv" "$out/threads2/validation.csv" || fail "validation.csv differs"
echo "ok: $(echo "$a" | wc -l) identical evaluations"
