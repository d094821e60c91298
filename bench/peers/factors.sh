#!/bin/sh
# What makes peer_simbody's time differ from the independent harness
# (simbody_plain.cpp), one factor at a time (issue 16): every variant below
# changes one thing against peer_simbody's timed run (reproduced by
# simbody_factors.cpp with its defaults), all variants alternate invocation by
# invocation for ROUNDS rounds, one line per run into LOG.
#   bench/peers/factors.sh [ROUNDS] [N] [ACC] [short] > LOG    (defaults 7, 1000, 1.5e-4)
# `short`: only the variants that matter (for N = 10^4, where a run costs ~4 s).
# peer_simbody_20_reports is peer_simbody as it was before issue 16 (20 report
# intervals); peer_simbody is today's (one stepTo(1)).
# Build first: bench/peers/build_harness.sh (into $SBH, default /tmp/sbh) and
# peer_simbody (bench/peers/run.sh's build, $PEERS_BUILD, default /work/build-peers).
set -eu
ROUNDS=${1:-7}
N=${2:-1000}
ACC=${3:-1.5e-4}
H=${SBH:-/tmp/sbh}
B=${PEERS_BUILD:-/work/build-peers}/bench
SHORT=${4:-}
S=rkm_$ACC
tag() { sed "s/^/variant=$1 rep=$r load=$(cut -d' ' -f1 /proc/loadavg) /"; }
echo "# bench/peers/factors.sh $(date -u +%Y-%m-%dT%H:%M:%SZ) rounds=$ROUNDS n=$N acc=$ACC load=$(cut -d' ' -f1-3 /proc/loadavg)"
r=1
while [ "$r" -le "$ROUNDS" ]; do
  "$B/peer_simbody" --case chain --n "$N" --settings "$S" --reps 1 --reports 20 | tag peer_simbody_20_reports
  "$H/sbf_O3_ks" --n "$N" --settings "$S" | tag copy_of_peer
  "$H/sbf_O3_ks" --n "$N" --settings "$S" --reports 1 | tag one_stepTo
  "$B/peer_simbody" --case chain --n "$N" --settings "$S" --reps 1 | tag peer_simbody
  if [ -n "$SHORT" ]; then
    "$H/sbf_O3_ks" --n "$N" --settings "$S" --init-timed 1 | tag initialize_timed
    "$H/simbody_plain" "$N" "$ACC" | tag simbody_plain
    r=$((r + 1))
    continue
  fi
  "$H/sbf_O3_ks" --n "$N" --settings "$S" --final 0 | tag no_setFinalTime
  "$H/sbf_O3_ks" --n "$N" --settings "$S" --init-timed 1 | tag initialize_timed
  "$H/sbf_O3_ks" --n "$N" --settings "$S" --model 1 | tag realizeModel_before
  "$H/sbf_O2_ks" --n "$N" --settings "$S" | tag O2
  "$H/sbf_O3" --n "$N" --settings "$S" | tag no_kanesim_link
  "$H/sbf_O3_ks_gomp" --n "$N" --settings "$S" | tag libgomp_loaded
  "$H/sbf_O3_ks" --n "$N" --settings "$S" --reps 4 | tag in_process_x4
  "$H/sbf_O3_ks" --n "$N" --settings "$S" --reps 3 --rebuild 1 | tag rebuilt_system_x3
  "$H/sbf_O2" --n "$N" --settings "$S" --reports 1 --final 0 --init-timed 1 | tag all_as_plain
  "$H/simbody_plain" "$N" "$ACC" | tag simbody_plain
  # allocator state: glibc's mmap threshold raised, so that the large State
  # copies of the report times come from the heap instead of fresh mmap pages
  GLIBC_TUNABLES=glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=268435456 \
    "$B/peer_simbody" --case chain --n "$N" --settings "$S" --reps 1 --reports 20 | tag peer_simbody_20_reports_no_mmap
  GLIBC_TUNABLES=glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=268435456 \
    "$H/sbf_O3_ks" --n "$N" --settings "$S" --reports 1 | tag one_stepTo_no_mmap
  GLIBC_TUNABLES=glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=268435456 \
    "$H/simbody_plain" "$N" "$ACC" | tag simbody_plain_no_mmap
  "$H/sbf_O3_ks" --n "$N" --settings "$S" --reports 1 --reps 3 | tag one_stepTo_in_process_x3
  # the h2h invocation of run.sh: four settings in one process, this one second
  "$B/peer_simbody" --case chain --n "$N" --settings "rkm_3e-4,$S,rkm_1e-4,rkm_3e-5" --reps 1 --reports 20 | grep "setting=$S " | tag peer_simbody_20_reports_h2h_list
  r=$((r + 1))
done
