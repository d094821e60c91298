#!/bin/sh
# Bitwise check for refactors: the CSVs (with --reactions) and exit codes of
# every app scene in four modes (auto, maximal, joint, maximal --no-planar), of
# five generated scenes in four modes, and of two larger ones on two threads
# (planar, 3-D, joint), written into OUTDIR; with REFDIR, each is compared
# byte for byte and the differing files are named (exit 1 if any).
#   bench/check_bitwise.sh KANESIM OUTDIR [REFDIR]      (about 1 minute)
set -u
K=$1; O=$2; REF=${3:-}
S=$(cd "$(dirname "$0")/../apps/scenes" && pwd)
G=$O/gen
mkdir -p "$O" "$G"
"$K" gen chain --n 300 > "$G/chain300.json"
"$K" gen ladder --n 100 > "$G/ladder100.json"
"$K" gen fourbars --n 40 > "$G/fourbars40.json"
"$K" gen tree --depth 5 --branching 2 > "$G/tree5.json"
"$K" gen rope --n 20 > "$G/rope20.json"
"$K" gen chain --n 2500 > "$G/chain2500.json"
"$K" gen ladder --n 800 > "$G/ladder800.json"
run() { name=$1; shift; timeout 300 "$K" run "$@" --reactions -o "$O/$name.csv" > /dev/null 2> "$O/$name.err"; echo $? > "$O/$name.rc"; }
for f in "$S"/*.json; do b=$(basename "$f" .json)
  run "$b.auto" "$f"
  run "$b.max" "$f" --formulation maximal
  run "$b.joint" "$f" --formulation joint
  run "$b.max3d" "$f" --formulation maximal --no-planar
done
for g in chain300 ladder100 fourbars40 tree5 rope20; do f=$G/$g.json
  run "$g.auto" "$f" --t-end 0.5
  run "$g.max" "$f" --formulation maximal --t-end 0.5
  run "$g.joint" "$f" --formulation joint --t-end 0.5
  run "$g.max3d" "$f" --formulation maximal --no-planar --t-end 0.2
done
for g in chain2500 ladder800; do f=$G/$g.json
  run "$g.thr2" "$f" --formulation maximal --threads 2 --t-end 0.02
  run "$g.thr2j" "$f" --formulation joint --threads 2 --t-end 0.02
  run "$g.thr2_3d" "$f" --formulation maximal --no-planar --threads 2 --t-end 0.01
done
[ -n "$REF" ] || exit 0
bad=0
for f in "$REF"/*.csv "$REF"/*.rc; do
  cmp -s "$f" "$O/$(basename "$f")" || { echo "differs: $(basename "$f")"; bad=1; }
done
[ $bad = 0 ] && echo "bitwise equal: $(ls "$REF"/*.csv | wc -l) CSVs"
exit $bad
