#!/usr/bin/env bash
# sweep_db_equal.sh A.sqlite B.sqlite: two sweep databases hold the same results: the same
# `sweep` row, the same columns of `variants` in the same order, and the same rows, compared
# exactly (SQL EXCEPT on the stored values: integers, doubles bit for bit, texts) in every column
# but the wall times (the names containing "wall": wall_time_s, wall_us_per_sample). Both must
# hold every variant of the sweep (an empty pair of tables would compare equal).
set -u
a="$1" b="$2"
fail() { echo "FAIL: $*"; exit 1; }
[ -s "$a" ] || fail "no database $a"
[ -s "$b" ] || fail "no database $b"
cols() {
  sqlite3 "$1" "SELECT group_concat('\"' || name || '\"', ',') FROM (SELECT name FROM pragma_table_info('variants') WHERE name NOT LIKE '%wall%' ORDER BY cid)"
}
ca=$(cols "$a") cb=$(cols "$b")
[ -n "$ca" ] || fail "$a has no table variants"
[ "$ca" = "$cb" ] || fail "the columns differ: $a: $ca; $b: $cb"
for db in "$a" "$b"; do
  counts=$(sqlite3 "$db" "SELECT (SELECT count(*) FROM variants), variants, ok + failed FROM sweep")
  IFS='|' read -r rows total recorded <<<"$counts"
  [ "$rows" -gt 0 ] && [ "$rows" = "$total" ] && [ "$recorded" = "$total" ] ||
    fail "$db: $rows rows in variants, ok + failed = $recorded, the sweep has $total variants"
done
diff=$(sqlite3 "$a" "ATTACH '$b' AS b;
  SELECT (SELECT count(*) FROM (SELECT * FROM main.sweep EXCEPT SELECT * FROM b.sweep)),
         (SELECT count(*) FROM (SELECT $ca FROM main.variants EXCEPT SELECT $ca FROM b.variants)),
         (SELECT count(*) FROM (SELECT $ca FROM b.variants EXCEPT SELECT $ca FROM main.variants))")
[ "$diff" = "0|0|0" ] || fail "the databases differ (sweep rows, rows only in $a, rows only in $b): $diff"
echo "equal: $rows variants, columns $ca"
