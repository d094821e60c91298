#!/bin/sh
# kanesim run --integrator (issue 16): erk and bdf run and say so in --stats,
# auto picks erk on a tree and bdf on loops, bad values and erk off the joint
# path fail with one error line, check prints integrator= and integrator_reason=.
#   test_erk_cli.sh KANESIM SCENE_DIR
set -u
K=$1; S=$2
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
"$K" gen chain --n 10 > "$T/chain.json"
for i in erk bdf; do
  "$K" run "$T/chain.json" --integrator $i --stats -o "$T/$i.csv" 2> "$T/$i.err" || bad "--integrator $i failed: $(cat "$T/$i.err")"
  grep -qx "stat.integrator=$i" "$T/$i.err" || bad "--integrator $i: no stat.integrator=$i"
done
"$K" run "$T/chain.json" --stats -o "$T/auto.csv" 2> "$T/auto.err"
grep -qx "stat.integrator=bdf" "$T/auto.err" || bad "auto on gen chain 10 did not run bdf"
cmp -s "$T/auto.csv" "$T/bdf.csv" || bad "auto and bdf CSVs differ on gen chain 10"
"$K" run "$S/rhombic_linkage.json" --stats -o "$T/rh.csv" 2> "$T/rh.err"
grep -qx "stat.integrator=bdf" "$T/rh.err" || bad "auto on the rhombic linkage did not run bdf"
# the two CSVs agree to the tolerances (t, first coordinate at the last row)
a=$(tail -1 "$T/erk.csv" | cut -d, -f2); b=$(tail -1 "$T/bdf.csv" | cut -d, -f2)
awk -v a="$a" -v b="$b" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d < 1e-4) }' || bad "erk $a against bdf $b"
if "$K" run "$T/chain.json" --integrator rk4 -o /dev/null 2> "$T/e1"; then bad "--integrator rk4 accepted"; fi
grep -q "integrator must be bdf, erk or auto" "$T/e1" || bad "bad value: $(cat "$T/e1")"
if "$K" run "$T/chain.json" --integrator erk --formulation maximal -o /dev/null 2> "$T/e2"; then bad "erk on maximal accepted"; fi
grep -q "erk runs on the joint-coordinate path only" "$T/e2" || bad "erk on maximal: $(cat "$T/e2")"
[ "$(wc -l < "$T/e2")" = 1 ] || bad "erk on maximal: more than one line"
"$K" check "$T/chain.json" > "$T/c1"
grep -qx "integrator=bdf" "$T/c1" || bad "check chain: $(grep integrator "$T/c1")"
grep -q "^integrator_reason=not stiff" "$T/c1" || bad "check chain reason: $(grep integrator_reason "$T/c1")"
grep -q "^formulation_reason=" "$T/c1" || bad "check lost formulation_reason"
"$K" check "$S/iftomm_flyball_governor.json" > "$T/c2"
grep -qx "integrator=bdf" "$T/c2" || bad "check flyball: $(grep integrator "$T/c2")"
grep -q "^integrator_reason=stiff" "$T/c2" || bad "check flyball reason: $(grep integrator_reason "$T/c2")"
# a singular configuration of the loops on the explicit path: one warning line (gen fourbars: the cranks
# pass the flat position at t = 0.71); none on BDF nor on the four-bar, which never nears one
"$K" run gen:fourbars:n=2 --integrator erk --t-end 1 --stats -o /dev/null 2> "$T/s1" || bad "fourbars erk failed: $(cat "$T/s1")"
[ "$(grep -c '^warning: <gen fourbars>: the explicit integrator passed a singular configuration' "$T/s1")" = 1 ] ||
  bad "fourbars erk: no singular-passage warning: $(cat "$T/s1")"
n=$(sed -n 's/^stat.singular_projections=//p' "$T/s1"); [ "${n:-0}" -gt 0 ] || bad "fourbars erk: stat.singular_projections=$n"
"$K" run gen:fourbars:n=2 --integrator bdf --t-end 1 -o /dev/null 2> "$T/s2"
[ ! -s "$T/s2" ] || bad "fourbars bdf: $(cat "$T/s2")"
"$K" run "$S/four_bar.json" --integrator erk --stats -o /dev/null 2> "$T/s3"
! grep -q "singular configuration" "$T/s3" || bad "four_bar erk warned: $(cat "$T/s3")"
grep -qx "stat.singular_projections=0" "$T/s3" || bad "four_bar erk: $(grep singular "$T/s3")"
[ $fail = 0 ] && echo "erk cli: ok"
exit $fail
