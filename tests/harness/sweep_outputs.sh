#!/usr/bin/env bash
# What a sweep writes besides the database, and that a variant is an ordinary scenario:
#   - the summary: one row per metric with its worst variant's parameters;
#   - --export-csv: DIR/variants.csv, the variants table (a header and one row per variant);
#   - worst = 2 of two metrics: DIR/worst/worst.csv and each picked variant's folder with its CSV,
#     metrics.csv and resolved.toml; the picks are the largest values of the database;
#   - `daectl sweep SPEC --variant K --resolved` prints variant K's scenario, and `daectl run` of
#     it reproduces the metrics of its row exactly (%.17g text of both, wall times aside).
#   sweep_outputs.sh DAECTL SPEC OUT_DIR       (SPEC: tests/harness/data/sweeps/small.toml)
set -u
daectl="$1" spec="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
"$daectl" sweep "$spec" --out "$out/sweep" --export-csv >"$out/sweep.log" 2>&1 || fail "sweep: exit $?"
db="$out/sweep/sweep.sqlite"
total=$(sqlite3 "$db" "SELECT variants FROM sweep")
grep -Eq "^max_joint_error_rad +$total +0 .* [0-9]+: plant\.mismatch=[-0-9.e]+, disturbance\.white_noise\.seed=[0-9]+, " "$out/sweep.log" ||
  fail "no summary row of max_joint_error_rad with its worst variant"

csv="$out/sweep/variants.csv"
[ "$(wc -l <"$csv")" -eq $((total + 1)) ] || fail "variants.csv does not have $total rows"
head -1 "$csv" | grep -q '^variant,plant.mismatch,disturbance.white_noise.seed,.*,status,message,failure_time_s,wall_time_s,rms_joint_error_rad,' ||
  fail "variants.csv header: $(head -1 "$csv")"

worst="$out/sweep/worst"
[ "$(wc -l <"$worst/worst.csv")" -eq 5 ] || fail "worst.csv does not have 2 metrics x 2 rows"
for metric in max_joint_error_rad max_torque_Nm; do
  want=$(sqlite3 "$db" "SELECT group_concat(variant, ' ') FROM (SELECT variant FROM variants WHERE status = 'ok' ORDER BY $metric DESC, variant LIMIT 2)")
  got=$(awk -F, -v m="$metric" '$1 == m { printf "%s%s", sep, $3; sep = " " }' "$worst/worst.csv")
  [ "$want" = "$got" ] || fail "worst of $metric: the database says $want, worst.csv $got"
  for k in $got; do
    [ -s "$worst/variant_$k/dsc_smc.csv" ] && [ -s "$worst/variant_$k/resolved.toml" ] || fail "no CSV of worst variant $k"
  done
done

# Variant 5 alone, through `daectl run`.
k=5
"$daectl" sweep "$spec" --variant $k --resolved >"$out/variant$k.toml" 2>"$out/variant.log" || fail "--variant $k --resolved: exit $?"
mismatch=$(sqlite3 "$db" "SELECT \"plant.mismatch\" FROM variants WHERE variant = $k")
grep -q "^mismatch *= *$(printf '%s' "$mismatch" | cut -c1-8)" "$out/variant$k.toml" || fail "the resolved variant has another mismatch than $mismatch"
"$daectl" run "$out/variant$k.toml" --out "$out/run$k" >"$out/run.log" 2>&1 || fail "daectl run of variant $k: exit $?"
awk -F, -v k=$k '
  FNR == 1 { for (i = 1; i <= NF; ++i) col[FILENAME, i] = $i; n[FILENAME] = NF; next }
  FILENAME == ARGV[1] { for (i = 2; i <= NF; ++i) run[col[FILENAME, i]] = $i; next }
  $1 == k { for (i = 1; i <= NF; ++i) row[col[FILENAME, i]] = $i }
  END {
    compared = 0
    for (m in run) {
      if (m ~ /wall/) continue
      if (!(m in row)) { print "metric " m " is not a column of variants.csv"; exit 1 }
      a = run[m]; b = row[m]
      if (a == "nan") a = ""
      if (a != b) { print "variant " k ": " m " = " b " in the sweep, " a " by daectl run"; exit 1 }
      ++compared
    }
    if (compared < 10) { print "only " compared " metrics compared"; exit 1 }
    print "variant " k ": " compared " metrics equal to daectl run of its resolved scenario"
  }' "$out/run$k/metrics.csv" "$csv" || fail "daectl run of the resolved variant does not reproduce its row"
