#!/bin/sh
# Per-step cost of two builds side by side: 5 alternating rounds of
# bench_joint_chain (joint path, CPU time per step) and bench_scaling (chain
# and ladder; joint, 3-D maximal and planar maximal; CPU time per step over its
# measured window), then the median of each case per build and their ratio.
#   bench/run_compare.sh BUILD_A BUILD_B [ROUNDS]   (build trees with bench/ built)
# One line per case: case=... a_ms_per_step=... b_ms_per_step=... b_over_a=...
set -eu
A=$1; B=$2; R=${3:-5}
log=$(mktemp)
cases="--scene chain --n 2000 --formulation maximal
--scene chain --n 2000 --formulation maximal --no-planar 0
--scene ladder --n 700 --formulation maximal
--scene ladder --n 700 --formulation maximal --no-planar 0
--scene chain --n 10000 --formulation joint
--scene ladder --n 100 --formulation joint"
r=1
while [ "$r" -le "$R" ]; do
  for v in a b; do
    if [ "$v" = a ]; then D=$A; else D=$B; fi
    "$D/bench/bench_joint_chain" --n 1000 --n 10000 --repeat 3 2>/dev/null | grep 'engine=joint' |
      sed -n 's/.* n=\([0-9]*\) .* s_per_step=\([0-9.e+-]*\) .*/joint_chain_n=\1 \2/p' | sed "s/^/$v /" >>"$log"
    echo "$cases" | while IFS= read -r c; do
      "$D/bench/bench_scaling" $c 2>/dev/null | tail -1 |
        sed -n 's/.* steps=\([0-9]*\) wall_s=[^ ]* cpu_s=\([0-9.e+-]*\) .*/\1 \2/p' |
        awk -v v="$v" -v c="$(echo "$c" | tr ' ' '_')" '$1 > 0 { printf "%s %s %.9g\n", v, c, $2 / $1 }' >>"$log"
    done
  done
  r=$((r + 1))
done
for c in $(cut -d' ' -f2 "$log" | sort -u); do
  ma=$(awk -v c="$c" '$1 == "a" && $2 == c { print $3 }' "$log" | sort -g | awk '{ x[NR] = $1 } END { print x[int((NR + 1) / 2)] }')
  mb=$(awk -v c="$c" '$1 == "b" && $2 == c { print $3 }' "$log" | sort -g | awk '{ x[NR] = $1 } END { print x[int((NR + 1) / 2)] }')
  awk -v c="$c" -v a="$ma" -v b="$mb" 'BEGIN { printf "case=%s a_ms_per_step=%.4f b_ms_per_step=%.4f b_over_a=%.3f\n", c, 1e3 * a, 1e3 * b, b / a }'
done
rm -f "$log"
