#!/bin/sh
# Work-precision benchmarks (issue #5): build bench_precision, run the sweep,
# write bench/results/precision.log (machine-readable lines), precision.md (the
# table, after precision_notes.md) and one log-log error-against-time PNG per
# case, bench/results/precision_<case>.png (gnuplot; installed here if missing).
#   bench/run_precision.sh [BUILD_DIR] [extra bench_precision options, e.g. --only rhombic]
# PLOT_ONLY=1 remakes precision.md and the plots from the existing log.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
[ $# -gt 0 ] && shift
res=$root/bench/results
if [ "${PLOT_ONLY:-0}" = 0 ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  make -C "$build" -j2 bench_precision >/dev/null
  "$build/bench/bench_precision" "$root/apps/scenes" --reps 5 "$@" | tee "$res/precision.log"
fi
{
  [ -f "$res/precision_notes.md" ] && cat "$res/precision_notes.md" && echo
  echo "## References and checks"
  echo
  echo '```'
  grep -E '^bench=precision_(ref|check)' "$res/precision.log"
  echo '```'
  echo
  echo "## Runs"
  echo
  echo "| case | formulation | rtol | wall time (ms, median of reps) | CPU time (ms, median) | reps | steps | residual evals | Jacobian evals | error |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  awk '/^bench=precision case=/ {
      delete f
      for (i = 2; i <= NF; i++) { k = $i; sub(/=.*/, "", k); v = $i; sub(/^[^=]*=/, "", v); f[k] = v }
      if (f["status"] == "ok")
        printf "| %s | %s | %s | %.3f | %.3f | %s | %s | %s | %s | %s |\n", f["case"], f["formulation"], f["rtol"],
               1e3 * f["wall_s"], 1e3 * f["cpu_s"], f["reps"], f["steps"], f["res_evals"], f["jac_evals"], f["error"]
      else if (f["status"] == "failed") {
        r = $0; sub(/.*reason="/, "", r); sub(/"$/, "", r); sub(/^[^:]*: /, "", r)
        why = r
        if (match(r, /IDA_[A-Z_]+/)) {
          why = substr(r, RSTART, RLENGTH)
          if (match(r, /h = [-0-9.e+]+/)) why = why ", " substr(r, RSTART, RLENGTH)
          if (match(r, /most involved: .*/)) why = why "; " substr(r, RSTART, RLENGTH)
        }
        gsub(/\|/, "\\|", why)
        printf "| %s | %s | %s | **failed** at t = %s s after %s steps: %s | | | | | | |\n", f["case"], f["formulation"],
               f["rtol"], f["t_fail"], f["steps"], why
      } else if (f["status"] == "declined") {
        r = $0; sub(/.*reason="/, "", r); sub(/"$/, "", r); sub(/^[^:]*: /, "", r)
        printf "| %s | %s | all | declined: %s | | | | | | |\n", f["case"], f["formulation"], r
      }
    }' "$res/precision.log"
} > "$res/precision.md"
if ! command -v gnuplot >/dev/null 2>&1; then
  apt-get install -y --no-install-recommends gnuplot-nox >/dev/null || { echo "no gnuplot: plots skipped"; exit 0; }
fi
dat=$(mktemp -d)
for c in $(grep -o '^bench=precision case=[^ ]*' "$res/precision.log" | sed 's/.*case=//' | sort -u); do
  for f in maximal joint; do
    grep "^bench=precision case=$c formulation=$f .*status=ok" "$res/precision.log" |
      sed 's/.*rtol=\([^ ]*\) .*wall_s=\([^ ]*\) .*error=\([^ ]*\) .*/\2 \3 \1/' > "$dat/$c.$f"
  done
  failed=""
  for f in maximal joint; do
    l=$(grep "^bench=precision case=$c formulation=$f .*status=failed" "$res/precision.log" |
      sed 's/.*rtol=\([^ ]*\) .*/\1/' | tr '\n' ' ')
    [ -n "$l" ] && failed="$failed $f failed at rtol $l;"
    grep -q "^bench=precision case=$c formulation=$f status=declined" "$res/precision.log" &&
      failed="$failed $f declines the scene;"
  done
  hm=0; hj=0
  [ -s "$dat/$c.maximal" ] && hm=1
  [ -s "$dat/$c.joint" ] && hj=1
  gnuplot -e "case='$c'; dmax='$dat/$c.maximal'; djoint='$dat/$c.joint'; hasmax=$hm; hasjoint=$hj; failed='$failed'; out='$res/precision_$c.png'" \
    "$root/bench/plot/precision.gp"
done
rm -rf "$dat"
