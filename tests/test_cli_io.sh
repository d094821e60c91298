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

case $case in
open_error)
  # the reason an output file cannot be opened is in the error line
  "$cli" run "$rhombic" -o no_such_dir/out.csv 2> err.txt && fail "run wrote into a missing directory"
  one_error "^error: run: cannot open 'no_such_dir/out.csv' for writing: No such file or directory$" "missing directory"
  mkdir -p adir
  "$cli" run "$rhombic" -o adir 2> err.txt && fail "run wrote onto a directory"
  one_error "^error: run: cannot open 'adir' for writing: Is a directory$" "directory"
  ;;
*) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "$case: ok"
