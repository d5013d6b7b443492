#!/usr/bin/env bash
# scripts/plot.py on the output of the three comparison programs and the tutorial (short runs):
# every figure must have a title, axis labels with units and a legend where a panel has more
# than one line (plot.py --strict), and each program must get its summary figure.
#   plot_smoke.sh OUT_DIR REPO_DIR DELTA_COMPARE PKM_COMPARE ARM_FORCE_POSITION USER_MODEL
# Exit status 77 (ctest: skipped) when no python3 with matplotlib and numpy is installed.
set -euo pipefail
out=$1 repo=$2
. "$(dirname "${BASH_SOURCE[0]}")/plot_python.sh" plot_smoke
rm -rf "$out"
mkdir -p "$out"
"$3" --duration 1.5 --torque-limit 30 --out "$out" >/dev/null
"$4" --duration 1.5 --out "$out" >/dev/null
"$5" --duration 1.5 --variants continuous,sampled --out "$out" >/dev/null
"$6" --out "$out" >/dev/null
"$python" "$repo/scripts/plot.py" --strict "$out"/*.csv --out "$out"
for program in delta_compare pkm_compare arm_force_position user_model; do
  [[ -f "$out/${program}_summary.png" ]] || { echo "plot_smoke: no ${program}_summary.png" >&2; exit 1; }
done
echo "plot_smoke: $(ls "$out"/*.png | wc -l) PNG files, every one with a title, units and legends"
