#!/usr/bin/env bash
# A shipped sweep spec stays valid: it loads (every bound checked against its scenario), and its
# first and last variants resolve to scenarios with the varied keys inside their ranges.
#   sweep_example_spec.sh DAECTL SPEC OUT_DIR     (SPEC: scenarios/sweeps/delta_*_mass_mismatch.toml)
set -u
daectl="$1" spec="$2" out="$3"
fail() { echo "FAIL: $*"; cat "$out.err" 2>/dev/null; exit 1; }
mkdir -p "$(dirname "$out")"
for k in 0 63; do
  "$daectl" sweep "$spec" --variant $k --resolved >"$out.$k.toml" 2>"$out.err" || fail "--variant $k --resolved: exit $?"
  awk '
    /^\[/ { section = $1 }
    section == "[plant]" && $1 == "mismatch" { m = $3 + 0; found_m = 1 }
    section == "[disturbance.white_noise]" && $1 == "seed" { s = $3 + 0; found_s = 1 }
    END {
      if (!found_m || !found_s) { print "no plant.mismatch or disturbance.white_noise.seed"; exit 1 }
      if (m < -0.2 || m > 0.2 || s < 1 || s > 4294967295) { print "out of range: mismatch " m ", seed " s; exit 1 }
      print "mismatch " m ", seed " s
    }' "$out.$k.toml" || fail "variant $k"
done
"$daectl" sweep "$spec" --variant 64 --resolved >/dev/null 2>"$out.err"
[ $? -eq 2 ] || fail "--variant 64 of a 64-variant sweep is not refused"
