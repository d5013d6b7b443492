#!/usr/bin/env bash
# Bounds that hold no feasible gain set (tune_data/infeasible.toml: max_torque_Nm <= 1 N m,
# which no gain set meets on the Delta, whose gravity torque alone is larger) end with exit 1 and
# a message that says so and names the constraint; every evaluation is kept (status
# 'infeasible', the violated constraint as its reason) and no tuned.toml is written.
#   tune_infeasible.sh DAECTL DATA_DIR OUT_DIR
set -u
daectl="$1" data="$2" out="$3"
fail() { echo "FAIL: $*"; for f in "$out"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
rm -rf "$out"
mkdir -p "$out"
"$daectl" tune "$data/infeasible.toml" --out "$out/t" --threads 2 >"$out/tune.log" 2>&1
rc=$?
[ "$rc" -eq 1 ] || fail "exit $rc, expected 1"
n=$(sqlite3 "$out/t/tune.sqlite" "SELECT count(*) FROM evaluations")
[ "$n" -ge 2 ] && [ "$n" -le 6 ] || fail "$n evaluations recorded, expected 2 to the budget 6"
grep -q "no feasible gain set in the bounds of \[tune.gains\] after $n evaluations" "$out/tune.log" || fail "no 'no feasible gain set' message"
grep -q ": max_torque_Nm <= 1 violated by $n of $n (the least worst case seen: [0-9.e+]*)\. The least bad: controller\.epsilon = " "$out/tune.log" || fail "the message does not name the constraint"
[ ! -e "$out/t/tuned.toml" ] || fail "tuned.toml written although nothing is feasible"
got=$(sqlite3 "$out/t/tune.sqlite" "SELECT sum(status = 'infeasible'), sum(reason LIKE 'max_torque_Nm = % > 1 on some plant'),
  min(penalised_objective) >= 1e6 AND max(penalised_objective) < 2e6 FROM evaluations")
[ "$got" = "$n|$n|1" ] || fail "evaluations (infeasible, with the reason, penalty <= penalised < 2 penalty): $got, expected $n|$n|1"
# The least bad gain set is named: the one with the least torque.
least=$(sqlite3 "$out/t/tune.sqlite" "SELECT printf('%.4g', min(\"max.max_torque_Nm\")) FROM evaluations")
grep -q "the least worst case seen: $least)" "$out/tune.log" || fail "the least torque $least is not the one named"
echo "ok: $got"
