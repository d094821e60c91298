#!/bin/sh
# kanesim sweep (issue 19 item 3) on this machine, through GNU parallel:
#   parallel  8 cases (tests/sweep/chain8.json) run and collected; the table's rows
#             against known answers (the chain length as check.bodies, more steps at
#             the tighter tolerance, the 1-rod chain's pin1.q against the pendulum's
#             ODE by RK4), the joblog, --resume skipping finished cases
#   failure   failed cases are rows with their error and a non-zero exit (fail4.json);
#             the scene paths' known answers (gravity 0: the pendulum stays at q0)
#   samples   random samples: reproducible, inside their ranges, on every grid point
#   slurm     the 8 cases of chain8.json as a SLURM job array on a one-node cluster this test
#             starts (tests/sweep/slurm_cluster.sh) and stops at its end, also on failure;
#             collected to the same known answers; --slurm --resume: an array of the rest
#   examples  bench/sweeps/'s example specs: listed, the four-bar study run and collected
#   errors    spec errors: one 'error:' line naming the file and the JSON path (line:column
#             for malformed JSON), exit 1; the help
#   test_sweep.sh KANESIM SPEC_DIR WORKDIR CASE
set -u
cli=$1; specs=$2; work=$3; case=$4
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 2
fail() { echo "FAIL: $*" >&2; exit 1; }

# Run the CLI; stdout in out.txt, stderr in err.txt, the status in $rc.
k() { "$cli" "$@" > out.txt 2> err.txt; rc=$?; }

# field FILE ROW NAME: the value of column NAME in data row ROW (0 = the first) of the CSV FILE
# (RFC 4180 quoting undone); "NO COLUMN" when the header has no NAME.
field() {
  awk -v row="$2" -v name="$3" '
    function split_csv(line, f,   n, i, c, q, v) {
      n = 0; v = ""; q = 0
      for (i = 1; i <= length(line); i++) {
        c = substr(line, i, 1)
        if (q) { if (c == "\"") { if (substr(line, i + 1, 1) == "\"") { v = v c; i++ } else q = 0 } else v = v c }
        else if (c == "\"") q = 1
        else if (c == ",") { f[++n] = v; v = "" }
        else v = v c
      }
      f[++n] = v
      return n
    }
    NR == 1 { n = split_csv($0, h); for (i = 1; i <= n; i++) if (h[i] == name) c = i; if (!c) { print "NO COLUMN"; exit } }
    NR == row + 2 { split_csv($0, f); print f[c]; exit }' "$1"
}

# The last k exited 1 with exactly one stderr line equal to $1.
one_error() {
  [ "$rc" = 1 ] || fail "$2: exit status $rc, not 1 ($(cat err.txt))"
  [ "$(wc -l < err.txt)" = 1 ] || fail "$2: not one line on stderr: $(cat err.txt)"
  [ "$(cat err.txt)" = "$1" ] || fail "$2: the line is '$(cat err.txt)', not '$1'"
}

# The modification times of every result.json of dir $1, one a line.
stamps() { for f in "$1"/cases/*/result.json; do stat -c '%n %y' "$f"; done; }

# check_chain8 TABLE: the known answers of chain8.json's 8 cases (also the SLURM test's).
check_chain8() {
  t=$1
  [ "$(wc -l < "$t")" = 9 ] || fail "$t: $(wc -l < "$t") lines, not a header and 8 rows"
  i=0
  for n in 1 2 3 4; do
    for tol in 0.001 1e-08; do
      r=$i
      [ "$(field "$t" $r case)" = $r ] || fail "row $r: case $(field "$t" $r case)"
      [ "$(field "$t" $r status)" = ok ] || fail "row $r: status $(field "$t" $r status): $(field "$t" $r error)"
      [ "$(field "$t" $r base.n)" = $n ] || fail "row $r: base.n $(field "$t" $r base.n), not $n"
      [ "$(field "$t" $r --rtol)" = $tol ] || fail "row $r: --rtol $(field "$t" $r --rtol), not $tol"
      [ "$(field "$t" $r check.bodies)" = $n ] || fail "row $r: check.bodies $(field "$t" $r check.bodies), not $n"
      [ "$(field "$t" $r stat.t_end)" = 0.2 ] || [ "$(field "$t" $r stat.t_end)" = 0.20000000000000001 ] ||
        fail "row $r: stat.t_end $(field "$t" $r stat.t_end)"
      awk -v s="$(field "$t" $r step_s)" -v m="$(field "$t" $r max_rss_mb)" -v e="$(field "$t" $r elapsed_s)" \
        'BEGIN { exit !(s > 0 && s < 0.01 && m > 1 && m < 500 && e > 0 && e < 30) }' ||
        fail "row $r: step_s $(field "$t" $r step_s), max_rss_mb $(field "$t" $r max_rss_mb), elapsed_s $(field "$t" $r elapsed_s)"
      i=$((i + 1))
    done
    loose=$(field "$t" $((i - 2)) stat.steps); tight=$(field "$t" $((i - 1)) stat.steps)
    [ "$tight" -gt $((loose + 10)) ] || fail "n = $n: $tight steps at rtol 1e-8, not more than $loose at 1e-3 (+10)"
  done
  # the 1-rod chain is a pendulum pinned at its end, released horizontal: q'' = -(3 g / 2 L) cos q
  awk -v q3="$(field "$t" 0 pin1.q)" -v q8="$(field "$t" 1 pin1.q)" 'BEGIN {
    q = 0; u = 0; h = 1e-5; c = -1.5 * 9.81
    for (i = 0; i < 20000; i++) {
      k1q = u; k1u = c * cos(q)
      k2q = u + h / 2 * k1u; k2u = c * cos(q + h / 2 * k1q)
      k3q = u + h / 2 * k2u; k3u = c * cos(q + h / 2 * k2q)
      k4q = u + h * k3u; k4u = c * cos(q + h * k3q)
      q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q); u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u)
    }
    e3 = q3 - q; e8 = q8 - q; if (e3 < 0) e3 = -e3; if (e8 < 0) e8 = -e8
    printf "pendulum q(0.2) = %.12f: rtol 1e-3 off by %.3g, rtol 1e-8 by %.3g\n", q, e3, e8
    exit !(e8 < 1e-6 && e3 < 1e-2 && e8 < e3) }' || fail "the 1-rod chain's pin1.q against the ODE"
}

case $case in
parallel)
  cp "$specs/chain8.json" .
  k sweep chain8.json --dir run
  [ "$rc" = 0 ] || fail "sweep: exit $rc ($(cat err.txt))"
  grep -qx "sweep: 8 cases in $PWD/run, all ran (kanesim sweep chain8.json --collect: the table)" out.txt ||
    fail "sweep's line: $(cat out.txt)"
  # GNU parallel ran them: its joblog has the 8 cases, each exit 0
  [ "$(awk 'NR > 1 && $7 == 0' run/joblog | wc -l)" = 8 ] || fail "joblog: $(cat run/joblog)"
  [ "$(sed 1d run/joblog | wc -l)" = 8 ] || fail "joblog: not 8 jobs: $(cat run/joblog)"
  k sweep chain8.json --dir run --collect
  [ "$rc" = 0 ] || fail "collect: exit $rc ($(cat err.txt))"
  [ "$(cat out.txt)" = "$PWD/run/summary.csv: 8 cases" ] || fail "collect's line: $(cat out.txt)"
  check_chain8 run/summary.csv
  # -o FILE.h5: the same table as HDF5 (/data: the numeric columns, /text: the others), read back by h5py
  k sweep chain8.json --dir run --collect -o table.h5
  [ "$rc" = 0 ] && [ "$(cat out.txt)" = "table.h5: 8 cases" ] || fail "collect -o table.h5: exit $rc ($(cat out.txt err.txt))"
  /usr/bin/python3 - run/summary.csv table.h5 << 'EOF' || fail "the HDF5 table differs from the CSV"
import csv, math, sys
import h5py
rows = list(csv.reader(open(sys.argv[1])))
head = rows[0]
f = h5py.File(sys.argv[2], "r")
num = f["data"].attrs["columns"].decode().split(",")
txt = f["text"].attrs["columns"].decode().split(",")
assert sorted(num + txt) == sorted(head), (num, txt)
assert "stat.steps" in num and "status" in txt and "stat.formulation" in txt, (num, txt)
assert f["data"].shape == (8, len(num)) and f["text"].shape == (8, len(txt))
for r, row in enumerate(rows[1:]):
    for c, name in enumerate(head):
        if name in num:
            v = f["data"][r, num.index(name)]
            assert (row[c] == "" and math.isnan(v)) or float(row[c]) == v, (r, name, row[c], v)
        else:
            assert f["text"][r, txt.index(name)].decode() == row[c], (r, name)
assert f.attrs["spec"].decode() == "chain8.json"
print("HDF5 table: %d numeric and %d text columns, equal to the CSV" % (len(num), len(txt)))
EOF
  # -o -: the same table on stdout
  k sweep chain8.json --dir run --collect -o -
  [ "$rc" = 0 ] && cmp -s out.txt run/summary.csv || fail "collect -o - differs from summary.csv"
  # --resume: nothing left to run, no result rewritten
  stamps run > before.txt
  sleep 1.1
  k sweep chain8.json --dir run --resume
  [ "$rc" = 0 ] || fail "resume: exit $rc ($(cat err.txt))"
  stamps run > after.txt
  cmp -s before.txt after.txt || fail "--resume re-ran finished cases: $(diff before.txt after.txt)"
  # a case the joblog does not list as finished (and without its result) runs again, alone
  rm run/cases/0005/result.json
  awk '$1 != 6' run/joblog > j && mv j run/joblog
  k sweep chain8.json --dir run --resume
  [ "$rc" = 0 ] || fail "resume of case 5: exit $rc ($(cat err.txt))"
  [ -s run/cases/0005/result.json ] || fail "--resume did not run case 5"
  stamps run | grep -v /0005/ > after.txt
  grep -v /0005/ before.txt | cmp -s - after.txt || fail "--resume re-ran more than case 5"
  [ "$(sed 1d run/joblog | wc -l)" = 8 ] || fail "joblog after resume: $(cat run/joblog)"
  k sweep chain8.json --dir run --collect
  [ "$rc" = 0 ] || fail "collect after resume: exit $rc ($(cat err.txt))"
  check_chain8 run/summary.csv
  # without --resume: a fresh sweep, every case again
  k sweep chain8.json --dir run --jobs 2
  [ "$rc" = 0 ] || fail "fresh sweep: exit $rc ($(cat err.txt))"
  stamps run > fresh.txt
  [ "$(cat fresh.txt | cut -d' ' -f2- | sort -u | wc -l)" -gt 1 ] || fail "stamps"
  grep -v /0005/ fresh.txt | cmp -s - after.txt && fail "a sweep without --resume kept the results"
  # a changed spec refuses --resume and --collect of the old cases
  sed 's/"0.2"/"0.3"/' chain8.json > changed.json && mv changed.json chain8.json
  k sweep chain8.json --dir run --resume
  one_error "error: sweep: chain8.json: the sweep in $PWD/run was made from another version of the spec (or another base or dir); run 'kanesim sweep chain8.json' again without --resume / --retry-failed" "resume of a changed spec"
  ;;
failure)
  mkdir -p sub && sed "s|\.\./\.\./apps/scenes/|$specs/../../apps/scenes/|" "$specs/fail4.json" > sub/fail4.json
  k sweep sub/fail4.json
  [ "$rc" = 1 ] || fail "sweep with failing cases: exit $rc, not 1"
  d=$PWD/sub/fail4.sweep
  # the loader's error: FILE[:LINE:COL]: bodies[1].mass: ... (the line and column where the loader gives them)
  bad='scene.json\(:[0-9]*:[0-9]*\)\{0,1\}: bodies\[1\]\.mass: must be positive, got -1'
  [ "$(grep -c "^error: sweep: case 000[13] failed: $d/cases/000[13]/$bad\$" err.txt)" = 2 ] ||
    fail "the failed cases' lines: $(cat err.txt)"
  [ "$(tail -1 err.txt)" = "error: sweep: 4 cases in $d: 2 ok, 2 failed, 0 did not run (kanesim sweep sub/fail4.json --collect: the table with the errors)" ] ||
    fail "sweep's last line: $(tail -1 err.txt)"
  e1=$(grep "^error: sweep: case 0001 failed: " err.txt | sed 's/^error: sweep: case 0001 failed: //')
  k sweep sub/fail4.json --collect
  one_error "error: sweep: 2 of 4 cases failed, 0 have no result (case 0001: $e1); the table: $d/summary.csv" "collect of failed cases"
  t=$d/summary.csv
  [ "$(wc -l < "$t")" = 5 ] || fail "$t: not 5 lines"
  for r in 0 1 2 3; do
    g=0; [ $r -ge 2 ] && g=-9.81
    m=1; [ $((r % 2)) = 1 ] && m=-1
    [ "$(field "$t" $r 'gravity[1]')" = $g ] || fail "row $r: gravity[1] $(field "$t" $r gravity[1])"
    [ "$(field "$t" $r bodies[rod2].mass)" = $m ] || fail "row $r: mass $(field "$t" $r bodies[rod2].mass)"
    if [ $m = -1 ]; then
      [ "$(field "$t" $r status)" = failed ] || fail "row $r: status $(field "$t" $r status)"
      sed -n "$((r + 2))p" "$t" | grep -q "^$r,failed,\"$d/cases/000$r/$bad\"," ||
        fail "row $r: the error: $(sed -n "$((r + 2))p" "$t")"
      [ -z "$(field "$t" $r stat.steps)" ] || fail "row $r: stats of a failed case"
    else
      [ "$(field "$t" $r status)" = ok ] && [ -z "$(field "$t" $r error)" ] || fail "row $r: not ok"
    fi
  done
  # without gravity the pendulum at rest stays at q0 = 1 (exactly: nothing moves it); with gravity it falls
  [ "$(field "$t" 0 pin1.q)" = 1 ] || fail "gravity 0: pin1.q $(field "$t" 0 pin1.q), not 1"
  [ "$(field "$t" 0 max:pin2.q)" = 0.5 ] || fail "gravity 0: max pin2.q $(field "$t" 0 max:pin2.q), not 0.5"
  awk -v q="$(field "$t" 2 pin1.q)" 'BEGIN { exit !(q < 0.99 && q > 0.5) }' || fail "gravity on: pin1.q $(field "$t" 2 pin1.q)"
  # --retry-failed: the failed cases run again (parallel --resume-failed), the others stay
  stamps "$d" > before.txt
  sleep 1.1
  k sweep sub/fail4.json --retry-failed
  [ "$rc" = 1 ] && [ "$(grep -c '^error: sweep: case 000[13] failed' err.txt)" = 2 ] || fail "--retry-failed: exit $rc ($(cat err.txt))"
  stamps "$d" > after.txt
  [ "$(diff before.txt after.txt | grep -c '^>')" = 2 ] && diff before.txt after.txt | grep '^>' | grep -q /0001/ &&
    diff before.txt after.txt | grep '^>' | grep -q /0003/ || fail "--retry-failed re-ran other cases: $(diff before.txt after.txt)"
  k sweep sub/fail4.json --resume
  [ "$rc" = 1 ] && ! grep -q 'case 000[0-3] failed' err.txt || fail "--resume re-ran failed cases: $(cat err.txt)"
  # the case files: the varied values written into each case's scene
  grep -q '"mass": -1' "$d/cases/0001/scene.json" || fail "case 1's scene has not mass -1"
  # a missing result is a row too
  rm "$d/cases/0002/result.json"
  k sweep sub/fail4.json --collect -o table.csv
  one_error "error: sweep: 2 of 4 cases failed, 1 have no result (case 0001: $e1); the table: table.csv" "collect with a missing result"
  [ "$(field table.csv 2 status)" = missing ] || fail "the missing case's row: $(sed -n 4p table.csv)"
  # a write error of the table is an error (one line); the full device: a private node of it
  # where we may make one (as root), so that nothing another test does to /dev/full matters
  full=/dev/full
  mknod -m 666 full c 1 7 2> /dev/null && full=$PWD/full
  [ -c "$full" ] || fail "$full is not a character device"
  k sweep sub/fail4.json --collect -o "$full"
  one_error "error: $full: write failed: No space left on device" "collect -o $full"
  "$cli" sweep sub/fail4.json --collect -o - > "$full" 2> err.txt; rc=$?
  one_error "error: stdout: write failed: No space left on device" "collect -o - into $full"
  [ -c "$full" ] || fail "$full is no longer a character device"
  # a time limit: the case is stopped (SIGTERM) and fails
  printf '{"base": {"gen": "chain", "n": 2000}, "args": ["--t-end", "1000", "--dt-out", "100"], "timeout": 0.5}\n' > slow.json
  k sweep slow.json
  [ "$rc" = 1 ] && grep -q "^error: sweep: case 0000 failed: timed out after 0.5 s (the spec's timeout)$" err.txt ||
    fail "timeout: exit $rc ($(cat err.txt))"
  ;;
samples)
  cp "$specs/samples.json" .
  k sweep samples.json --list
  [ "$rc" = 0 ] || fail "--list: exit $rc ($(cat err.txt))"
  mv out.txt list1.txt
  k sweep samples.json --list
  cmp -s out.txt list1.txt || fail "--list twice differs"
  [ ! -e samples.sweep ] || fail "--list wrote the cases"
  [ "$(head -1 list1.txt)" = "case,--formulation,base.n,gravity[1],--rtol" ] || fail "--list header: $(head -1 list1.txt)"
  [ "$(wc -l < list1.txt)" = 7 ] || fail "--list: not 6 cases"
  # the samples: inside their ranges, whole n, different from each other, the same at both formulations
  awk -F, 'NR > 1 { if (!($3 >= 2 && $3 <= 5 && $3 == int($3) && $4 >= -10 && $4 <= -9 && $5 >= 1e-8 && $5 <= 1e-5)) bad = 1
                    s = $3 "," $4 "," $5; if (NR <= 4) { a[NR] = s; if (seen[s]++) bad = 1 } else if (a[NR - 3] != s) bad = 1
                    if ($2 != (NR <= 4 ? "joint" : "maximal")) bad = 1 }
           END { exit bad }' list1.txt || fail "the samples: $(cat list1.txt)"
  # another seed: other values
  sed 's/"seed": 7/"seed": 8/' samples.json > seed8.json
  k sweep seed8.json --list
  cut -d, -f3- out.txt | sed 1d > s8.txt
  cut -d, -f3- list1.txt | sed 1d | cmp -s - s8.txt && fail "seed 8 gives the samples of seed 7"
  k sweep samples.json
  [ "$rc" = 0 ] || fail "sweep: exit $rc ($(cat err.txt))"
  k sweep samples.json --collect
  [ "$rc" = 0 ] || fail "collect: exit $rc ($(cat err.txt))"
  t=samples.sweep/summary.csv
  for r in 0 1 2 3 4 5; do
    n=$(field "$t" $r base.n)
    [ "$(field "$t" $r check.bodies)" = "$n" ] && [ "$(field "$t" $r check.dof)" = "$n" ] || fail "row $r: bodies / dof not $n"
    [ "$(sed -n "$((r + 2))p" list1.txt)" = "$(field "$t" $r case),$(field "$t" $r --formulation),$n,$(field "$t" $r gravity[1]),$(field "$t" $r --rtol)" ] ||
      fail "row $r: values differ from --list"
    want=joint; [ $r -ge 3 ] && want=maximal
    [ "$(field "$t" $r stat.formulation)" = $want ] || fail "row $r: stat.formulation $(field "$t" $r stat.formulation)"
  done
  g=$(tr -d ' \n' < samples.sweep/cases/0000/scene.json | grep -o '"gravity":\[[^]]*\]' | cut -d, -f2)
  awk -v a="$g" -v b="$(field "$t" 0 'gravity[1]')" 'BEGIN { exit !(a == b) }' || fail "case 0's scene has gravity $g"
  ;;
examples)
  # the example specs of bench/sweeps/ stay valid: the scaling study's cases listed, the
  # four-bar study run whole (18 cases of 2 s) and collected
  ex=$specs/../../bench/sweeps
  k sweep "$ex/chain_scaling.json" --list
  [ "$rc" = 0 ] && [ "$(cat out.txt | tr '\n' ' ')" = "case,base.n 0,100 1,300 2,1000 3,3000 4,10000 5,30000 6,100000 " ] ||
    fail "chain_scaling --list: exit $rc ($(cat out.txt err.txt))"
  k sweep "$ex/four_bar_study.json" --dir fb --jobs 2
  [ "$rc" = 0 ] || fail "four_bar_study: exit $rc ($(cat err.txt))"
  k sweep "$ex/four_bar_study.json" --dir fb --collect
  [ "$rc" = 0 ] || fail "four_bar_study --collect: exit $rc ($(cat err.txt))"
  t=fb/summary.csv
  [ "$(wc -l < $t)" = 19 ] || fail "four_bar_study: not 18 rows"
  for r in $(seq 0 17); do
    [ "$(field $t $r status)" = ok ] || fail "four_bar_study row $r: $(field $t $r error)"
    awk -v f="$(field $t $r absmax:crank_pin.Fy)" -v lo="$(field $t $r min:rocker_pin.q)" -v hi="$(field $t $r max:rocker_pin.q)" \
      'BEGIN { exit !(f > 0 && lo < hi) }' || fail "four_bar_study row $r: |Fy| $(field $t $r absmax:crank_pin.Fy)"
  done
  # the tighter tolerance agrees with the looser one to about its tolerance (the rocker's range)
  for r in 0 2 4 6 8 10 12 14 16; do
    awk -v a="$(field $t $r max:rocker_pin.q)" -v b="$(field $t $((r + 1)) max:rocker_pin.q)" \
      'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d < 1e-3) }' || fail "four_bar_study rows $r, $((r + 1)) differ"
  done
  ;;
errors)
  k help sweep
  [ "$rc" = 0 ] && [ "$(head -1 out.txt)" = "usage: kanesim sweep SPEC.json [--jobs N] [--resume | --retry-failed] [--dir DIR]" ] || fail "help sweep: $(head -1 out.txt)"
  mv out.txt help.txt
  k sweep --help
  cmp -s out.txt help.txt || fail "sweep --help differs from help sweep"
  k sweep -h
  cmp -s out.txt help.txt || fail "sweep -h differs from help sweep"
  "$cli" --help | grep -q "^  sweep SPEC.json \[--slurm\] \[--resume\]$" || fail "kanesim --help lacks sweep"
  k sweep
  one_error "error: sweep: no spec given (usage: kanesim sweep SPEC.json; see 'kanesim sweep --help')" "no spec"
  k sweep --resum x.json
  one_error "error: sweep: unknown option '--resum' (did you mean '--resume'?)" "misspelt option"
  k sweep none.json
  one_error "error: none.json: cannot open: No such file or directory" "missing spec"
  printf '{"base": {"gen": "chain", "n": 3},\n "vary": {"--rtol": [1e-3,]}}\n' > bad.json
  k sweep bad.json
  [ "$rc" = 1 ] && [ "$(wc -l < err.txt)" = 1 ] && grep -q '^error: bad.json:2:[0-9]*: malformed JSON: ' err.txt ||
    fail "malformed JSON: $(cat err.txt)"
  # spec ERROR: one line each
  t() { printf '%s\n' "$1" > s.json; k sweep s.json; one_error "error: s.json: $2" "$1"; }
  t '{"base": {"gen": "chain", "n": 3}, "vari": {}}' "vari: unknown key (did you mean 'vary'?)"
  t '{"vary": {}}' 'no "base" (a scene file, or {"gen": "chain", "n": 10})'
  t '{"base": {"gen": "chian", "n": 3}}' "base.gen: unknown generator 'chian' (did you mean 'chain'?)"
  t '{"base": {"gen": "chain"}}' 'base: gen chain needs "n" (in base, or varied as base.n)'
  t '{"base": {"gen": "chain", "n": 3}, "vary": {"base.n": [2, 0]}}' 'vary["base.n"][1]: must be a whole number from 1 to 1000000'
  t '{"base": {"gen": "chain", "n": 3}, "vary": {"base.m": [2]}}' "vary[\"base.m\"]: gen chain has no key 'm' (did you mean 'base.n'?)"
  t '{"base": {"gen": "chain", "n": 3}, "vary": {"--rtol": []}}' 'vary["--rtol"]: must be a non-empty list of values'
  t '{"base": {"gen": "chain", "n": 3}, "vary": {"--output": ["a"]}}' "vary[\"--output\"]: '--output' is set by sweep for every case"
  t '{"base": {"gen": "chain", "n": 3}, "args": ["-o", "x.csv"]}' "args[0]: '-o' is set by sweep for every case (each writes its out.csv, with --stats)"
  t '{"base": {"gen": "chain", "n": 3}, "vary": {"bodies[0.mass": [1]}}' 'vary["bodies[0.mass"]: not a scene JSON path (e.g. bodies[0].mass, joints[pin1].q0, gravity[1], simulation.t_end), a run option (--rtol) or base.KEY'
  t '{"base": {"gen": "chain", "n": 3}, "outputs": ["stat.steps"]}' "outputs[0]: the stat.* values are in the table already ('stat.steps')"
  t '{"base": {"gen": "chain", "n": 3}, "outputs": ["mean:pin1.q"]}' "outputs[0]: 'mean:pin1.q': an output is check.KEY, COLUMN, or last:, min:, max:, absmax: COLUMN"
  t '{"base": {"gen": "chain", "n": 3}, "samples": {"n": 2, "ranges": {"--rtol": {"log": [0, 1]}}}}' 'samples.ranges["--rtol"]: a log range needs LO > 0'
  t '{"base": {"gen": "chain", "n": 3}, "samples": {"n": 2, "seeds": 1}}' "samples.seeds: unknown key (did you mean 'seed'?)"
  t '{"base": {"gen": "chain", "n": 3}, "slurm": {"partion": "x"}}' "slurm.partion: unknown key (did you mean 'partition'?)"
  t '{"base": "nowhere.json"}' "base: cannot read '$PWD/nowhere.json': No such file or directory"
  # the run options, checked by kanesim run before anything is written
  t '{"base": {"gen": "chain", "n": 3}, "args": ["--rtol", "abc"]}' "args / vary: kanesim run refuses the options: run: --rtol needs a positive number, got 'abc'"
  t '{"base": {"gen": "chain", "n": 3}, "args": ["--tend", "1"]}' "args / vary: kanesim run refuses the options: run: unknown option '--tend' (did you mean '--t-end'?)"
  t '{"base": {"gen": "chain", "n": 3}, "vary": {"--formulation": ["joint", "bogus"]}}' "args / vary: kanesim run refuses the options: run: --formulation must be joint, maximal, reduced or auto, got 'bogus'"
  [ -e s.sweep/cases ] && fail "refused options wrote cases"
  # a path the base scene does not have: found when the cases are written, before anything runs
  t '{"base": {"gen": "chain", "n": 2}, "vary": {"bodies[5].mass": [1]}}' 'vary["bodies[5].mass"]: the base scene has no bodies[5] (2 entries) (in the generated base of this case)'
  t '{"base": {"gen": "chain", "n": 2}, "vary": {"joints[pin9].q0": [1]}}' "vary[\"joints[pin9].q0\"]: the base scene's joints has no entry named 'pin9' (in the generated base of this case)"
  [ -e s.sweep/cases/0000/result.json ] && fail "a spec error ran a case"
  # collect before any sweep
  printf '{"base": {"gen": "chain", "n": 2}}\n' > fresh.json
  k sweep fresh.json --collect
  one_error "error: sweep: $PWD/fresh.sweep/sweep.json: cannot read: no such file (run 'kanesim sweep fresh.json' first)" "collect before sweep"
  k sweep fresh.json -o x.csv
  one_error "error: sweep: -o FILE is the table of --collect" "-o without --collect"
  ;;
slurm)
  # the 8 cases of chain8.json as a SLURM job array on a one-node cluster started here
  . "$specs/slurm_cluster.sh"
  cdir=$(mktemp -d /tmp/kanesim-slurm.XXXXXX) || fail "mktemp"
  trap 'cluster_stop; rm -rf "$cdir"' EXIT
  trap 'exit 1' INT TERM HUP
  cluster_watchdog $$ "$cdir"
  cluster_start "$cdir" || fail "the cluster did not start"
  cp "$specs/chain8.json" .
  k sweep chain8.json --dir "$PWD/run" --slurm
  [ "$rc" = 0 ] || fail "sweep --slurm: exit $rc ($(cat err.txt))"
  [ "$(cat out.txt)" = "$PWD/run/sweep.sbatch" ] || fail "sweep --slurm printed $(cat out.txt)"
  grep -qx "#SBATCH --array=0-7" run/sweep.sbatch || fail "the script's array: $(cat run/sweep.sbatch)"
  [ ! -e run/joblog ] && [ ! -e run/cases/0000/result.json ] || fail "--slurm ran cases itself"
  job=$(sbatch --parsable run/sweep.sbatch) || fail "sbatch: $(cluster_log)"
  cluster_wait "$job" 45 || fail "the job array did not finish"
  # each task ran under SLURM: its log file, and its case's result
  [ "$(ls run/slurm/"${job}"_*.log | wc -l)" = 8 ] || fail "not 8 task logs: $(ls run/slurm)"
  k sweep chain8.json --dir "$PWD/run" --collect
  [ "$rc" = 0 ] || fail "collect: exit $rc ($(cat err.txt); $(cat run/slurm/*.log))"
  check_chain8 run/summary.csv
  # --slurm --resume: an array of the cases without a result only
  rm run/cases/0003/result.json run/cases/0006/result.json
  k sweep chain8.json --dir "$PWD/run" --collect
  [ "$rc" = 1 ] || fail "collect with two results removed: exit $rc"
  # (--submit: sweep runs sbatch itself, which prints the job id)
  k sweep chain8.json --dir "$PWD/run" --slurm --resume --submit
  [ "$rc" = 0 ] && grep -qx "#SBATCH --array=3,6" run/sweep.sbatch || fail "--slurm --resume: $(cat err.txt) $(grep array run/sweep.sbatch)"
  job2=$(cut -d';' -f1 out.txt)
  [ "$job2" -gt "$job" ] 2> /dev/null || fail "--submit printed '$(cat out.txt)', not a job id after $job"
  cluster_wait "$job2" 30 || fail "the resumed array did not finish"
  [ "$(ls run/slurm/"${job2}"_*.log | wc -l)" = 2 ] || fail "the resumed array: not 2 task logs: $(ls run/slurm)"
  k sweep chain8.json --dir "$PWD/run" --collect
  [ "$rc" = 0 ] || fail "collect after resume: exit $rc ($(cat err.txt))"
  check_chain8 run/summary.csv
  k sweep chain8.json --dir "$PWD/run" --slurm --resume
  [ "$rc" = 0 ] && [ "$(cat out.txt)" = "sweep: every case of $PWD/run has a result; nothing to submit" ] ||
    fail "--slurm --resume with nothing left: $(cat out.txt err.txt)"
  # --retry-failed: the array of the cases whose result is not ok
  sed 's/"status": "ok"/"status": "failed"/' run/cases/0002/result.json > r && mv r run/cases/0002/result.json
  k sweep chain8.json --dir "$PWD/run" --slurm --retry-failed
  [ "$rc" = 0 ] && grep -qx "#SBATCH --array=2" run/sweep.sbatch || fail "--slurm --retry-failed: $(grep array run/sweep.sbatch)"
  ;;
*) fail "unknown case $case" ;;
esac
echo "sweep.$case: ok"
