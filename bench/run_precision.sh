#!/bin/sh
# Work-precision benchmarks (issues #5, #16): build bench_precision, run the sweep
# (every formulation + integrator a case takes), write bench/results/precision.log
# (machine-readable lines), precision.md (the table, after precision_notes.md) and
# one log-log PNG per case, bench/results/precision_<case>.png: error against CPU
# time and against evaluations, one curve per formulation + integrator (gnuplot;
# installed here if missing). A log line without integrator= (before issue 16) is bdf.
#   bench/run_precision.sh [BUILD_DIR] [extra bench_precision options, e.g. --only rhombic]
# PLOT_ONLY=1 remakes precision.md and the plots from the existing log.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
[ $# -gt 0 ] && shift
res=$root/bench/results
if [ "${PLOT_ONLY:-0}" = 0 ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j2 --target bench_precision >/dev/null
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
  echo "Evaluations: IDA's residuals (bdf) or ERKStep's right-hand sides (erk, 6 a step plus one an output time for"
  echo "the interpolant); Jacobian evaluations: the Newton matrix's (none for erk)."
  echo
  echo "| case | formulation | integrator | rtol | wall time (ms, median of reps) | CPU time (ms, median) | reps | steps | residual / rhs evals | Jacobian evals | error |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  awk '/^bench=precision case=/ {
      delete f
      f["integrator"] = "bdf" # lines before issue 16 carry no integrator: bdf
      for (i = 2; i <= NF; i++) { k = $i; sub(/=.*/, "", k); v = $i; sub(/^[^=]*=/, "", v); f[k] = v }
      if (f["status"] == "ok")
        printf "| %s | %s | %s | %s | %.3f | %.3f | %s | %s | %s | %s | %s |\n", f["case"], f["formulation"],
               f["integrator"], f["rtol"], 1e3 * f["wall_s"], 1e3 * f["cpu_s"], f["reps"], f["steps"], f["res_evals"],
               f["jac_evals"], f["error"]
      else if (f["status"] == "failed") {
        r = $0; sub(/.*reason="/, "", r); sub(/"$/, "", r); sub(/^[^ :]*\/[^ :]*: /, "", r) # the scene path
        why = r
        if (match(r, /(IDA|ARK)_[A-Z_]+/)) {
          why = substr(r, RSTART, RLENGTH)
          if (match(r, /h = [-0-9.e+]+/)) why = why ", " substr(r, RSTART, RLENGTH)
          if (match(r, /most involved: .*/)) why = why "; " substr(r, RSTART, RLENGTH)
        }
        gsub(/\|/, "\\|", why)
        printf "| %s | %s | %s | %s | **failed** at t = %s s after %s steps: %s | | | | | | |\n", f["case"],
               f["formulation"], f["integrator"], f["rtol"], f["t_fail"], f["steps"], why
      } else if (f["status"] == "declined") {
        r = $0; sub(/.*reason="/, "", r); sub(/"$/, "", r); sub(/^[^ :]*\/[^ :]*: /, "", r) # the scene path
        printf "| %s | %s | %s | all | declined: %s | | | | | | |\n", f["case"], f["formulation"], f["integrator"], r
      }
    }' "$res/precision.log"
} > "$res/precision.md"
if ! command -v gnuplot >/dev/null 2>&1; then
  apt-get install -y --no-install-recommends gnuplot-nox >/dev/null || { echo "no gnuplot: plots skipped"; exit 0; }
fi
dat=$(mktemp -d)
# one file a series (formulation+integrator): "cpu_s error -log10(rtol) res_evals" of its ok runs;
# failed and declined runs named in red on the plot
for c in $(grep -o '^bench=precision case=[^ ]*' "$res/precision.log" | sed 's/.*case=//' | sort -u); do
  mkdir -p "$dat/$c"
  awk -v c="$c" -v d="$dat/$c" '/^bench=precision case=/ {
      delete f
      f["integrator"] = "bdf"
      for (i = 2; i <= NF; i++) { k = $i; sub(/=.*/, "", k); v = $i; sub(/^[^=]*=/, "", v); f[k] = v }
      if (f["case"] != c) next
      s = f["formulation"] "+" f["integrator"]
      if (!(s in seen)) { seen[s] = 1; order[++n] = s }
      if (f["status"] == "ok") {
        e = f["rtol"]; sub(/^1e-0?/, "", e)
        print f["cpu_s"], f["error"], e, f["res_evals"] > (d "/" s)
        ok[s] = 1
      } else if (f["status"] == "failed") bad[s] = bad[s] " " f["rtol"]
      else if (f["status"] == "declined") bad[s] = " declines the scene"
    }
    END {
      for (i = 1; i <= n; i++) {
        s = order[i]
        if (ok[s]) printf "%s ", s > (d "/series")
        if (s in bad) printf "%s%s%s;", (nb++ ? " " : ""), s, (bad[s] ~ /declines/ ? bad[s] : " failed at rtol" bad[s]) > (d "/failed")
      }
    }' "$res/precision.log"
  series=$(cat "$dat/$c/series" 2>/dev/null || true)
  failed=$(cat "$dat/$c/failed" 2>/dev/null || true)
  gnuplot -e "case='$c'; dir='$dat/$c'; series='$series'; failed='$failed'; out='$res/precision_$c.png'" \
    "$root/bench/plot/precision.gp"
done
rm -rf "$dat"
