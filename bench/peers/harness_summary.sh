#!/bin/sh
# Medians of a bench/peers/harness.sh log: one row per program and setting,
# then the fastest setting (median CPU) with tip error <= 1e-6 of each class
# (kanesim bdf / erk at atol 1e-8 and atol = rtol; Simbody at its best; the
# independent harness) and the ratios against Simbody at its best.
#   bench/peers/harness_summary.sh LOG...
awk '
function kv(k,   i, n, a) { n = split($0, a, " "); for (i = 1; i <= n; i++) if (index(a[i], k "=") == 1) return substr(a[i], length(k) + 2); return "" }
function med(arr, k, m,   i, j, t, v) { for (i = 1; i <= m; i++) v[i] = arr[k, i]
  for (i = 2; i <= m; i++) { t = v[i]; for (j = i - 1; j >= 1 && v[j] > t; j--) v[j + 1] = v[j]; v[j + 1] = t }
  return m % 2 ? v[(m + 1) / 2] : 0.5 * (v[m / 2] + v[m / 2 + 1]) }
/^#/ { print "    " substr($0, 3); next }
{
  p = kv("peer"); s = kv("setting"); nn = kv("n"); k = nn SUBSEP p SUBSEP s
  if (kv("wall_s") == "") next
  if (!(k in n)) { order[++no] = k
    if (p == "kanesim_process") { split(s, a, ":"); cls[k] = "kanesim " a[1] ", atol " (a[3] == "rtol" ? "= rtol" : a[3]) }
    else cls[k] = p == "simbody_best" ? "Simbody RK-Merson, at its best (peer_simbody)" : "Simbody RK-Merson, independent harness (simbody_plain)"
  }
  j = ++n[k]; w[k, j] = kv("wall_s"); c[k, j] = kv("cpu_s"); ld[k, j] = kv("load"); iw[k, j] = kv("integration_wall_s")
  e[k] = kv("err"); st[k] = kv("steps"); ev[k] = kv("evals")
}
END {
  print ""
  print "| N | program | setting | wall s | cpu s | tip error | steps | evaluations | runs | load |"
  print "|---|---|---|---|---|---|---|---|---|---|"
  for (i = 1; i <= no; i++) { k = order[i]; split(k, kk, SUBSEP)
    mw[k] = med(w, k, n[k]); mc[k] = med(c, k, n[k])
    printf "| %s | %s | %s | %.4f | %.4f | %s | %s | %s | %d | %.2f |\n", kk[1], kk[2], kk[3], mw[k], mc[k], e[k], st[k], ev[k], n[k], med(ld, k, n[k])
    if (e[k] + 0 <= 1e-6) { b = kk[1] SUBSEP cls[k]
      if (!(b in best) || mc[k] < mc[best[b]]) best[b] = k
      if (!(b in seenb)) { seenb[b] = 1; border[++nb] = b } } }
  print ""
  print "Fastest setting with tip error <= 1e-6 (median cpu), ratio = Simbody at its best / this (> 1: faster than Simbody):"
  print ""
  print "| N | class | setting | wall s | cpu s | tip error | steps | evaluations | ratio wall | ratio cpu |"
  print "|---|---|---|---|---|---|---|---|---|---|"
  for (i = 1; i <= nb; i++) { b = border[i]; split(b, bb, SUBSEP); k = best[b]; split(k, kk, SUBSEP)
    r = bb[1] SUBSEP "Simbody RK-Merson, at its best (peer_simbody)"
    rw = (r in best) ? sprintf("%.2f", mw[best[r]] / mw[k]) : "—"; rc = (r in best) ? sprintf("%.2f", mc[best[r]] / mc[k]) : "—"
    printf "| %s | %s | %s | %.4f | %.4f | %s | %s | %s | %s | %s |\n", bb[1], bb[2], kk[3], mw[k], mc[k], e[k], st[k], ev[k], rw, rc }
}' "$@"
