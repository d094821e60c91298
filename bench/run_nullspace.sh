#!/bin/sh
# Complements side by side (issue #5): build bench_nullspace, run it, write
# bench/results/nullspace.log (machine-readable lines) and nullspace.md
# (nullspace_notes.md, then the tables made from the log).
#   bench/run_nullspace.sh [BUILD_DIR] [--reps N]
# TABLE_ONLY=1 remakes nullspace.md from the existing log.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
[ $# -gt 0 ] && shift
res=$root/bench/results
if [ "${TABLE_ONLY:-0}" = 0 ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  make -C "$build" -j2 bench_nullspace >/dev/null
  "$build/bench/bench_nullspace" "$root/apps/scenes" --reps 9 "$@" | tee "$res/nullspace.log"
fi
methods="putd_seed putd_stable eig svd lu qr qrp"
# table KEY TITLE FORMAT: one row per matrix, one column per method
table() {
  echo "### $2"
  echo
  printf '| matrix (m x n, rank) |'; for x in $methods; do printf ' %s |' "$x"; done; echo
  printf '|---|'; for x in $methods; do printf -- '---|'; done; echo
  awk -v key="$1" -v fmt="$3" -v methods="$methods" '
    /^bench=nullspace / && !/status=/ {
      for (i = 2; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
      mat = f["matrix"]
      if (!(mat in seen)) { seen[mat] = 1; order[++nm] = mat; desc[mat] = f["m"] "x" f["n"] ", " f["rank"] }
      v = f[key]
      if (key == "median_s") v = sprintf(fmt, 1e6 * v)
      else if (key == "ncol") v = (f["ncol"] == f["nullity"]) ? f["ncol"] : "**" f["ncol"] "** (" f["nullity"] ")"
      else v = sprintf(fmt, v)
      cell[mat, f["method"]] = v
    }
    END {
      n = split(methods, ms, " ")
      for (k = 1; k <= nm; k++) {
        mat = order[k]; line = "| " mat " (" desc[mat] ") |"
        for (j = 1; j <= n; j++) line = line " " cell[mat, ms[j]] " |"
        print line
      }
    }' "$res/nullspace.log"
  echo
}
{
  [ -f "$res/nullspace_notes.md" ] && cat "$res/nullspace_notes.md" && echo
  echo "## Tables (from nullspace.log)"
  echo
  table median_s "Time to form the complement (µs, median; input copy included)" "%.2f"
  table ncol "Columns of the complement (bold: not the nullity, which is in brackets)" "%s"
  table bc "max_k ‖B c_k‖ / (‖B‖_F ‖c_k‖)" "%.1e"
  table orth "max |CᵀC − I| (LU's complement is not orthonormal by construction)" "%.1e"
  echo "### Rhombic linkage in the reduced form G v̇ = R, RK4, error of θ against eq. 83 over [0, 1] s"
  echo
  echo "| θ0 (deg) | method | h (s) | max error of θ (rad) | final position residual | wall (s) |"
  echo "|---|---|---|---|---|---|"
  grep '^bench=nullspace_sim' "$res/nullspace.log" |
    sed 's/.*theta0_deg=\([^ ]*\) method=\([^ ]*\) h=\([^ ]*\) status=ok error=\([^ ]*\) drift=\([^ ]*\) wall_s=\([^ ]*\).*/| \1 | \2 | \3 | \4 | \5 | \6 |/;s/.*theta0_deg=\([^ ]*\) method=\([^ ]*\) h=\([^ ]*\) status=failed.*/| \1 | \2 | \3 | failed | | |/'
  echo
  echo "### The scene's 3-D model (rhombic_linkage.json, 18 speeds), C from all 20 rows of its loop block (rank 17), RK4"
  echo
  echo "| method | h (s) | max error of θ (rad) | final position violation | wall (s) |"
  echo "|---|---|---|---|---|"
  grep '^bench=nullspace_sim3d' "$res/nullspace.log" |
    sed 's/.*method=\([^ ]*\) h=\([^ ]*\) status=ok error=\([^ ]*\) drift=\([^ ]*\) wall_s=\([^ ]*\).*/| \1 | \2 | \3 | \4 | \5 |/;s/.*method=\([^ ]*\) h=\([^ ]*\) status=failed reason="\(.*\)"/| \1 | \2 | failed: \3 | | |/'
} > "$res/nullspace.md"
