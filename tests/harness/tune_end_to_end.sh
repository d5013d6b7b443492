#!/usr/bin/env bash
# A small real tuning end to end (tune_data/small.toml: the Delta's DSC-SMC, epsilon and
# lambda1, worst case over 2 training plants, 14 evaluations), checked from outside the tuner:
#   - exit 0, and DIR holds tuned.toml, tune.sqlite, history.csv (one row per evaluation, at most
#     the budget) and validation.csv (default and tuned rows of every metric, 3 plants each);
#   - `daectl run DIR/tuned.toml` runs as it is;
#   - each training plant (its parameters from the `plants` table) run by `daectl run` with the
#     tuned scenario and with the base scenario (the spec without its [sweep] and [tune] tables):
#     the worst rms_joint_error_rad of the tuned runs equals the recorded best objective, that of
#     the base runs the recorded first (default) evaluation, and tuned <= default.
#   tune_end_to_end.sh DAECTL DATA_DIR OUT_DIR
set -u
daectl="$1" data="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
"$daectl" tune "$data/small.toml" --out "$out/t" --threads 2 >"$out/tune.log" 2>&1 || fail "tune: exit $?"
for f in tuned.toml tune.sqlite history.csv validation.csv; do [ -s "$out/t/$f" ] || fail "no $f"; done
db="$out/t/tune.sqlite"
n=$(sqlite3 "$db" "SELECT count(*) FROM evaluations")
[ "$n" -ge 2 ] && [ "$n" -le 14 ] || fail "$n evaluations recorded, expected 2 to the budget 14"
[ "$(wc -l <"$out/t/history.csv")" -eq $((n + 1)) ] || fail "history.csv does not have $n rows"
[ "$(sqlite3 "$db" "SELECT stage FROM evaluations WHERE evaluation = 0")" = start ] || fail "evaluation 0 is not the default gains"
for g in default tuned; do
  row=$(awk -F, -v g="$g" '$1 == "rms_joint_error_rad" && $2 == g { print $3 "," $4 }' "$out/t/validation.csv")
  [ "$row" = "3,0" ] || fail "validation.csv: rms_joint_error_rad of the $g gains: n,failed = '$row', expected 3,0"
done
grep -q "^objective,tuned," "$out/t/validation.csv" || fail "validation.csv has no objective row"

"$daectl" run "$out/t/tuned.toml" --out "$out/run_tuned" >"$out/run_tuned.log" 2>&1 || fail "daectl run tuned.toml: exit $?"

sed -n '/^\[sweep\]/q;p' "$data/small.toml" >"$out/base.toml"
worst() {  # worst() SCENARIO LABEL: the largest rms_joint_error_rad over the training plants
  local scenario="$1" label="$2" w=""
  while IFS='|' read -r plant mismatch seed; do
    "$daectl" run "$scenario" --set "plant.mismatch=$mismatch" --set "disturbance.white_noise.seed=$seed" \
      --out "$out/${label}_$plant" >"$out/${label}_$plant.log" 2>&1 || fail "daectl run $label plant $plant: exit $?"
    v=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "rms_joint_error_rad") c = i } NR == 2 { print $c }' "$out/${label}_$plant/metrics.csv")
    w=$(awk -v a="$w" -v b="$v" 'BEGIN { if (a == "" || b + 0 > a + 0) print b; else print a }')
  done < <(sqlite3 "$db" "SELECT plant, printf('%.17g', \"plant.mismatch\"), \"disturbance.white_noise.seed\" FROM plants WHERE \"set\" = 'training' ORDER BY plant")
  echo "$w"
}
tuned=$(worst "$out/t/tuned.toml" tuned)
default=$(worst "$out/base.toml" default)
best=$(sqlite3 "$db" "SELECT printf('%.17g', min(objective)) FROM evaluations WHERE status = 'ok'")
first=$(sqlite3 "$db" "SELECT printf('%.17g', objective) FROM evaluations WHERE evaluation = 0")
close() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-12 * (b < 0 ? -b : b) + 1e-300) }'; }
close "$tuned" "$best" || fail "tuned.toml's worst case over the training plants is $tuned, the recorded best objective $best"
close "$default" "$first" || fail "the default gains' worst case is $default, the recorded evaluation 0 $first"
awk -v t="$tuned" -v d="$default" 'BEGIN { exit !(t + 0 <= d + 0) }' || fail "tuned $tuned > default $default"
echo "ok: $n evaluations, worst-case rms_joint_error_rad default $default, tuned $tuned (recomputed by daectl run)"
