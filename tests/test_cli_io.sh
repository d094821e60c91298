#!/bin/sh
# Reliability of kanesim's output (CONTRACT.md, README "What is on disk when a
# run stops"): write errors, output files that cannot be opened, row counts
# that cannot be represented, and what a killed run leaves on disk.
#   test_cli_io.sh KANESIM SCENE_DIR WORKDIR CASE
set -u
cli=$1; scenes=$2; work=$3; case=$4
mkdir -p "$work" && cd "$work" || exit 2
rm -f ./*.csv ./*.txt
fail() { echo "FAIL: $*" >&2; exit 1; }
rhombic=$scenes/rhombic_linkage.json

# One line on stderr, $1, and nothing else; $2 says which command.
one_error() { # $1 = grep pattern of the line   $2 = what ran
  [ "$(wc -l < err.txt)" = 1 ] && grep -q "$1" err.txt || fail "$2: stderr is not one line '$1': $(cat err.txt)"
}

# Every line of CSV file $1 has $2 fields and ends with a newline; every field
# after the header is a number. $3 says what ran.
complete_rows() { # $1 = file   $2 = columns   $3 = what ran
  [ -s "$1" ] || fail "$3: $1 is empty"
  [ "$(tail -c 1 "$1" | od -An -c | tr -d ' ')" = '\n' ] || fail "$3: $1 does not end with a newline"
  awk -F, -v n="$2" 'NF != n { exit 1 }
    NR > 1 { for (i = 1; i <= NF; i++) if ($i !~ /^-?[0-9.]+(e[-+][0-9]+)?$/) exit 1 }' "$1" \
    || fail "$3: $1 has a partial or unparseable row"
}

# Wait until file $1 has $2 lines, for 30 s at most; then kill -9 process $3 and fail.
wait_lines() { # $1 = file   $2 = lines   $3 = pid
  i=0
  while [ "$(cat "$1" 2> /dev/null | wc -l)" -lt "$2" ]; do
    i=$((i + 1)); [ $i -lt 300 ] || { kill -KILL "$3"; fail "$1: not $2 lines after 30 s"; }
    sleep 0.1
  done
}

case $case in
open_error)
  # the reason an output file cannot be opened is in the error line
  "$cli" run "$rhombic" -o no_such_dir/out.csv 2> err.txt && fail "run wrote into a missing directory"
  one_error "^error: run: cannot open 'no_such_dir/out.csv' for writing: No such file or directory$" "missing directory"
  mkdir -p adir
  "$cli" run "$rhombic" -o adir 2> err.txt && fail "run wrote onto a directory"
  one_error "^error: run: cannot open 'adir' for writing: Is a directory$" "directory"
  ;;
write_errors)
  # a full device on stdout: non-zero exit and one error line, for every command that prints
  nostdout() { # $@ = the command after kanesim
    "$cli" "$@" > /dev/full 2> err.txt && fail "'$*' into /dev/full exited 0"
    one_error "^error: stdout: write failed: No space left on device" "'$*' into /dev/full"
  }
  nostdout check "$rhombic"
  nostdout gen chain --n 3
  nostdout gen tree --depth 2 --branching 2
  nostdout putd --matrix "0.5,0.866,0.866;0.866,-1.5,-0.5"
  nostdout run
  nostdout run "$rhombic"
  nostdout --help
  nostdout --version
  nostdout run "$rhombic" -o -
  "$cli" run "$rhombic" -o /dev/full 2> err.txt && fail "run -o /dev/full exited 0"
  one_error "^error: /dev/full: write failed: No space left on device$" "run -o /dev/full"
  ;;
full_disk)
  # A file-size limit (ulimit -f 64, SIGXFSZ ignored: writes past it fail with
  # EFBIG) stands for a full disk: the run stops at the first row it cannot
  # write, with one error line, non-zero, and the file holds only complete rows.
  "$cli" gen chain --n 3 > chain3.json || fail "gen"
  for out in out.csv -; do
    if [ "$out" = - ]; then name=stdout; else name=out.csv; fi
    ( ulimit -f 64 && trap '' XFSZ && exec timeout 60 "$cli" run chain3.json --t-end 1000 --dt-out 0.001 -o $out \
        --stats > stdout.csv ) 2> err.txt && fail "-o $out: exit 0 past the file-size limit"
    [ "$out" = - ] && mv stdout.csv out.csv
    grep '^stat\.' err.txt > stats.txt; grep -v '^stat\.' err.txt > err1.txt; mv err1.txt err.txt
    one_error "^error: $name: write failed: File too large; stopped at t = [0-9.]*, [0-9]* rows written$" "-o $out"
    complete_rows out.csv 19 "-o $out"
    rows=$(($(wc -l < out.csv) - 1))
    grep -q " $rows rows written" err.txt || fail "-o $out: $rows rows on disk: $(cat err.txt)"
    # the integration stopped at the row that could not be written
    t_fail=$(sed 's/.*stopped at t = \([0-9.]*\),.*/\1/' err.txt)
    t_last=$(tail -1 out.csv | cut -d, -f1)
    awk -v a="$t_last" -v b="$t_fail" 'BEGIN { exit !(b - a > 0.0009 && b - a < 0.0011) }' \
      || fail "-o $out: last row at $t_last, failure at $t_fail"
    awk -F= -v b="$t_fail" '$1 == "stat.t_end" { d = $2 - b; found = d < 1e-9 && d > -1e-9 } END { exit !found }' \
      stats.txt || fail "-o $out: integrated past the failure at $t_fail: $(grep t_end stats.txt)"
  done
  ;;
row_count)
  # more output rows than can be counted: one error line naming the number, nothing run
  for times in "1 1e-19 1 1e-19 1e+19" "1e9 1e-12 1e+09 1e-12 1e+21" "1e300 1e-300 1e+300 1e-300 inf"; do
    set -- $times # the options, then as the message prints them: t_end, dt_out, rows
    "$cli" run "$rhombic" --t-end $1 --dt-out $2 -o out.csv 2> err.txt && fail "t_end $1 / dt_out $2 accepted"
    one_error "^error: run: t_end $3 / dt_out $4 gives $5 output rows, more than 9007199254740992$" "t_end $1 / dt_out $2"
  done
  # a table (no -o) of 10^15 + 1 rows is representable but far above 1 GB: one line, nothing printed
  "$cli" run --t-end 1e14 2> err.txt > out.txt && fail "a table of 1e15 rows"
  one_error "^error: run: the output would be about 1e+08 GB (1000000000000000 rows x 22 columns); --max-rows N caps it" \
    "table of 1e15 rows"
  [ -s out.txt ] && fail "table of 1e15 rows: printed $(head -3 out.txt)"
  # the largest countable table is rejected before its size is multiplied out
  "$cli" run --t-end 1e15 2> err.txt > out.txt && fail "a table of 1e16 rows"
  one_error "^error: run: t_end 1e+15 / dt_out 0.1 gives 1e+16 output rows, more than 9007199254740992$" \
    "table of 1e16 rows"
  ;;
killed)
  # SIGKILL: each row is on disk as soon as it is computed, so a killed run loses
  # at most its last line. The header and the row at t = 0 are there while the
  # run works on the next row, 10^5 s of the chain away (hours).
  "$cli" gen chain --n 20 > chain.json || fail "gen"
  "$cli" run chain.json --t-end 1e6 --dt-out 1e5 -o slow.csv 2> err.txt &
  pid=$!
  wait_lines slow.csv 2 $pid
  sleep 0.5
  kill -KILL $pid
  wait $pid 2> /dev/null; rc=$? # (no "Killed" from the shell)
  [ $rc = 137 ] || fail "exit status $rc after SIGKILL, not 137"
  [ "$(wc -l < slow.csv)" = 2 ] || fail "slow.csv: $(wc -l < slow.csv) lines, not the header and t = 0"
  complete_rows slow.csv 121 "slow run"
  # killed while rows stream out (a thousand a second): all lines but the last are complete
  "$cli" run chain.json --t-end 1000 --dt-out 0.001 -o fast.csv --force 2> err.txt & # (2.4 GB: --force)
  pid=$!
  wait_lines fast.csv 200 $pid
  kill -KILL $pid
  wait $pid 2> /dev/null
  n=$(wc -l < fast.csv)
  head -n $((n - 1)) fast.csv > whole.csv
  complete_rows whole.csv 121 "fast run"
  head -1 fast.csv | grep -q '^t,pin1.q,pin1.u,pin1.a,pin2.q,' || fail "fast run: header $(head -c 80 fast.csv)"
  ;;
*) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "$case: ok"
