#!/usr/bin/env bash
# scripts/plot.py --strict on sweep databases and tuning histories (docs/sweeps.md and
# docs/tuning.md, "Plots"), made by this build's daectl in a few seconds:
#   - sweeps: tests/harness/data/sweeps/small.toml (8 variants, the worst ones re-run into worst/)
#     and failing.toml (4 variants, 2 of them failed), each alone and the two on shared axes;
#     small.toml's variants.csv export alone;
#   - tunings: tests/harness/tune_data/small.toml (tune.sqlite) and plot_mixed.toml (history.csv:
#     feasible, infeasible and failed evaluations);
# every expected PNG exists and is a real picture (a PNG of at least 20 kB, 600 x 400 pixels or
# more), no other PNG is written, and plot.py's summary lines count what the databases hold.
#   plot_studies.sh OUT_DIR REPO_DIR DAECTL
# Exit status 77 (ctest: skipped) when no python3 with matplotlib and numpy is installed.
set -u
out=$1 repo=$2 daectl=$3
. "$(dirname "${BASH_SOURCE[0]}")/plot_python.sh" plot_studies
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
sweeps="$repo/tests/harness/data/sweeps" tunes="$repo/tests/harness/tune_data"

"$daectl" sweep "$sweeps/small.toml" --out "$out/small" --threads 2 --export-csv >"$out/sweep_small.log" 2>&1 ||
  fail "sweep small.toml: exit $?"
"$daectl" sweep "$sweeps/failing.toml" --out "$out/failing" --threads 2 >"$out/sweep_failing.log" 2>&1
[ $? -eq 1 ] || fail "sweep failing.toml: expected exit 1 (failed variants)"
"$daectl" tune "$tunes/small.toml" --out "$out/tune_small" --threads 2 >"$out/tune_small.log" 2>&1 || fail "tune small.toml: exit $?"
"$daectl" tune "$tunes/plot_mixed.toml" --out "$out/tune_mixed" --threads 2 >"$out/tune_mixed.log" 2>&1 ||
  fail "tune plot_mixed.toml: exit $?"

png="$out/png"
"$python" "$repo/scripts/plot.py" --strict "$out/small/sweep.sqlite" "$out/failing" "$out/tune_small/tune.sqlite" \
  "$out/tune_mixed/history.csv" --out "$png" >"$out/plot.log" 2>&1 || fail "plot.py --strict: exit $?"
"$python" "$repo/scripts/plot.py" --strict "$out/small/variants.csv" --out "$out/png_csv" >"$out/plot_csv.log" 2>&1 ||
  fail "plot.py --strict variants.csv: exit $?"

# What the databases hold, read with Python's sqlite3 (no sqlite3 program needed).
query() { "$python" -c 'import sqlite3, sys; print(sqlite3.connect(sys.argv[1]).execute(sys.argv[2]).fetchone()[0])' "$@"; }
for s in small failing; do
  n=$(query "$out/$s/sweep.sqlite" "SELECT count(*) FROM variants")
  ok=$(query "$out/$s/sweep.sqlite" "SELECT count(*) FROM variants WHERE status = 'ok'")
  grep -q "^plot.py: $s (sweep; sweep.sqlite, $n variants: $ok ok, $((n - ok)) failed) -> " "$out/plot.log" ||
    fail "plot.py does not report sweep $s as $n variants, $ok ok"
done
[ "$(query "$out/failing/sweep.sqlite" "SELECT count(*) FROM variants WHERE status = 'failed'")" -ge 1 ] ||
  fail "failing.toml recorded no failed variant: the test would not see one"
for t in tune_small tune_mixed; do
  n=$(query "$out/$t/tune.sqlite" "SELECT count(*) FROM evaluations")
  ok=$(query "$out/$t/tune.sqlite" "SELECT count(*) FROM evaluations WHERE status = 'ok'")
  grep -q "^plot.py: $t (tuning; [a-z.]*, $n evaluations, $ok feasible) -> 2 PNG" "$out/plot.log" ||
    fail "plot.py does not report tuning $t as $n evaluations, $ok feasible"
done
for status in infeasible failed; do
  [ "$(query "$out/tune_mixed/tune.sqlite" "SELECT count(*) FROM evaluations WHERE status = '$status'")" -ge 1 ] ||
    fail "plot_mixed.toml recorded no $status evaluation: the convergence plot would not show one"
done

# The expected figures: per sweep the CDFs and one scatter per varied key (the columns between
# variant and status), the worst variants' Delta figures when worst/ exists (small.toml: worst = 2).
expected=()
for s in small failing; do
  expected+=("${s}_cdf.png" "${s}_cdf_solver.png")
  for key in $("$python" -c '
import sqlite3, sys
cols = [r[1] for r in sqlite3.connect(sys.argv[1]).execute("PRAGMA table_info(variants)")]
print(" ".join(cols[cols.index("variant") + 1:cols.index("status")]))' "$out/$s/sweep.sqlite"); do
    expected+=("${s}_scatter_$(printf '%s' "$key" | sed -E 's/[^A-Za-z0-9_]+/_/g; s/^_+|_+$//g').png")
  done
done
for f in summary path tracking errors torques constraints metrics solver; do expected+=("small_worst_$f.png"); done
expected+=(small_vs_failing_cdf.png small_vs_failing_cdf_solver.png small_vs_failing_scatter_plant_mismatch.png
           small_vs_failing_scatter_controller_filter_time_constant_s.png)
for t in tune_small tune_mixed; do expected+=("${t}_convergence.png" "${t}_gains.png"); done

check_png() {  # a PNG of at least 20 kB and 600 x 400 pixels (width and height from its IHDR chunk)
  "$python" - "$1" <<'EOF' || return 1
import os, struct, sys
path = sys.argv[1]
with open(path, "rb") as f:
    head = f.read(24)
if head[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit(f"{path}: not a PNG")
w, h = struct.unpack(">II", head[16:24])
size = os.path.getsize(path)
if size < 20000 or w < 600 or h < 400:
    sys.exit(f"{path}: {w} x {h} pixels, {size} bytes: too small to be a figure")
EOF
}
for f in "${expected[@]}"; do
  [ -f "$png/$f" ] || fail "no $f (plot.py wrote: $(cd "$png" && ls | tr '\n' ' '))"
  check_png "$png/$f" || fail "$f is not a real figure"
done
extra=$(cd "$png" && ls | grep -vxF -f <(printf '%s\n' "${expected[@]}"))
[ -z "$extra" ] || fail "unexpected PNG files: $extra"
# variants.csv: the same sweep figures as its database (the worst variants from the folder beside it).
for f in small_cdf.png small_cdf_solver.png small_scatter_plant_mismatch.png small_worst_summary.png; do
  [ -f "$out/png_csv/$f" ] || fail "variants.csv: no $f"
done
echo "plot_studies: ${#expected[@]} PNG files from 2 sweeps, their comparison and 2 tunings, every one with a title, units and legends"
