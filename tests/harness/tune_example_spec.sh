#!/usr/bin/env bash
# A shipped tuning spec (scenarios/tuning/*.toml) stays valid without running its tuning: it loads
# (the [sweep] and [tune] tables, every gain bound checked against the base scenario), and a
# one-evaluation trial of it (the default gains on one short training plant, one validation plant)
# writes a tuned.toml that `daectl check` accepts, with every gain of [tune.gains] a column of the
# history. Optionally a sweep spec whose [sweep] table must be the tuning's (the same plants; the
# PKM study measures its constraint limits on them): its [sweep] lines equal the tuning's, and its
# variant 0 is the tuning's training plant 0.
# A spec whose default gains are infeasible by design (the arm's: the study's point is that they
# limit-cycle) passes EXPECT_EXIT = 1: the trial then must end with "no feasible gain set" and the
# history, without a tuned.toml.
#   tune_example_spec.sh DAECTL SPEC OUT_DIR SETS [PLANTS_SWEEP_SPEC|-] [EXPECT_EXIT]
#     SETS: "key=value key=value ..." --set overrides that shorten the trial's runs
set -u
daectl="$1" spec="$2" out="$3" sets="$4" plants="${5:-}" expect="${6:-0}"
[ "$plants" = "-" ] && plants=""
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
args=(--set tune.budget=1 --set sweep.samples=1 --set tune.validation_samples=1)
for s in $sets; do args+=(--set "$s"); done
"$daectl" tune "$spec" --out "$out/t" --threads 1 "${args[@]}" >"$out/tune.log" 2>&1
rc=$?
[ $rc -eq "$expect" ] || fail "daectl tune (one evaluation): exit $rc, expected $expect"
if [ "$expect" -eq 0 ]; then
  for f in tuned.toml tune.sqlite history.csv validation.csv; do [ -s "$out/t/$f" ] || fail "no $f"; done
  "$daectl" check "$out/t/tuned.toml" >"$out/check.log" 2>&1 || fail "daectl check tuned.toml: exit $?"
else
  grep -q "no feasible gain set" "$out/tune.log" || fail "exit $rc without 'no feasible gain set'"
  for f in tune.sqlite history.csv; do [ -s "$out/t/$f" ] || fail "no $f"; done
  [ ! -e "$out/t/tuned.toml" ] || fail "a tuned.toml although no gain set is feasible"
fi
header=$(head -1 "$out/t/history.csv")
gains=$(awk '/^\[tune\.gains\]/ { on = 1; next } /^\[/ { on = 0 } on && /^"/ { split($0, a, "\""); print a[2] }' "$spec")
[ -n "$gains" ] || fail "no [tune.gains] entries found in $spec"
for g in $gains; do
  case ",$header," in *",$g,"*) ;; *) fail "history.csv has no column $g (header: $header)" ;; esac
done
[ "$(wc -l <"$out/t/history.csv")" -eq 2 ] || fail "history.csv: expected one evaluation"
echo "gains: $(echo $gains)"

if [ -n "$plants" ]; then
  sweep_lines() { awk '/^\[/ { on = ($1 == "[sweep]" || $1 == "[sweep.vary]") } on { sub(/[ \t]*#.*/, ""); if ($0 != "") print }' "$1"; }
  diff <(sweep_lines "$spec") <(sweep_lines "$plants") >"$out/sweep_diff.log" || fail "the [sweep] tables of $spec and $plants differ"
  "$daectl" sweep "$plants" --variant 0 --resolved >"$out/plants0.toml" 2>"$out/plants.log" || fail "sweep --variant 0 --resolved: exit $?"
  command -v sqlite3 >/dev/null || { echo "sqlite3 not installed: the plant comparison is skipped"; exit 0; }
  want=$(sqlite3 "$out/t/tune.sqlite" "SELECT printf('%.17g', \"plant.mismatch\") || ' ' || \"disturbance.white_noise.seed\" FROM plants WHERE \"set\" = 'training' AND plant = 0")
  got=$(awk '/^\[/ { section = $1 }
    section == "[plant]" && $1 == "mismatch" { m = $3 }
    section == "[disturbance.white_noise]" && $1 == "seed" { s = $3 }
    END { print m, s }' "$out/plants0.toml")
  # the same mismatch to the last bit but the formatting (sqlite's and the resolved file's digits), and the same seed
  awk -v w="$want" -v g="$got" 'BEGIN { split(w, a, " "); split(g, b, " "); d = a[1] - b[1]; if (d < 0) d = -d
    exit !(a[2] == b[2] && d <= 1e-15 * (a[1] < 0 ? -a[1] : a[1]) + 1e-300) }' ||
    fail "plant 0: the tuning's '$want', the sweep's '$got'"
  echo "plant 0: $got"
fi
exit 0
