#!/bin/sh
# Many loops (issue 15): the loop generators through --formulation reduced,
# maximal and joint (where its dense closure Jacobian fits), beside the
# loop-free scene of the same number of bodies (planar ones against gen chain,
# the rope ladder against gen rope), whole `kanesim run` processes over T_END
# simulated seconds with one output row at the end, ROUNDS rounds; per case
# the medians of stat.wall_s (integration), the process's wall time and peak
# RSS (/usr/bin/time), and stat.steps.
#   bench/run_reduced.sh KANESIM [N_LADDER N_FOURBARS N_ROPELADDER T_END ROUNDS INTEGRATOR]
#   defaults: 10000 10000 3333 0.05 3 bdf   (about 10 minutes)
# One line per case:
#   case=ladder:n=10000 formulation=reduced bodies=30000 steps=46 wall_s=2.5 process_s=5.1
#   rss_kb=339000 us_per_step_body=1.8 kb_per_body=11.3
set -eu
K=$1
NL=${2:-10000}; NF=${3:-10000}; NR=${4:-3333}; T=${5:-0.05}; R=${6:-3}; I=${7:-bdf}
log=$(mktemp)
err=$(mktemp)
trap 'rm -f "$log" "$err"' EXIT
# scene, bodies, formulations
cases="ladder:n=$NL $((3 * NL)) reduced maximal
chain:n=$((3 * NL)) $((3 * NL)) auto
fourbars:n=$NF $((2 * NF + 1)) reduced maximal
chain:n=$((2 * NF + 1)) $((2 * NF + 1)) auto
ropeladder:n=$NR $((3 * NR)) reduced maximal
rope:n=$((3 * NR)) $((3 * NR)) auto"
r=1
while [ "$r" -le "$R" ]; do
  echo "$cases" | while read -r scene bodies forms; do
    for f in $forms; do
      /usr/bin/time -f "rss_kb=%M process_s=%e" "$K" run "gen:$scene" --formulation "$f" --integrator "$I" \
        --t-end "$T" --dt-out "$T" -o /dev/null --stats 2>"$err" || true
      steps=$(sed -n 's/^stat.steps=//p' "$err")
      wall=$(sed -n 's/^stat.wall_s=//p' "$err")
      used=$(sed -n 's/^stat.formulation=//p' "$err")
      rss=$(sed -n 's/.*rss_kb=\([0-9]*\).*/\1/p' "$err")
      proc=$(sed -n 's/.*process_s=\([0-9.]*\).*/\1/p' "$err")
      [ -n "$steps" ] && echo "$scene $used $bodies $steps $wall $proc $rss" >>"$log"
    done
  done
  r=$((r + 1))
done
# medians per (scene, formulation)
sort -k1,1 -k2,2 "$log" | awk '
  function med(a, n,   i, j, t) { for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
                                  return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
  function flush() { if (key == "") return
    printf "case=%s formulation=%s bodies=%d steps=%d wall_s=%.4g process_s=%.4g rss_kb=%d us_per_step_body=%.4g kb_per_body=%.3g\n",
           sc, fo, nb, med(st, n), med(wa, n), med(pr, n), med(rs, n), 1e6 * med(wa, n) / med(st, n) / nb, med(rs, n) / nb }
  { k = $1 " " $2; if (k != key) { flush(); key = k; n = 0; sc = $1; fo = $2; nb = $3 }
    n++; st[n] = $4; wa[n] = $5; pr[n] = $6; rs[n] = $7 }
  END { flush() }'
