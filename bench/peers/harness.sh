#!/bin/sh
# The corrected side by side of issue 16: kanesim timed as the whole
# `kanesim run` process (scene loading from JSON, compile, integration, CSV
# writing), Simbody at its best (peer_simbody: one stepTo(1), setFinalTime,
# initialize and system building outside the clocks) and the independent
# harness simbody_plain (initialize through stepTo(1), g++ -O2, no kanesim
# code). Programs alternate invocation by invocation, ROUNDS rounds; one line
# per run on stdout (bench/peers/harness_summary.sh takes the medians).
#
#   bench/peers/harness.sh N ROUNDS "KS_SETTINGS" "SB_ACCURACIES" REF_X,REF_Y > LOG
#
# KS_SETTINGS: INTEGRATOR:RTOL:ATOL items (ATOL a number or `rtol` for atol =
# rtol), e.g. "erk:2e-3:1e-8 erk:5e-4:rtol bdf:5e-4:1e-8"; SB_ACCURACIES:
# RK-Merson accuracies, e.g. "1.5e-4 1e-4"; REF: the reference tip at t = 1.
# Tip error: |tip(1) − ref|, kanesim's tip from the CSV's last row as
# Σ (cos Θ_i, sin Θ_i), Θ_i the cumulated pin angles (1 m rods), Simbody's from
# the last body's station (0.5, 0, 0).
# Needs: bench/peers/build_harness.sh ($SBH, default /tmp/sbh) and the peers
# build with kanesim and peer_simbody ($PEERS_BUILD, default /work/build-peers).
set -eu
N=$1
ROUNDS=$2
KS=$3
SB=$4
REF=$5
H=${SBH:-/tmp/sbh}
BUILD=${PEERS_BUILD:-/work/build-peers}
K=$BUILD/bin/kanesim
T=$(mktemp -d /tmp/peers_harness.XXXXXX)
trap 'rm -rf "$T"' EXIT
"$K" gen chain --n "$N" > "$T/chain.json"
RX=${REF%,*}
RY=${REF#*,}
load() { cut -d' ' -f1 /proc/loadavg; }
echo "# bench/peers/harness.sh $(date -u +%Y-%m-%dT%H:%M:%SZ) n=$N rounds=$ROUNDS load=$(cut -d' ' -f1-3 /proc/loadavg) HEAD $(git -C "$(dirname "$0")" rev-parse --short HEAD 2>/dev/null || echo "?") binary $("$K" --version 2>&1 | head -n 1) built $(date -u -r "$K" +%Y-%m-%dT%H:%M:%SZ) ref=$REF"
ks_run() { # integrator rtol atol round
  a=$3; [ "$a" = rtol ] && a=$2
  l=$(load)
  "$H/proctime" "$K" run "$T/chain.json" --integrator "$1" --rtol "$2" --atol "$a" --dt-out 1 -o "$T/out.csv" --stats --quiet 2> "$T/err" >/dev/null || true
  tip=$(awk -F, -v rx="$RX" -v ry="$RY" '
    NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /^pin[0-9]+\.q$/) q[++m] = i; next }
    { th = 0; x = 0; y = 0; for (j = 1; j <= m; j++) { th += $(q[j]); x += cos(th); y += sin(th) }
      out = sprintf("err=%.3e tip_x=%.17g tip_y=%.17g t=%s", sqrt((x - rx) ^ 2 + (y - ry) ^ 2), x, y, $1) }
    END { print out }' "$T/out.csv")
  st() { sed -n "s/^stat\.$1=//p" "$T/err"; }
  echo "peer=kanesim_process n=$N round=$4 setting=$1:$2:$3 integrator=$(st integrator) rtol=$2 atol=$a $(sed -n 's/^proctime //p' "$T/err" | sed 's/ maxrss.*//') $tip steps=$(st steps) evals=$(st res_evals) integration_wall_s=$(st wall_s) load=$l"
}
sb_run() { # accuracy round
  l=$(load)
  "$BUILD/bench/peer_simbody" --case chain --n "$N" --settings "rkm_$1" --reps 1 --limit 600 --ref "$REF" |
    sed "s/^peer=simbody /peer=simbody_best round=$2 /; s/\$/ load=$l/"
  l=$(load)
  "$H/simbody_plain" "$N" "$1" | awk -v rx="$RX" -v ry="$RY" -v r="$2" -v l="$l" '{
    for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
    printf "peer=simbody_plain n=%s round=%s setting=rkm_%s wall_s=%s cpu_s=%s err=%.3e steps=%s evals=%s tip_x=%s tip_y=%s load=%s\n",
      v["n"], r, v["acc"], v["wall_s"], v["cpu_s"], sqrt((v["tip_x"] - rx) ^ 2 + (v["tip_y"] - ry) ^ 2), v["steps"], v["realizations"], v["tip_x"], v["tip_y"], l }'
}
r=1
while [ "$r" -le "$ROUNDS" ]; do
  # alternate: kanesim setting, Simbody accuracy, kanesim, Simbody, ... (the shorter list wraps)
  nk=$(echo $KS | wc -w); ns=$(echo $SB | wc -w); m=$nk; [ "$ns" -gt "$m" ] && m=$ns
  i=1
  while [ "$i" -le "$m" ]; do
    if [ "$i" -le "$nk" ]; then
      s=$(echo $KS | cut -d' ' -f"$i")
      ks_run "$(echo "$s" | cut -d: -f1)" "$(echo "$s" | cut -d: -f2)" "$(echo "$s" | cut -d: -f3)" "$r"
    fi
    [ "$i" -le "$ns" ] && sb_run "$(echo $SB | cut -d' ' -f"$i")" "$r"
    i=$((i + 1))
  done
  r=$((r + 1))
done
