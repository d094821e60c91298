#!/bin/sh
# Medians per variant of a bench/peers/factors.sh log (in-process repeats split
# into the first run, round=0, and the later ones):
#   bench/peers/factors_summary.sh LOG
awk '
function kv(k,   i, n, a) { n = split($0, a, " "); for (i = 1; i <= n; i++) if (index(a[i], k "=") == 1) return substr(a[i], length(k) + 2); return "" }
function med(arr, k, m,   i, j, t, v) { for (i = 1; i <= m; i++) v[i] = arr[k, i]
  for (i = 2; i <= m; i++) { t = v[i]; for (j = i - 1; j >= 1 && v[j] > t; j--) v[j + 1] = v[j]; v[j + 1] = t }
  return m % 2 ? v[(m + 1) / 2] : 0.5 * (v[m / 2] + v[m / 2 + 1]) }
/^#/ { print; next }
{
  v = kv("variant"); rd = kv("round"); nn = kv("n")
  if (v ~ /_x[0-9]+$/) v = v (rd == "0" ? ":first" : ":later")
  v = nn " " v
  if (!(v in n)) order[++nv] = v
  j = ++n[v]; w[v, j] = kv("wall_s"); c[v, j] = kv("cpu_s"); ld[v, j] = kv("load"); st[v] = kv("steps")
  re[v] = kv("realizations"); mf[v] = kv("minflt")
}
END {
  printf "| N | variant | runs | wall s | cpu s | cpu / copy_of_peer | steps | realizations | minor faults (last run) | load (median) |\n|---|---|---|---|---|---|---|---|---|---|\n"
  for (i = 1; i <= nv; i++) { v = order[i]; split(v, vv, " "); base = vv[1] " copy_of_peer"
    bc = med(c, base, n[base])
    printf "| %s | %s | %d | %.4f | %.4f | %.3f | %s | %s | %s | %.2f |\n", vv[1], vv[2], n[v], med(w, v, n[v]), med(c, v, n[v]), med(c, v, n[v]) / bc, st[v], re[v], mf[v], med(ld, v, n[v]) }
}' "$1"
