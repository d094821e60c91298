#!/bin/sh
# Two threads against one (issue #4, "Both cores"): each case runs with
# --threads 1 and --threads 2 alternately, REPEATS times, in one session, so
# that the ratio compares runs made under the same machine load; medians of
# the per-step wall and CPU times of bench_scaling's window (10 warm-up steps,
# then STEPS). Two threads on the maximal engines = the split solver (METIS
# bisection, two KLU factorisations, separator Schur complement) and OpenMP
# state vectors (lib/src/parallel.h), and on the planar engine its residual
# and Newton fill (lib/src/planar_fill.c); the joint path has OpenMP vectors
# and its per-body conversion to maximal coordinates, its tree recursions are
# serial. Raw lines: bench/results/threads.log; table:
# bench/results/threads.md.
#
#   bench/run_threads.sh [BUILD_DIR]        (default build; from the repository root)
#   THREADS_QUICK=1 bench/run_threads.sh    N = 10^4 only, 1 repeat (two minutes)
#
# A second thread only helps when a second core is free: with another busy
# process on the machine, OpenMP's threads wait for each other at every
# parallel region and two threads are SLOWER than one (measured 2-3x slower
# beside one other CPU-bound job). Run it on an otherwise idle machine; the
# table records the load average before each case and the CPU/wall ratio of
# each two-thread run (2.0 = both cores busy with this run).
set -u
BUILD=${1:-build}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
RES=$ROOT/bench/results
LOG=$RES/threads.log
BIN=$BUILD/bench/bench_scaling
QUICK=${THREADS_QUICK:-0}
REPEATS=3 # at N = 10^4; 1 at 10^5 (a 3-D run there takes a minute)
STEPS=20
[ "$QUICK" = 1 ] && REPEATS=1
[ -x "$BIN" ] || { echo "run_threads.sh: $BIN not found (build first)" >&2; exit 1; }
mkdir -p "$RES"
: > "$LOG"
echo "# bench/run_threads.sh $(date -u +%Y-%m-%dT%H:%MZ) commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null)" >> "$LOG"

# One case: label scene size vectors extra-args...; REPEATS x (threads 1,
# threads 2). vectors: KS_OMP_VECTORS for the two-thread runs (1: OpenMP state
# vectors, 0: serial; parallel.h). (sh has no local variables: c_* names.)
run_case() {
  c_label=$1 c_scene=$2 c_n=$3 c_vec=$4
  shift 4
  c_r=1
  while [ $c_r -le $REPEATS ]; do
    for c_thr in 1 2; do
      c_load=$(cut -d' ' -f1 /proc/loadavg)
      c_line=$(env KS_OMP_VECTORS=$c_vec "$BIN" --scene "$c_scene" --n "$c_n" --threads "$c_thr" --warmup 10 \
        --steps $STEPS --pieces 1 "$@" 2>/dev/null | grep '^bench=scaling')
      [ -n "$c_line" ] || c_line="bench=scaling scene=$c_scene n=$c_n threads=$c_thr ok=0"
      echo "case=$c_label load=$c_load $c_line" | tee -a "$LOG"
    done
    c_r=$((c_r + 1))
  done
}

if [ "$QUICK" = 1 ]; then SIZES=10000; else SIZES="10000 100000"; fi
for n in $SIZES; do
  [ "$n" -gt 10000 ] && REPEATS=1
  run_case "chain-3d" chain "$n" 1 --formulation maximal --no-planar 1
  [ "$n" -le 10000 ] && run_case "chain-3d-serial-vectors" chain "$n" 0 --formulation maximal --no-planar 1
  STEPS=60 # planar and joint steps are 5 - 30 x cheaper: a longer window for the same noise
  run_case "chain-planar" chain "$n" 1 --formulation maximal --no-planar 0
  run_case "fourbars-planar" fourbars "$((n / 2))" 1 --formulation maximal --no-planar 0
  run_case "ladder-planar" ladder "$((n / 3))" 1 --formulation maximal --no-planar 0
  run_case "chain-joint" chain "$n" 1 --formulation joint
  STEPS=20
done

# Medians per (case, n, threads) and the ratio of the medians.
awk '
function field(name,   i, k) { for (i = 1; i <= NF; i++) { k = index($i, "="); if (k && substr($i, 1, k - 1) == name) return substr($i, k + 1) } return "" }
function median(key,   n, i, j, t, a) {
  n = cnt[key]; for (i = 1; i <= n; i++) a[i] = val[key, i]
  for (i = 2; i <= n; i++) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
  return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
}
/^case=/ {
  if (field("ok") != 1) { bad[field("case") " n=" field("n") " threads=" field("threads")] = 1; next }
  c = field("case"); n = field("bodies"); t = field("threads")
  k = c SUBSEP n SUBSEP t
  steps = field("steps"); w = field("s_per_step"); cpu = field("cpu_s") / steps
  cnt[k]++; val[k, cnt[k]] = w
  kc = k SUBSEP "cpu"; cnt[kc]++; val[kc, cnt[kc]] = cpu
  kl = k SUBSEP "load"; cnt[kl]++; val[kl, cnt[kl]] = field("load")
  if (!(c SUBSEP n in seen)) { seen[c SUBSEP n] = 1; order[++no] = c SUBSEP n; ny[c SUBSEP n] = field("ny") }
}
END {
  print "| case | bodies | threads 1 wall ms/step | threads 2 wall ms/step | **speed-up** | threads 2 CPU/wall | load before (1 / 2) | runs |"
  print "|---|---:|---:|---:|---:|---:|---|---:|"
  for (i = 1; i <= no; i++) {
    split(order[i], p, SUBSEP); c = p[1]; n = p[2]
    k1 = c SUBSEP n SUBSEP 1; k2 = c SUBSEP n SUBSEP 2
    if (!cnt[k1] || !cnt[k2]) continue
    w1 = median(k1); w2 = median(k2); c2 = median(k2 SUBSEP "cpu")
    printf "| %s | %s | %.3g | %.3g | **%.2fx** | %.2f | %.1f / %.1f | %d |\n", c, n, 1e3 * w1, 1e3 * w2, w1 / w2, c2 / w2, median(k1 SUBSEP "load"), median(k2 SUBSEP "load"), cnt[k1]
  }
  for (b in bad) print "\nFailed or not run: " b
}' "$LOG" > "$RES/threads.table"
{
  echo "# Two threads against one"
  echo
  echo "\`bench/run_threads.sh\` ($(sed -n 1p "$LOG" | cut -c3-)); raw lines in \`threads.log\`. Per-step wall time of bench_scaling's window (10 warm-up steps, then 20 on the 3-D path, 60 on the others), medians of the alternating runs per thread count (*runs*); *CPU/wall* of the two-thread runs (2.0: both cores busy with the run); load average before the runs. Two threads = the split solver and OpenMP vectors on the maximal engines (lib/src/parallel.h), the planar residual and Newton fill (lib/src/planar_fill.c); on the joint path OpenMP vectors and the per-body conversion to maximal coordinates, its tree recursions serial."
  echo
  cat "$RES/threads.table"
} > "$RES/threads.md"
rm -f "$RES/threads.table"
cat "$RES/threads.md"
