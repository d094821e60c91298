#!/bin/sh
# Command-line behaviour of `kanesim check` and `kanesim run` (CONTRACT.md):
#   test_cli.sh KANESIM SCENE_DIR WORKDIR CASE
set -u
cli=$1; scenes=$2; work=$3; case=$4
mkdir -p "$work" && cd "$work" || exit 2
fail() { echo "FAIL: $*" >&2; exit 1; }

# Write a copy of the rhombic linkage with the joint coordinates set (python-free: sed on known lines).
rhombic_with() { # $1 = q0 of pins 1,3,4   $2 = q0 of pin 2   $3 = q0 of pin 3   $4 = output
  sed -e "s/\"q0\": *0.3490658503988659/\"q0\": $1/; s/\"q0\": *-0.3490658503988659/\"q0\": $2/" \
      "$scenes/rhombic_linkage.json" > "$4.tmp"
  # pin3 is the third joint: replace its q0 (third occurrence of the pin-1 value)
  awk -v q3="$3" '/"q0"/ { n++; if (n == 3) sub(/"q0": *[-0-9.eE+]+/, "\"q0\": " q3) } { print }' "$4.tmp" > "$4"
  rm -f "$4.tmp"
}

case $case in
check_rhombic)
  # the exact keys of issue #2 for the paper's linkage of 3-D revolute joints
  "$cli" check "$scenes/rhombic_linkage.json" > out.txt || fail "check exited $?"
  for line in bodies=3 joints=4 coordinates=18 constraints=20 redundant=3 dof=1 loop_blocks=1; do
    grep -qx "$line" out.txt || fail "check: no line '$line'"
  done
  [ "$(grep -c '^redundant_row=pin[1-4]\.\(fx\|fy\|fz\|mx\|my\|mz\)$' out.txt)" = 3 ] || fail "check: not 3 redundant_row lines"
  ;;
run_default)
  # no arguments: the embedded rhombic linkage, Table 1 beside eq. (83)
  "$cli" run > out.txt 2> err.txt || fail "run exited $?: $(cat err.txt)"
  [ "$(grep -c '^ *0\.[1-9]0 \|^ *1\.00 ' out.txt)" = 10 ] || fail "run: not ten rows t = 0.1 .. 1.0"
  grep -q ' 1\.00 *0\.0359' out.txt || fail "run: theta(1.0) is not 0.0359..."
  # the paper's columns only at the paper's times (t = 0.1 .. 1.0): none at 0.25, none after 1.0
  "$cli" run --t-end 0.25 > short.txt 2> err.txt || fail "run --t-end 0.25 exited $?: $(cat err.txt)"
  [ "$(awk '$1 == "0.20" { print NF } $1 == "0.25" { print NF }' short.txt | tr '\n' ' ')" = "10 7 " ] \
    || fail "run --t-end 0.25: $(cat short.txt)"
  "$cli" run --t-end 1.5 > long.txt 2> err.txt || fail "run --t-end 1.5 exited $?: $(cat err.txt)"
  [ "$(awk '$1 ~ /^[01]\.[0-9]0$/ { print NF }' long.txt | sort | uniq -c | tr -s ' \n' ' ')" = " 10 10 5 7 " ] \
    || fail "run --t-end 1.5: $(cat long.txt)"
  ;;
run_csv)
  "$cli" run "$scenes/rhombic_linkage.json" -o out.csv --reactions --stats 2> err.txt || fail "run exited $?"
  head -1 out.csv | grep -q '^t,pin1.q,pin1.u,pin1.a,pin2.q,pin2.u,pin2.a,pin3.q,pin3.u,pin3.a,pin4.q,pin4.u,pin4.a,rod1.x,rod1.y,rod1.z,rod2.x,rod2.y,rod2.z,rod3.x,rod3.y,rod3.z,pin1.Fx,pin1.Fy,pin1.Fz,pin1.Mx,pin1.My,pin1.Mz,' \
    || fail "header: $(head -1 out.csv)"
  [ "$(wc -l < out.csv)" = 102 ] || fail "expected header + 101 rows, got $(wc -l < out.csv)"
  sed -n 2p out.csv | grep -q '^0,' || fail "first row is not t = 0"
  tail -1 out.csv | grep -q '^1,' || fail "last row is not t = 1"
  awk -F, 'NR > 1 && NF != 46 { exit 1 }' out.csv || fail "a row without 46 columns"
  for k in steps res_evals jac_evals wall_s max_position_violation max_velocity_violation; do
    grep -q "^stat\.$k=" err.txt || fail "no stat.$k"
  done
  # a t_end that is not a multiple of dt_out still ends with a row at t_end
  "$cli" run "$scenes/rhombic_linkage.json" -o odd.csv --t-end 0.25 --dt-out 0.1 || fail "odd t_end"
  [ "$(cut -d, -f1 odd.csv | tr '\n' ' ')" = "t 0 0.10000000000000001 0.20000000000000001 0.25 " ] \
    || fail "times: $(cut -d, -f1 odd.csv | tr '\n' ' ')"
  ;;
inconsistent_start)
  # pin3 given 0.5 rad where the loop needs 0.349: assembled, adjustment reported
  rhombic_with 0.3490658503988659 -0.3490658503988659 0.5 bad.json
  "$cli" run bad.json -o out.csv 2> err.txt || fail "run exited $?"
  grep -q "largest q change 0.15.* rad at joint 'pin3' (pin3.q), u kept" err.txt || fail "no adjustment report: $(cat err.txt)"
  sed -n 2p out.csv | cut -d, -f8 | grep -q '^0.34906585' || fail "pin3 not assembled to 0.349: $(sed -n 2p out.csv)"
  # check says the same as key=value lines: 0.5 - 0.3490658503988659 rad at pin3.q, no rate moved
  "$cli" check bad.json > check.txt 2> /dev/null || fail "check exited $?"
  grep -qx "assembly_q=0.150934" check.txt && grep -qx "assembly_q_unit=rad" check.txt &&
    grep -qx "assembly_q_at=pin3.q" check.txt || fail "check's assembly lines: $(grep assembly check.txt)"
  ! grep -q "assembly_u" check.txt || fail "check reports a rate change: $(grep assembly_u check.txt)"
  ;;
failure_keeps_rows)
  # Started at 100 degrees the linkage falls through the all-horizontal
  # configuration, where its loop loses rank. The rank monitor carries it
  # through up to rtol 1e-10 (since 22439da; it failed at 1e-10 before); at
  # rtol 1e-11 the maximal path in 3-D still fails there (issue #5; the joint
  # path runs it since its closure rank monitor). The failure must name the
  # time and a joint or body, and every row before it must be in the file,
  # complete.
  rhombic_with 1.7453292519943295 -1.7453292519943295 1.7453292519943295 r100.json
  if "$cli" run r100.json -o out.csv --formulation maximal --no-planar --rtol 1e-11 --atol 1e-13 2> err.txt; then
    echo "note: the run succeeded; failure reporting is not exercised by this scene any more" >&2
    [ "$(wc -l < out.csv)" = 102 ] || fail "succeeded without all rows"
    exit 0
  fi
  grep -q "^error: r100.json: integration failed at t = [0-9.]*\( (planar mode)\)\?: IDA_[A-Z_]* (.*); most involved: \(joint 'pin[1-4]'\|body 'rod[1-3]'\|loop closure 'pin[1-4]'\)" err.txt \
    || fail "error line: $(cat err.txt)"
  [ "$(wc -l < err.txt)" = 1 ] || fail "not one error line: $(cat err.txt)"
  t_fail=$(sed 's/.*failed at t = \([0-9.]*\).*/\1/' err.txt)
  n=$(wc -l < out.csv)
  [ "$n" -gt 2 ] || fail "no rows before the failure"
  awk -F, -v tf="$t_fail" 'NR > 1 && (NF != 13 + 9 || $1 > tf) { exit 1 }' out.csv || fail "partial or late row"
  [ "$(tail -c 1 out.csv | od -An -c | tr -d ' ')" = '\n' ] || fail "no newline at the end"
  # every row before the failure is there: the last one is the last output time (dt_out 0.01) before it
  tail -1 out.csv | awk -F, -v tf="$t_fail" '{ exit !($1 < tf && tf <= $1 + 0.01 + 1e-9) }' \
    || fail "last row at t = $(tail -1 out.csv | cut -d, -f1), failure at $t_fail"
  ;;
interrupt)
  # SIGINT / SIGTERM part-way: exit status 128 + signal (130 / 143), one error line
  # with the time and the rows written, every row complete, a newline at the end
  "$cli" gen chain --n 20 > chain.json
  for sig in INT:2 TERM:15; do
    num=${sig#*:}; sig=${sig%:*}
    rm -f out.csv
    "$cli" run chain.json --t-end 1000 --dt-out 0.001 -o out.csv --force 2> err.txt & # (2.4 GB: --force)
    pid=$!
    # a running run (the handlers are set before the first row): some rows on disk
    i=0
    while [ "$(cat out.csv 2> /dev/null | wc -l)" -lt 50 ]; do
      i=$((i + 1)); [ $i -lt 300 ] || { kill -KILL $pid; fail "SIG$sig: no rows after 30 s"; }
      sleep 0.1
    done
    kill -$sig $pid
    wait $pid; rc=$?
    [ $rc = $((128 + num)) ] || fail "exit status $rc after SIG$sig, not $((128 + num))"
    [ "$(wc -l < err.txt)" = 1 ] && grep -q "^error: interrupted by signal $num at t = [0-9.]*; [0-9]* rows written$" err.txt \
      || fail "SIG$sig: not one interruption line: $(cat err.txt)"
    rows=$(sed 's/.*; \([0-9]*\) rows written/\1/' err.txt)
    [ "$(wc -l < out.csv)" = $((rows + 1)) ] || fail "SIG$sig: $rows rows written, $(wc -l < out.csv) lines on disk"
    [ "$(tail -c 1 out.csv | od -An -c | tr -d ' ')" = '\n' ] || fail "SIG$sig: no newline at the end"
    awk -F, 'NR > 1 && NF != 1 + 60 + 60 { exit 1 }' out.csv || fail "SIG$sig: a partial row"
  done
  ;;
formulation)
  # auto takes the joint path on a tree, the reduced one on loops on a tree of
  # small elimination width (with the reason), whatever their number on planar
  # scenes; joint declines nothing here but a ladder too large for its dense
  # closure Jacobian, at once with one error line; both paths give the same
  # chain and the same rhombic linkage
  "$cli" gen chain --n 3 > chain3.json
  "$cli" check chain3.json | grep -qx 'formulation=joint' || fail "check: auto does not pick joint for a chain"
  "$cli" check "$scenes/rhombic_linkage.json" > rh.txt
  grep -qx 'formulation=reduced' rh.txt || fail "check: rhombic not reduced: $(cat rh.txt)"
  grep -q '^formulation_reason=2 loop-closure rows eliminated' rh.txt || fail "check: rhombic reason: $(cat rh.txt)"
  "$cli" gen ladder --n 30 > ladder30.json
  "$cli" check ladder30.json > lad.txt
  grep -qx 'formulation=reduced' lad.txt && grep -q '^formulation_reason=60 loop-closure rows eliminated' lad.txt \
    || fail "check: ladder 30 not reduced: $(cat lad.txt)"
  "$cli" gen ladder --n 600 > ladder600.json
  "$cli" run ladder600.json --formulation joint -o x.csv 2> err.txt && fail "joint accepted a 1200-row closure"
  [ "$(wc -l < err.txt)" = 1 ] && grep -q "^error: .*--formulation joint declines this scene: 1200 loop-closure rows" err.txt \
    || fail "joint on ladder 600: $(cat err.txt)"
  "$cli" run "$scenes/rhombic_linkage.json" --formulation joint -o rj.csv --stats 2> rjs.txt || fail "joint rhombic"
  "$cli" run "$scenes/rhombic_linkage.json" --formulation maximal -o rm.csv || fail "maximal rhombic"
  grep -qx 'stat.formulation=joint' rjs.txt || fail "rhombic stat.formulation"
  # same θ (pin1.q) within 1e-4 rad at the default tolerances (each path's own error there is ~2e-6)
  paste -d, rj.csv rm.csv | awk -F, 'NR > 1 { d = $2 - $(2 + NF / 2); if (d < 0) d = -d; if (d > 1e-4) exit 1 }' \
    || fail "joint and maximal differ on the rhombic linkage"
  "$cli" run chain3.json --formulation joint -o j.csv --stats 2> js.txt || fail "joint run"
  "$cli" run chain3.json --formulation maximal -o m.csv --stats 2> ms.txt || fail "maximal run"
  grep -qx 'stat.formulation=joint' js.txt && grep -qx 'stat.formulation=maximal' ms.txt || fail "stat.formulation"
  # same trajectories: the tip rod's mass centre within 1e-4 m at the default tolerances
  paste -d, j.csv m.csv | awk -F, -v n=$(head -1 j.csv | tr ',' '\n' | grep -n '^rod3.y$' | cut -d: -f1) \
    'NR > 1 { d = $n - $(n + NF / 2); if (d < 0) d = -d; if (d > 1e-4) exit 1 }' || fail "joint and maximal differ"
  # every KLU ordering gives the same maximal-path trajectory (to 1e-6 m: only round-off differs)
  for o in auto metis amd colamd natural; do
    "$cli" run chain3.json --formulation maximal --ordering $o -o o_$o.csv || fail "ordering $o"
    paste -d, o_$o.csv m.csv | awk -F, -v n=$(head -1 m.csv | tr ',' '\n' | grep -n '^rod3.y$' | cut -d: -f1) \
      'NR > 1 { d = $n - $(n + NF / 2); if (d < 0) d = -d; if (d > 1e-6) exit 1 }' || fail "ordering $o differs"
  done
  "$cli" run chain3.json --ordering foo 2> err.txt && fail "bad ordering accepted"
  grep -q '^error: run: --ordering must be' err.txt || fail "bad ordering: $(cat err.txt)"
  "$cli" run chain3.json --formulation foo 2> err.txt && fail "bad formulation accepted"
  grep -q '^error: run: --formulation must be' err.txt || fail "bad formulation: $(cat err.txt)"
  ;;
bad_input)
  printf '{"bodies": [\n  {"name": "a", "mass": 1,}\n]}\n' > malformed.json
  "$cli" check malformed.json 2> err.txt && fail "malformed accepted"
  grep -q '^error: malformed.json:2:[0-9]*: malformed JSON' err.txt || fail "malformed: $(cat err.txt)"
  [ "$(wc -l < err.txt)" = 1 ] || fail "more than one line"
  sed 's/"parent": "ground", "child": "rod1"/"parent": "ground", "child": "rodX"/' "$scenes/rhombic_linkage.json" > unknown.json
  "$cli" run unknown.json 2> err.txt && fail "unknown body accepted"
  grep -q "^error: unknown.json:10:71: joints\[0\]\.child: .*rodX" err.txt || fail "unknown: $(cat err.txt)"
  # a loop that cannot close (ground pin 5 m away): one error line naming a joint
  sed 's/"position": \[0.5, 0, 0\], "rotation"/"position": [5.0, 0, 0], "rotation"/' "$scenes/rhombic_linkage.json" > far.json
  grep -q '5.0, 0, 0' far.json || fail "far.json not made"
  "$cli" check far.json 2> err.txt && fail "an impossible loop accepted"
  [ "$(wc -l < err.txt)" = 1 ] && grep -q "^error: far.json: joints\[[0-9]\] (pin[1-4]): cannot assemble the loop closures" err.txt \
    || fail "impossible loop: $(cat err.txt)"
  "$cli" run "$scenes/rhombic_linkage.json" --rtol abc 2> err.txt && fail "bad --rtol accepted"
  grep -q '^error: run: --rtol' err.txt || fail "rtol: $(cat err.txt)"
  "$cli" run nonexistent.json 2> err.txt && fail "missing file accepted"
  grep -q '^error: ' err.txt || fail "missing file: $(cat err.txt)"
  "$cli" frobnicate 2> err.txt && fail "unknown command accepted"
  grep -q '^error: unknown command' err.txt || fail "unknown command"
  "$cli" --help > /dev/null || fail "--help"
  "$cli" --version | grep -q '^kanesim [0-9]' || fail "--version"
  ;;
out_of_memory)
  # A Newton-matrix factorisation that cannot get its memory ends the run at once
  # with one error line that says so (klu_solver.c), not as IDA_CONV_FAIL after 80
  # smaller steps (gen fourbars --n 100000 in 3-D before 902abfd). Forced here: KLU's
  # first L+U block of 1e7 x nnz(A) (KS_KLU_INITMEM, capped by KLU at n^2/2 entries,
  # ~800 MB for 7200 unknowns) under a 600 MB address-space limit; the same run with
  # the default block runs under the same limit. On KLU's 64-bit path
  # (KS_KLU_INT32_LIMIT=1): the 32-bit one took a 120 MB peak with the same setting
  # (its first block does not reach the n^2/2 cap) and ran.
  "$cli" gen chain --n 300 > c300.json
  if ! ( ulimit -v 600000 && "$cli" run c300.json --formulation maximal --no-planar --t-end 0.1 -o ok.csv 2> ok.txt ); then
    # AddressSanitizer reserves terabytes of address space for its shadow memory
    if grep -q AddressSanitizer ok.txt; then echo "out_of_memory: skipped (AddressSanitizer build)"; exit 77; fi
    fail "the default run failed under the limit: $(cat ok.txt)"
  fi
  if ( ulimit -v 600000 && KS_KLU_INT32_LIMIT=1 KS_KLU_INITMEM=1e7 "$cli" run c300.json --formulation maximal --no-planar --t-end 0.1 \
         -o out.csv 2> err.txt ); then fail "ran with a 1e7 x nnz(A) block under 600 MB"; fi
  [ "$(grep -c '^error:' err.txt)" = 1 ] || fail "error lines: $(cat err.txt)"
  grep -q '^error: c300.json: integration failed at t = 0: out of memory factoring the Newton matrix (7200 unknowns, [0-9]* entries)$' err.txt \
    || fail "error line: $(cat err.txt)"
  [ "$(wc -l < out.csv)" = 1 ] || [ "$(wc -l < out.csv)" = 2 ] || fail "rows: $(wc -l < out.csv)"
  ;;
*) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "$case: ok"
