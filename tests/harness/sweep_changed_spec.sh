#!/usr/bin/env bash
# The database remembers its spec: running the same command again finds every variant recorded
# and runs none; another spec (another --set of the base or of sweep.samples, another sweep seed)
# on the same folder is refused (exit 2) naming both, and the database is left as it was.
#   sweep_changed_spec.sh DAECTL SPEC OUT_DIR
set -u
daectl="$1" spec="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out".*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out" "$out".*.log
mkdir -p "$(dirname "$out")"
"$daectl" sweep "$spec" --out "$out" >"$out.first.log" 2>&1 || fail "first sweep: exit $?"
total=$(sqlite3 "$out/sweep.sqlite" "SELECT variants FROM sweep")
"$daectl" sweep "$spec" --out "$out" >"$out.again.log" 2>&1 || fail "the same sweep again: exit $?"
grep -q "$total already in .*; running 0 on" "$out.again.log" || fail "the same sweep again ran variants"

"$daectl" sweep "$spec" --out "$out" --set duration_s=0.2 >"$out.set.log" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "another --set: exit $rc, expected 2"
grep -q "holds the sweep of another spec: it was made from '$spec', and '$spec' (with this command's --set) differs from it at line [0-9]* of the resolved spec: stored \`duration_s *= 0.3.*\`, now \`duration_s *= 0.2" "$out.set.log" ||
  fail "the refusal does not name the spec and the differing line"

# --set of the [sweep] table is part of the spec too.
"$daectl" sweep "$spec" --out "$out" --set sweep.samples=2 >"$out.samples.log" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "--set sweep.samples=2: exit $rc, expected 2"
grep -q "stored \`samples = 4\`, now \`samples = 2\`" "$out.samples.log" || fail "the refusal does not name the samples"

other="$out.other_seed.toml"
sed 's/^seed *= *7$/seed = 8/' "$spec" >"$other"
cmp -s "$spec" "$other" && fail "could not change the seed of $spec"
"$daectl" sweep "$other" --out "$out" >"$out.seed.log" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "another seed: exit $rc, expected 2"
grep -q "it was made from '$spec', and '$other' differs from it at line [0-9]* of the resolved spec: stored \`seed *= 7\`, now \`seed *= 8\`" "$out.seed.log" ||
  fail "the refusal does not name both files and the seeds"
grep -q "nothing was run" "$out.seed.log" || fail "no 'nothing was run'"
[ "$(sqlite3 "$out/sweep.sqlite" "SELECT count(*) FROM variants")" = "$total" ] || fail "the database changed"
echo "the same spec resumed with nothing to do; two other specs refused"
