#!/bin/sh
# The rhombic linkage side by side with kanesim as a whole process (issue 16):
# `kanesim run apps/scenes/rhombic_linkage.json --dt-out 0.01` timed from
# outside by proctime against Simbody at its best (peer_simbody, its
# integration alone through the 101 report times), alternating, ROUNDS rounds;
# plus `kanesim --version` (the process floor: exec and 60 shared libraries).
# kanesim's θ error is that of peer_kanesim at the same settings (same
# library, same output times: the same steps, checked by the steps column).
#   bench/peers/harness_rhombic.sh [ROUNDS] > LOG
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
ROUNDS=${1:-7}
H=${SBH:-/tmp/sbh}
BUILD=${PEERS_BUILD:-/work/build-peers}
K=$BUILD/bin/kanesim
S=$ROOT/apps/scenes/rhombic_linkage.json
T=$(mktemp -d /tmp/peers_rh.XXXXXX)
trap 'rm -rf "$T"' EXIT
KS="bdf:1e-6:1e-8 bdf:3e-7:3e-9 erk:1e-6:1e-8 erk:3e-6:3e-8"
echo "# bench/peers/harness_rhombic.sh $(date -u +%Y-%m-%dT%H:%M:%SZ) rounds=$ROUNDS load=$(cut -d' ' -f1-3 /proc/loadavg) binary built $(date -u -r "$K" +%Y-%m-%dT%H:%M:%SZ)"
for s in $KS; do
  i=$(echo "$s" | cut -d: -f1); r=$(echo "$s" | cut -d: -f2); a=$(echo "$s" | cut -d: -f3)
  "$BUILD/bench/peer_kanesim" --case rhombic --scene "$S" --formulation auto --integrator "$i" --atol "$a" --settings "rtol_$r" --reps 3 |
    sed "s/^peer=kanesim /peer=kanesim_integration setting=$s /; s/ setting=rtol_[^ ]*//"
done
round=1
while [ "$round" -le "$ROUNDS" ]; do
  for s in $KS; do
    i=$(echo "$s" | cut -d: -f1); r=$(echo "$s" | cut -d: -f2); a=$(echo "$s" | cut -d: -f3)
    l=$(cut -d' ' -f1 /proc/loadavg)
    "$H/proctime" "$K" run "$S" --integrator "$i" --rtol "$r" --atol "$a" --dt-out 0.01 -o "$T/out.csv" --stats --quiet 2> "$T/err" >/dev/null
    echo "peer=kanesim_process case=rhombic round=$round setting=$s $(sed -n 's/^proctime //p' "$T/err" | sed 's/ maxrss.*//') steps=$(sed -n 's/^stat\.steps=//p' "$T/err") evals=$(sed -n 's/^stat\.res_evals=//p' "$T/err") load=$l"
    l=$(cut -d' ' -f1 /proc/loadavg)
    "$BUILD/bench/peer_simbody" --case rhombic --settings cpodes_1e-7 --reps 1 | sed "s/^peer=simbody /peer=simbody_best round=$round /; s/\$/ load=$l/"
  done
  "$H/proctime" "$K" --version 2> "$T/err" >/dev/null
  echo "peer=kanesim_version case=rhombic round=$round setting=--version $(sed -n 's/^proctime //p' "$T/err" | sed 's/ maxrss.*//') load=$(cut -d' ' -f1 /proc/loadavg)"
  "$H/proctime" "$H/simbody_plain" 1 1e-3 2> "$T/err" >/dev/null
  echo "peer=simbody_plain_process case=rhombic round=$round setting=n=1 $(sed -n 's/^proctime //p' "$T/err" | sed 's/ maxrss.*//') load=$(cut -d' ' -f1 /proc/loadavg)"
  round=$((round + 1))
done
