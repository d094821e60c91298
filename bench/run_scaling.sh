#!/bin/sh
# The scaling benchmark of issue #4 (bench/scaling): gen chain | ladder |
# fourbars (and rope, the 3-D chain) at N = 10^2 .. 10^5, both formulations
# where they apply, each KLU ordering, threads 1 and 2. Each case is its own
# process under /usr/bin/time -v (peak memory); the raw lines go to
# bench/results/scaling.log, the medians to bench/results/scaling.md, the
# log-log plot to bench/results/scaling.png.
#
#   bench/run_scaling.sh [BUILD_DIR]          (default build; from the repository root)
#   SCALING_QUICK=1 bench/run_scaling.sh      N <= 10^3 only (a minute; to try the script)
#   SCALING_REPORT=1 bench/run_scaling.sh     only rebuild scaling.md / .dat / .png from the log
#
# Not part of the test command. Needs /usr/bin/time (Debian package time) and
# gnuplot (gnuplot-nox), installed here with apt-get when missing.
set -u
BUILD=${1:-build}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
RES=$ROOT/bench/results
LOG=$RES/scaling.log
BIN=$BUILD/bench/bench_scaling
QUICK=${SCALING_QUICK:-0}

# Install a Debian package when its program is missing (never a build dependency).
need() {
  command -v "$1" >/dev/null 2>&1 && return 0
  SUDO=; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get install -y --no-install-recommends "$2" >/dev/null 2>&1 || { apt-get update >/dev/null 2>&1; $SUDO apt-get install -y --no-install-recommends "$2" >/dev/null; }
}
[ -x /usr/bin/time ] || need /usr/bin/time time
need gnuplot gnuplot-nox

# Bodies of a scene of size n.
bodies() {
  case $1 in
    ladder) echo $(($2 * 3)) ;;
    fourbars) echo $(($2 * 2 + 1)) ;;
    *) echo "$2" ;;
  esac
}

# Peak memory per body (KB, measured, rounded up), to skip a case that would
# not fit in the memory available now: ladder 71.5 at 3 x 10^4 rungs, fourbars
# 50.4 at 10^5 (session 4; it needs ~10 GB there), 3-D chain 46.7 and rope 35.8
# at 10^5, joint path <= 6.4.
kb_per_body() {
  case $1/$2 in
    */joint) echo 8 ;;
    ladder/*) echo 75 ;;
    fourbars/*) echo 55 ;;
    *) echo 50 ;;
  esac
}

# One case, `repeats` times: scene n formulation ordering threads warmup steps repeats.
run_case() {
  scene=$1 n=$2 form=$3 ord=$4 thr=$5 warm=$6 steps=$7 reps=$8
  nb=$(bodies "$scene" "$n")
  need_kb=$((nb * $(kb_per_body "$scene" "$form")))
  avail_kb=$(awk '/MemAvailable/ {print $2}' /proc/meminfo)
  if [ "$need_kb" -gt $((avail_kb * 6 / 10)) ]; then
    echo "bench=scaling scene=$scene n=$n bodies=$nb formulation=$form ordering=$ord threads=$thr ok=0 skipped=memory need_mb=$((need_kb / 1024)) avail_mb=$((avail_kb / 1024))" | tee -a "$LOG"
    return
  fi
  r=1
  while [ "$r" -le "$reps" ]; do
    tv=$(mktemp)
    line=$(/usr/bin/time -v -o "$tv" "$BIN" --scene "$scene" --n "$n" --formulation "$form" --ordering "$ord" \
      --threads "$thr" --warmup "$warm" --steps "$steps" --pieces 5 2>>"$RES/scaling.err")
    rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$tv")
    el=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$tv")
    rm -f "$tv"
    [ -n "$line" ] || line="bench=scaling scene=$scene n=$n bodies=$nb formulation=$form ordering=$ord threads=$thr ok=0 failed=1"
    echo "$line rep=$r peak_rss_kb=${rss:-0} elapsed=$el" | tee -a "$LOG"
    r=$((r + 1))
  done
}

# The sweep.
sweep() {
  : >"$LOG"
  : >"$RES/scaling.err"
  if [ "$QUICK" = 1 ]; then SIZES="100 1000"; else SIZES="100 1000 10000 30000 100000"; fi
  # main grid: maximal path, auto ordering, one thread; medians of 3 up to 10^3
  for n in $SIZES; do
    for scene in chain ladder fourbars rope; do
      # 3 x 10^4: only the loop scenes, whose 10^5 does not fit in memory
      [ "$n" = 30000 ] && [ "$scene" != ladder ] && [ "$scene" != fourbars ] && continue
      case $n in
        100 | 1000) run_case $scene $n maximal auto 1 10 30 3 ;;
        10000 | 30000) run_case $scene $n maximal auto 1 10 30 1 ;;
        *) run_case $scene $n maximal auto 1 10 30 1 ;;
      esac
    done
    # joint path (trees: chain and rope)
    [ "$n" = 30000 ] && continue
    for scene in chain rope; do
      run_case $scene $n joint auto 1 10 30 3
    done
  done
  # two threads (the split solver and OpenMP vectors, lib/src/parallel.h; bench/run_threads.sh measures them side by side)
  for n in 1000 10000; do
    [ "$QUICK" = 1 ] && [ $n -gt 1000 ] && continue
    for scene in chain ladder fourbars; do run_case $scene $n maximal auto 2 10 30 1; done
    run_case chain $n joint auto 2 10 30 1
  done
  # each ordering
  for n in 1000 10000; do
    [ "$QUICK" = 1 ] && [ $n -gt 1000 ] && continue
    for scene in chain ladder fourbars; do
      for ord in metis amd colamd natural; do run_case $scene $n maximal $ord 1 10 20 1; done
    done
  done
}

# Medians per case (scene n formulation ordering threads) into scaling.md and scaling.dat.
report() {
  awk -v md="$RES/scaling.md" -v dat="$RES/scaling.dat" "$(report_awk)" "$LOG"
  # the findings written by hand from these numbers and the profiles
  [ -f "$RES/scaling.notes.md" ] && { echo; cat "$RES/scaling.notes.md"; } >>"$RES/scaling.md"
  (cd "$RES" && gnuplot "$ROOT/bench/plot/scaling.gp")
}

# The report program (mawk): medians of repeated runs, the table, the targets.
report_awk() {
  cat <<'AWK'
function med(key, name,    n, i, j, a, t) {
  n = cnt[key]
  for (i = 1; i <= n; i++) a[i] = v[key, name, i] + 0
  for (i = 2; i <= n; i++) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
  return n % 2 ? a[(n + 1) / 2] : 0.5 * (a[n / 2] + a[n / 2 + 1])
}
function ms(x) { return x > 0 ? sprintf("%.3g", 1e3 * x) : "–" }
function g3(x) { return sprintf("%.3g", x) }
function rank(s) { return s == "chain" ? 1 : s == "ladder" ? 2 : s == "fourbars" ? 3 : 4 }
function orank(o) { return o == "auto" ? 0 : o == "metis" ? 1 : o == "amd" ? 2 : o == "colamd" ? 3 : 4 }
function kb(key) { return med(key, "peak_rss_kb") / first[key, "bodies"] }
function uspb(key) { return 1e6 * med(key, "cpu_ps") / first[key, "bodies"] }
function find(scene, n, form, ord, thr) { return scene SUBSEP n SUBSEP form SUBSEP ord SUBSEP thr }
{
  delete f
  for (i = 1; i <= NF; i++) { k = index($i, "="); if (k) f[substr($i, 1, k - 1)] = substr($i, k + 1) }
  if (f["bench"] != "scaling") next
  form = f["formulation"]; if (form == "-" || form == "") form = "?"
  key = find(f["scene"], f["n"], f["formulation"], f["asked"] == "" ? f["ordering"] : f["asked"], f["threads"])
  if (f["ok"] != 1 || f["steps"] + 0 == 0) {
    why = f["skipped"] != "" ? "not run: needs about " f["need_mb"] " MB, " f["avail_mb"] " MB available (x 0.6)" : "failed (see scaling.err)"
    notrun[++nnot] = f["scene"] " n=" f["n"] " " f["formulation"] " " f["ordering"] " threads=" f["threads"] ": " why
    next
  }
  if (!(key in cnt)) {
    keys[++nkey] = key
    sk[key] = sprintf("%d|%s|%d|%d|%09d", rank(f["scene"]), f["formulation"], orank(f["asked"]), f["threads"], f["n"])
    for (x in f) first[key, x] = f[x]
  }
  c = ++cnt[key]
  v[key, "wall_ps", c] = f["s_per_step"]
  v[key, "cpu_ps", c] = f["cpu_s"] / f["steps"]
  split("refactor_s factor_s solve_s res_s jac_s peak_rss_kb", names, " ")
  for (i = 1; i <= 6; i++) v[key, names[i], c] = f[names[i]]
}
END {
  for (i = 2; i <= nkey; i++) { t = keys[i]; for (j = i - 1; j >= 1 && sk[keys[j]] > sk[t]; j--) keys[j + 1] = keys[j]; keys[j + 1] = t }
  print "# Scaling: cost per step against N (issue #4)\n" > md
  print "`bench/run_scaling.sh` (bench/bench_scaling.c; raw lines in `scaling.log`). Each case is one process under `/usr/bin/time -v`; the scene is `kanesim gen SCENE --n N`, integrated at the CLI defaults (rtol 1e-6, atol 1e-8) from its initial state; the first 10 steps (IDA growing its first step) are not measured, then a window of 30 steps (20 in the ordering sweep). Medians over the runs (3 for N <= 10^3 on the main grid, else 1). *CPU* is the process CPU time of the window (all threads): the machine is 2 cores shared by other work, so wall time includes waiting for a core and is printed beside it. *setups/step*, *solves/step*: Newton-matrix factorisations and KLU solves per step. *refactor*, *factor*, *solve*: wall time of one klu_l_refactor in the window (with its rcond estimate, and its pivot growth when rcond <= 1e-13; – when the window had none), of one full klu_l_factor over the run (the first at t = 0, plus any that replaced a refactorisation in the window: *rejected*, a zero pivot or pivot growth over 100 x that of the last full factorisation, lib/src/klu_solver.c), of one KLU solve. *residual*, *Newton fill*: one ks_maximal_residual and one analytic Newton-matrix fill at the final state, median of 5 calls. *peak*: maximum resident set (whole process: scene, model, integrator). The joint path has no KLU Newton matrix (–).\n" > md
  print "| scene | N | bodies | formulation | ordering | threads | runs | wall ms/step | CPU ms/step | CPU µs/step/body | setups/step | solves/step | refactor ms | factor ms | rejected | solve ms | residual ms | Newton fill ms | nnz(L+U)/body | peak MB | KB/body |" > md
  print "|---|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|" > md
  for (i = 1; i <= nkey; i++) {
    k = keys[i]; nb = first[k, "bodies"]; st = first[k, "steps"]
    ord = first[k, "asked"]; if (first[k, "ordering"] != "-" && ord != first[k, "ordering"]) ord = ord " (" first[k, "ordering"] ")"
    if (first[k, "formulation"] == "joint") ord = "–"
    printf "| %s | %d | %d | %s | %s | %d | %d | %s | %s | %.3g | %.2f | %.2f | %s | %s | %s | %s | %s | %s | %s | %.0f | %.1f |\n", \
      first[k, "scene"], first[k, "n"], nb, first[k, "formulation"], ord, first[k, "threads"], cnt[k], \
      ms(med(k, "wall_ps")), ms(med(k, "cpu_ps")), uspb(k), first[k, "lin_setups"] / st, \
      (first[k, "solves"] > 0 ? first[k, "solves"] : first[k, "newton_iters"]) / st, \
      ms(med(k, "refactor_s")), ms(med(k, "factor_s")), (first[k, "formulation"] == "joint" ? "–" : first[k, "rejected"]), \
      ms(med(k, "solve_s")), ms(med(k, "res_s")), ms(med(k, "jac_s")), \
      (first[k, "lu_nnz"] > 0 ? sprintf("%.0f", first[k, "lu_nnz"] / nb) : "–"), med(k, "peak_rss_kb") / 1024, kb(k) > md
  }
  print "\n## Targets\n" > md
  print "Per-step cost per body (CPU) at the largest N measured against N = 10^3 (target: within 1.3x at N = 10^5):\n" > md
  split("chain:maximal ladder:maximal fourbars:maximal rope:maximal chain:joint rope:joint", ser, " ")
  for (s = 1; s <= 6; s++) {
    split(ser[s], p, ":"); base = find(p[1], 1000, p[2], "auto", 1)
    if (!(base in cnt)) continue
    big = ""; for (q = 1; q <= 3; q++) { n = q == 1 ? 100000 : q == 2 ? 30000 : 10000
      if (find(p[1], n, p[2], "auto", 1) in cnt) { big = find(p[1], n, p[2], "auto", 1); bn = n; break } }
    if (big == "") continue
    r = uspb(big) / uspb(base)
    rw = med(big, "wall_ps") / first[big, "bodies"] / (med(base, "wall_ps") / first[base, "bodies"])
    printf "- %s, %s: %.3g µs/step/body at N = %d against %.3g at N = 1000: **%.2fx** (wall: %.2fx)%s\n", p[1], p[2], uspb(big), bn, uspb(base), r, rw, \
      (bn < 100000 ? " — N = 10^5 not measured (memory, below)" : (r <= 1.3 ? " — met" : " — missed")) > md
  }
  print "\nPeak memory per body (target: <= 20 KB for the 3-D chain, gen rope, at N = 10^5):\n" > md
  for (s = 1; s <= 6; s++) {
    split(ser[s], p, ":"); k = find(p[1], 100000, p[2], "auto", 1)
    if (k in cnt) printf "- %s, %s, N = 10^5: **%.1f KB/body**%s\n", p[1], p[2], kb(k), (p[1] == "rope" ? (kb(k) <= 20 ? " — met" : " — missed") : "") > md
  }
  print "\nTwo threads against one (wall time per step; target >= 1.7x at N >= 10^4; bench/run_threads.sh measures this side by side: threads.md):\n" > md
  split("chain:maximal ladder:maximal fourbars:maximal chain:joint", ser2, " ")
  for (s = 1; s <= 4; s++) for (n = 1000; n <= 10000; n *= 10) {
    split(ser2[s], p, ":"); a = find(p[1], n, p[2], "auto", 1); b = find(p[1], n, p[2], "auto", 2)
    if ((a in cnt) && (b in cnt)) printf "- %s, %s, N = %d: %.2fx (CPU per step %.2fx)\n", p[1], p[2], n, med(a, "wall_ps") / med(b, "wall_ps"), med(a, "cpu_ps") / med(b, "cpu_ps") > md
  }
  print "\nOrderings (CPU per step and one refactorisation; each over the fastest of the four at that N):\n" > md
  split("chain ladder fourbars", sc, " ")
  for (s = 1; s <= 3; s++) for (n = 1000; n <= 100000; n *= 10) {
    best = 1e300; bestr = 1e300; line = ""
    for (o = 1; o <= 4; o++) { oo = o == 1 ? "metis" : o == 2 ? "amd" : o == 3 ? "colamd" : "natural"; k = find(sc[s], n, "maximal", oo, 1)
      if (k in cnt) { if (med(k, "cpu_ps") < best) best = med(k, "cpu_ps"); if (med(k, "refactor_s") > 0 && med(k, "refactor_s") < bestr) bestr = med(k, "refactor_s") } }
    if (best == 1e300) continue
    for (o = 1; o <= 4; o++) { oo = o == 1 ? "metis" : o == 2 ? "amd" : o == 3 ? "colamd" : "natural"; k = find(sc[s], n, "maximal", oo, 1)
      if (k in cnt) line = line sprintf(" %s %.2f / %.2f;", oo, med(k, "cpu_ps") / best, med(k, "refactor_s") / bestr) }
    a = find(sc[s], n, "maximal", "auto", 1)
    printf "- %s, N = %d:%s auto = %s\n", sc[s], n, line, ((a in cnt) ? first[a, "ordering"] : "?") > md
  }
  if (nnot) { print "\n## Not measured\n" > md; for (i = 1; i <= nnot; i++) print "- " notrun[i] > md }
  close(md)
  # plot data: one block per series, a title line first (gnuplot columnheader)
  split("chain:maximal ladder:maximal fourbars:maximal rope:maximal chain:joint rope:joint", ser, " ")
  for (s = 1; s <= 6; s++) {
    split(ser[s], p, ":"); printf "\"%s, %s\" bodies cpu_s_per_step us_per_step_per_body kb_per_body\n", p[1], p[2] > dat
    for (q = 1; q <= 6; q++) { n = q == 1 ? 100 : q == 2 ? 1000 : q == 3 ? 10000 : q == 4 ? 30000 : q == 5 ? 100000 : 1000000; k = find(p[1], n, p[2], "auto", 1)
      if (k in cnt) printf "%d %d %.6g %.6g %.6g\n", n, first[k, "bodies"], med(k, "cpu_ps"), uspb(k), kb(k) > dat }
    printf "\n\n" > dat
  }
}
AWK
}

[ "${SCALING_REPORT:-0}" = 1 ] || sweep
report
