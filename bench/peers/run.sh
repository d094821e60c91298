#!/bin/sh
# Peers side by side (issue 6): installs what is missing (libsimbody-dev,
# libmujoco-dev, gnuplot-nox), builds the peer programs, runs the planar chain
# of `gen chain` (N = 10, 100, 1000, 10^4) and the rhombic linkage in kanesim,
# Simbody and MuJoCo, and writes bench/results/peers.log (machine-readable
# lines), peers.md (table) and peers_*.png (error against time) through
# bench/peers/report.sh. See bench/peers/README.md.
#
#   bench/peers/run.sh [--quick | --h2h | --harness | --factors]
# Environment: PEERS_BUILD (build directory, default /tmp/build-peers),
# PEERS_OUT (results directory, default bench/results), PEERS_LIMIT (seconds a
# setting may take, default 60). --quick: N = 10 and 100 and the rhombic
# linkage only, 3 repeats (a smoke test; results go to $PEERS_OUT/peers_quick.*).
# --h2h: only the interleaved head-to-head rounds, in place of the earlier
# ones in an existing peers.log (its references are reused), then the report.
# --harness: only the corrected chain side by side of issue 16 (kanesim as the
# whole `kanesim run` process, bdf and erk, atol 1e-8 and atol = rtol; Simbody
# at its best and the independent harness simbody_plain), N = 1000 and 10^4,
# references from peers.log; writes peers_harness.log and peers_harness_tables.md.
# --factors: only bench/peers/factors.sh (what the timed region of Simbody
# contains, one factor at a time) into peers_factors.log / peers_factors_tables.md.
# Rounds: PEERS_H_ROUNDS (N = 1000, default 9), PEERS_H_ROUNDS_BIG (10^4, 5),
# PEERS_F_ROUNDS (factors, 7).
# The full run does both after the head-to-head rounds.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${PEERS_BUILD:-/tmp/build-peers}
OUT=${PEERS_OUT:-$ROOT/bench/results}
LIMIT=${PEERS_LIMIT:-60}
QUICK=0
H2H=0
ONLY=""
[ "${1:-}" = "--quick" ] && QUICK=1
[ "${1:-}" = "--h2h" ] && H2H=1
[ "${1:-}" = "--harness" ] && ONLY=harness
[ "${1:-}" = "--factors" ] && ONLY=factors

# --- install what is missing (Debian packages) ---
missing=""
for p in libsimbody-dev libmujoco-dev gnuplot-nox; do
  dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -q
  $SUDO apt-get install -y --no-install-recommends $missing
fi

# --- build ---
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DKANESIM_PEERS=ON >/dev/null
make -C "$BUILD" -j2 peer_kanesim peer_simbody peer_mujoco kanesim_cli >/dev/null
B=$BUILD/bench
# the independent Simbody harness, the factor variants and the process timer (plain g++ / gcc)
SBH=${SBH:-$BUILD/harness}
export SBH PEERS_BUILD=$BUILD
sh "$ROOT/bench/peers/build_harness.sh" "$SBH" 2>/dev/null
SCENE=$ROOT/apps/scenes/rhombic_linkage.json
mkdir -p "$OUT"
NAME=peers; [ $QUICK -eq 1 ] && NAME=peers_quick
LOG=$OUT/$NAME.log
# The corrected chain comparison of issue 16 (bench/results/peers_harness.md).
harness() {
  for n in 1000 10000; do
    ref=$(grep "^peer=reference .* case=chain n=$n " "$OUT/peers.log" | sed 's/.*tip_x=\([^ ]*\) tip_y=\([^ ]*\).*/\1,\2/')
    [ -n "$ref" ] || { echo "run.sh: no reference for n=$n in $OUT/peers.log (run the full run first)" >&2; continue; }
    if [ $n = 1000 ]; then
      sh "$ROOT/bench/peers/harness.sh" 1000 "${PEERS_H_ROUNDS:-9}" "erk:2e-3:1e-8 erk:7e-6:rtol erk:5e-6:rtol bdf:1e-3:1e-8 bdf:7e-4:1e-8 bdf:1e-6:rtol" "1.5e-4 1e-4" "$ref"
    else
      sh "$ROOT/bench/peers/harness.sh" 10000 "${PEERS_H_ROUNDS_BIG:-5}" "erk:2e-3:1e-8 erk:4e-6:rtol erk:3e-6:rtol bdf:2e-3:1e-8 bdf:1e-3:1e-8 bdf:7e-7:rtol bdf:5e-7:rtol" "6.5e-5 6e-5 5e-5" "$ref"
    fi
  done > "$OUT/peers_harness.log"
  sh "$ROOT/bench/peers/harness_summary.sh" "$OUT/peers_harness.log" > "$OUT/peers_harness_tables.md"
}
factors() {
  sh "$ROOT/bench/peers/factors.sh" "${PEERS_F_ROUNDS:-7}" 1000 1.5e-4 > "$OUT/peers_factors.log"
  sh "$ROOT/bench/peers/factors_summary.sh" "$OUT/peers_factors.log" > "$OUT/peers_factors_tables.md"
}
if [ "$ONLY" = harness ]; then harness; exit 0; fi
if [ "$ONLY" = factors ]; then factors; exit 0; fi

if [ $H2H -eq 0 ]; then
{
  echo "# bench/peers/run.sh $(date -u +%Y-%m-%dT%H:%M:%SZ) host=$(uname -n) cpus=$(nproc) limit_s=$LIMIT"
  echo "# $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //') ; kanesim $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?')"
} > "$LOG"
fi
say() { tee -a "$LOG"; }

# Settings per N (comma lists; see the programs' headers for the names).
ks_set() {
  case $1 in
    10|100) echo rtol_1e-3,rtol_1e-4,rtol_1e-5,rtol_1e-6,rtol_1e-7,rtol_1e-8,rtol_1e-9,rtol_1e-10 ;;
    1000) echo rtol_1e-3,rtol_1e-4,rtol_3e-5,rtol_1e-5,rtol_3e-6,rtol_1e-6,rtol_1e-7,rtol_1e-8,rtol_1e-9 ;;
    *) echo rtol_1e-3,rtol_1e-4,rtol_3e-5,rtol_1e-5,rtol_3e-6,rtol_1e-6,rtol_1e-7,rtol_1e-8 ;;
  esac
}
sb_set() {
  case $1 in
    10|100) echo rkm_1e-3,rkm_1e-4,rkm_1e-5,rkm_1e-6,rkm_1e-7,rkm_1e-8,rkm_1e-9,rkm_1e-10,rkf_1e-6,rkf_1e-8,cpodes_1e-6,cpodes_1e-8 ;;
    1000) echo rkm_1e-3,rkm_3e-4,rkm_1e-4,rkm_3e-5,rkm_1e-5,rkm_1e-6,rkm_1e-7,rkm_1e-8,rkf_1e-5,rkf_1e-6,rkf_1e-8 ;;
    *) echo rkm_1e-3,rkm_3e-4,rkm_1e-4,rkm_3e-5,rkm_1e-5,rkm_1e-6,rkm_1e-7,rkf_1e-5,rkf_1e-6 ;;
  esac
}
mj_set() {
  case $1 in
    10|100) echo euler_1e-3,euler_1e-4,rk4_1e-2,rk4_1e-3 ;;
    1000) echo euler_1e-2,rk4_1e-2,euler_1e-3,rk4_1e-3 ;;
    *) echo "" ;;
  esac
}
reps_for() { if [ $QUICK -eq 1 ]; then echo 3; else case $1 in 10|100) echo 7 ;; 1000) echo 5 ;; *) echo 3 ;; esac; fi; }
# MuJoCo at N = 1000 costs ~0.1 s a step (dense chain inertia): 3 repeats.
mj_reps() { if [ "$1" = 1000 ]; then echo 3; else reps_for "$1"; fi; }
# Simbody's tightest accuracy for the cross-check of the reference.
sb_tight() { case $1 in 10|100) echo rkm_1e-11 ;; 1000) echo rkm_1e-10 ;; *) echo rkm_1e-9 ;; esac; }

if [ $H2H -eq 0 ]; then
# rhombic linkage: θ of rod 1 against eq. 83 every 0.01 s over [0, 1] s
r=$(reps_for 10)
$B/peer_kanesim --case rhombic --scene "$SCENE" --formulation auto \
  --settings rtol_1e-4,rtol_1e-5,rtol_1e-6,rtol_3e-7,rtol_1e-7,rtol_1e-8,rtol_1e-9,rtol_1e-10 --reps $r --limit $LIMIT | say
# the maximal path too, for comparison (auto's choice is the line above)
$B/peer_kanesim --case rhombic --scene "$SCENE" --formulation maximal \
  --settings rtol_1e-5,rtol_1e-6,rtol_1e-7,rtol_1e-8,rtol_1e-9 --reps $r --limit $LIMIT |
  sed 's/^peer=kanesim /peer=kanesim_maximal /' | say
$B/peer_simbody --case rhombic --settings rkm_1e-4,rkm_1e-5,rkm_1e-6,rkm_3e-7,rkm_1e-7,rkm_1e-8,rkm_1e-9,rkm_1e-10,rkf_1e-7,rkf_1e-8,cpodes_1e-7,cpodes_1e-8 \
  --reps $r --limit $LIMIT | say
for sr in default stiff; do
  $B/peer_mujoco --case rhombic --solref $sr --settings euler_1e-3,euler_1e-4,rk4_1e-3,rk4_1e-4,rk4_1e-5 --reps $r --limit $LIMIT | say
done

NS="10 100 1000 10000"; [ $QUICK -eq 1 ] && NS="10 100"
for n in $NS; do
  r=$(reps_for $n)
  # reference: kanesim at rtol 1e-12 (atol 1e-14), no time limit to speak of
  line=$($B/peer_kanesim --case chain --n $n --settings rtol_1e-12 --reps 1 --limit 3600)
  tx=$(echo "$line" | sed 's/.*tip_x=\([^ ]*\).*/\1/'); ty=$(echo "$line" | sed 's/.*tip_y=\([^ ]*\).*/\1/')
  echo "$line" | sed 's/^peer=kanesim /peer=reference source=kanesim /' | say
  # cross-check: Simbody at its tightest accuracy against that reference
  $B/peer_simbody --case chain --n $n --settings $(sb_tight $n) --reps 1 --limit 3600 --ref "$tx,$ty" |
    sed 's/^peer=simbody /peer=crosscheck source=simbody /' | say
  # the peers, one after the other, each with its repeats going round its settings
  $B/peer_kanesim --case chain --n $n --formulation joint --settings "$(ks_set $n)" --reps $r --limit $LIMIT --ref "$tx,$ty" | say
  $B/peer_simbody --case chain --n $n --settings "$(sb_set $n)" --reps $r --limit $LIMIT --ref "$tx,$ty" | say
  if [ -n "$(mj_set $n)" ]; then
    $B/peer_mujoco --case chain --n $n --settings "$(mj_set $n)" --reps $(mj_reps $n) --limit $LIMIT --ref "$tx,$ty" | say
  else
    echo "peer=mujoco case=chain n=$n status=not_run reason=dense_chain_inertia_cost_per_step_grows_as_N^2.7_(see_README)" | say
  fi
done

fi # H2H

# Head to head for the issue-6 targets: kanesim and Simbody alternate run by
# run (one repeat per invocation, ROUNDS rounds) at the settings around the
# 1e-6 error threshold, so both see the same load; report.sh takes the medians.
h2h() { # case n rounds kanesim-settings simbody-settings
  ref=""
  if [ "$1" = chain ]; then
    ref=$(grep "^peer=reference .* case=chain n=$2 " "$LOG" | sed 's/.*tip_x=\([^ ]*\) tip_y=\([^ ]*\).*/\1,\2/')
    [ -n "$ref" ] || return 0
  fi
  i=1
  while [ $i -le $3 ]; do
    if [ "$1" = chain ]; then
      $B/peer_kanesim --case chain --n $2 --formulation joint --settings "$4" --reps 1 --limit $LIMIT --ref "$ref"
      $B/peer_simbody --case chain --n $2 --settings "$5" --reps 1 --limit $LIMIT --ref "$ref"
    else
      $B/peer_kanesim --case rhombic --scene "$SCENE" --formulation auto --settings "$4" --reps 1 --limit $LIMIT
      $B/peer_simbody --case rhombic --settings "$5" --reps 1 --limit $LIMIT
    fi | sed "s/^peer=/mode=interleaved round=$i peer=/" | say
    i=$((i + 1))
  done
}
if [ $QUICK -eq 0 ]; then
  if [ $H2H -eq 1 ]; then # a rerun replaces the earlier rounds
    grep -v -e '^mode=interleaved ' -e '^# bench/peers/run.sh --h2h' "$LOG" > "$LOG.tmp" && mv "$LOG.tmp" "$LOG"
  fi
  [ $H2H -eq 1 ] && echo "# bench/peers/run.sh --h2h $(date -u +%Y-%m-%dT%H:%M:%SZ) kanesim $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?')" >> "$LOG"
  h2h rhombic 3 7 rtol_1e-6,rtol_3e-7,rtol_1e-7 rkm_1e-7,rkf_1e-7,cpodes_1e-7,cpodes_1e-8
  # The chains' head to head is harness() below (issue 16): kanesim as the whole
  # process against Simbody at its best; peer_kanesim times ks_sim_advance alone,
  # which flatters kanesim against a peer.
fi

sh "$ROOT/bench/peers/report.sh" "$LOG" "$OUT/$NAME"
if [ $QUICK -eq 0 ] && [ $H2H -eq 0 ]; then
  factors
  harness
fi
