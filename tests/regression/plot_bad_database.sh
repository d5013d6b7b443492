#!/usr/bin/env bash
# scripts/plot.py on inputs that are not a sweep or tuning database: each gives exit 1 (a file
# that could not be plotted, plot.py's contract) and one message that names the file and says
# what is wrong; a good input given beside a bad one is still plotted. A bad option exits 2.
#   plot_bad_database.sh OUT_DIR REPO_DIR
# Exit status 77 (ctest: skipped) when no python3 with matplotlib and numpy is installed.
set -u
out=$1 repo=$2
. "$(dirname "${BASH_SOURCE[0]}")/plot_python.sh" plot_bad_database
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
db() {  # db FILE SQL: a database made with Python's sqlite3
  "$python" -c 'import sqlite3, sys; c = sqlite3.connect(sys.argv[1]); c.executescript(sys.argv[2]); c.commit()' "$1" "$2"
}

printf 'variant,status\n1,ok\n' >"$out/text.sqlite"
db "$out/other.sqlite" "CREATE TABLE measurements (t REAL, x REAL); INSERT INTO measurements VALUES (0, 1);"
db "$out/empty.sqlite" "PRAGMA user_version = 1;"
mkdir -p "$out/no_variants"
db "$out/no_variants/sweep.sqlite" "CREATE TABLE sweep (spec TEXT, source TEXT, daectl_version TEXT, seed INTEGER,
  samples INTEGER, grid_points INTEGER, variants INTEGER, ok INTEGER, failed INTEGER);
  INSERT INTO sweep VALUES ('', 's.toml', '0.1.0', 1, 1, 1, 1, 0, 0);"
mkdir -p "$out/no_evaluations"
db "$out/no_evaluations/tune.sqlite" "CREATE TABLE tune (key TEXT, value TEXT);"
mkdir -p "$out/columns"
db "$out/columns/sweep.sqlite" "CREATE TABLE sweep (spec TEXT, source TEXT, daectl_version TEXT, seed INTEGER,
  samples INTEGER, grid_points INTEGER, variants INTEGER, ok INTEGER, failed INTEGER);
  INSERT INTO sweep VALUES ('', 's.toml', '0.1.0', 1, 1, 1, 1, 1, 0);
  CREATE TABLE variants (variant INTEGER PRIMARY KEY, x REAL, status TEXT); INSERT INTO variants VALUES (0, 1.0, 'ok');"
mkdir -p "$out/not_yet"
db "$out/not_yet/sweep.sqlite" "CREATE TABLE sweep (spec TEXT, source TEXT, daectl_version TEXT, seed INTEGER,
  samples INTEGER, grid_points INTEGER, variants INTEGER, ok INTEGER, failed INTEGER);
  INSERT INTO sweep VALUES ('', 's.toml', '0.1.0', 1, 4, 1, 4, 0, 0);
  CREATE TABLE variants (variant INTEGER PRIMARY KEY, x REAL, status TEXT, message TEXT, failure_time_s REAL, wall_time_s REAL);"
mkdir -p "$out/all_failed"
db "$out/all_failed/sweep.sqlite" "CREATE TABLE sweep (spec TEXT, source TEXT, daectl_version TEXT, seed INTEGER,
  samples INTEGER, grid_points INTEGER, variants INTEGER, ok INTEGER, failed INTEGER);
  INSERT INTO sweep VALUES ('', 's.toml', '0.1.0', 1, 2, 1, 2, 0, 2);
  CREATE TABLE variants (variant INTEGER PRIMARY KEY, x REAL, status TEXT, message TEXT, failure_time_s REAL, wall_time_s REAL);
  INSERT INTO variants VALUES (0, 1.0, 'failed', 'IDA failed at t = 0.1 s', 0.1, 0.5), (1, 2.0, 'failed', 'IDA failed', 0.2, 0.5);"
mkdir -p "$out/nothing_here"
printf 't,x_m\n0,1\n1,2\n' >"$out/good.csv"

# case  argument  the message (an extended regular expression, after "plot.py: error: <argument>: ")
cases=(
  "text|$out/text.sqlite|not an SQLite database"
  "other|$out/other.sqlite|not a sweep or tuning database \\(tables: measurements\\)"
  "empty|$out/empty.sqlite|not a sweep or tuning database \\(tables: none\\)"
  "no_variants|$out/no_variants/sweep.sqlite|a sweep database without its table\\(s\\) variants"
  "no_evaluations|$out/no_evaluations|a tuning database without its table\\(s\\) evaluations"
  "columns|$out/columns/sweep.sqlite|the variants table lacks the column\\(s\\) message, failure_time_s, wall_time_s"
  "not_yet|$out/not_yet/sweep.sqlite|the sweep has no variant recorded yet"
  "all_failed|$out/all_failed/sweep.sqlite|every one of the 2 recorded variants failed: no metric to plot \\(variant 0: IDA failed at t = 0.1 s"
  "folder|$out/nothing_here|a folder without sweep.sqlite or tune.sqlite"
  "missing|$out/missing.sqlite|cannot read file: No such file or directory"
)
for c in "${cases[@]}"; do
  IFS='|' read -r name arg expect <<<"$c"
  "$python" "$repo/scripts/plot.py" --strict "$arg" --out "$out/png_$name" >"$out/$name.out" 2>"$out/$name.err"
  status=$?
  [ $status -eq 1 ] || fail "$name: exit $status, expected 1; stderr: $(cat "$out/$name.err")"
  grep -Eq "^plot.py: error: $(printf '%s' "$arg" | sed 's/[][\.*^$+?(){}|]/\\&/g'): $expect" "$out/$name.err" ||
    fail "$name: stderr does not name the file with '$expect': $(cat "$out/$name.err")"
  [ "$(grep -c '^plot.py: error: ' "$out/$name.err")" -eq 1 ] || fail "$name: more than one error: $(cat "$out/$name.err")"
  ! grep -q Traceback "$out/$name.err" || fail "$name: a Python traceback: $(cat "$out/$name.err")"
  [ -z "$(ls "$out/png_$name" 2>/dev/null)" ] || fail "$name: PNG files written for a bad input"
done

# A bad file beside a good one: the good one is plotted, the status is still 1.
"$python" "$repo/scripts/plot.py" "$out/good.csv" "$out/other.sqlite" --out "$out/png_mixed" >"$out/mixed.out" 2>"$out/mixed.err"
[ $? -eq 1 ] || fail "a good and a bad file: expected exit 1"
[ -f "$out/png_mixed/good_summary.png" ] || fail "a good and a bad file: the good one was not plotted"
grep -q "1 of 2 file(s) could not be plotted" "$out/mixed.err" || fail "a good and a bad file: $(cat "$out/mixed.err")"

# A bad option: exit 2 (argparse), nothing read.
"$python" "$repo/scripts/plot.py" --no-such-option "$out/good.csv" >/dev/null 2>"$out/option.err"
[ $? -eq 2 ] || fail "a bad option: expected exit 2"
echo "plot_bad_database: ${#cases[@]} bad inputs refused with exit 1 and the file named; a bad option exits 2"
