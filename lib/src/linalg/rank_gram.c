/* Ordered rank decisions through the Gram matrix's Cholesky factor (see rank_gram.h). */
#include "linalg/rank_gram.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/status.h"

/* Rows of the pattern of row k of L (the etree reach of G(:, k)) into
 * stack[top .. n-1], in topological order; returns top. */
static int ereach(const ks_rank_gram *g, int k, int *stack, int *mark) {
  int top = g->n;
  mark[k] = k;
  for (int64_t p = g->Gp[k]; p < g->Gp[k + 1]; p++) {
    int i = g->Gi[p], len = 0;
    if (i >= k) continue;
    for (; mark[i] != k; i = g->parent[i]) {
      stack[len++] = i;
      mark[i] = k;
    }
    while (len > 0) stack[--top] = stack[--len];
  }
  return top;
}

/* G's upper pattern: for each row j the rows i <= j that share a body with it. */
static int build_pattern(ks_rank_gram *g, const int *rb) {
  int n = g->n, nbody = 0;
  for (int i = 0; i < 2 * n; i++)
    if (rb[i] + 1 > nbody) nbody = rb[i] + 1;
  int *badr = calloc((size_t)nbody + 1, sizeof(int)), *brow = malloc(sizeof(int) * (2 * (size_t)n + 1));
  int *mark = g->mark;
  if (!badr || !brow) {
    free(badr);
    free(brow);
    return KS_ERR_MEMORY;
  }
  for (int i = 0; i < 2 * n; i++)
    if (rb[i] >= 0 && !(i % 2 && rb[i] == rb[i - 1])) badr[rb[i] + 1]++;
  for (int b = 0; b < nbody; b++) badr[b + 1] += badr[b];
  int *bfill = calloc((size_t)nbody + 1, sizeof(int));
  if (!bfill) {
    free(badr);
    free(brow);
    return KS_ERR_MEMORY;
  }
  for (int i = 0; i < 2 * n; i++)
    if (rb[i] >= 0 && !(i % 2 && rb[i] == rb[i - 1])) brow[badr[rb[i]] + bfill[rb[i]]++] = i / 2;
  free(bfill);
  /* two passes: count, then fill */
  for (int pass = 0; pass < 2; pass++) {
    int64_t nz = 0;
    for (int j = 0; j < n; j++) mark[j] = -1;
    for (int j = 0; j < n; j++) {
      if (pass) g->Gp[j] = nz;
      mark[j] = j; /* the diagonal goes last */
      for (int s = 0; s < 2; s++) {
        int b = rb[2 * j + s];
        if (b < 0) continue;
        for (int q = badr[b]; q < badr[b + 1]; q++) {
          int i = brow[q];
          if (i > j || mark[i] == j) continue;
          mark[i] = j;
          if (pass) g->Gi[nz] = i;
          nz++;
        }
      }
      if (pass) g->Gi[nz] = j;
      nz++;
    }
    if (!pass) {
      g->Gi = malloc(sizeof(int) * (size_t)nz);
      g->Gx = malloc(sizeof(double) * (size_t)nz);
      if (!g->Gi || !g->Gx) {
        free(badr);
        free(brow);
        return KS_ERR_MEMORY;
      }
    } else {
      g->Gp[n] = nz;
    }
  }
  free(badr);
  free(brow);
  return 0;
}

/* Elimination tree of G (upper pattern by columns), with path compression. */
static void etree(ks_rank_gram *g) {
  int *ancestor = g->stack;
  for (int k = 0; k < g->n; k++) {
    g->parent[k] = -1;
    ancestor[k] = -1;
    for (int64_t p = g->Gp[k]; p < g->Gp[k + 1]; p++) {
      int i = g->Gi[p];
      while (i != -1 && i < k) {
        int next = ancestor[i];
        ancestor[i] = k;
        if (next == -1) g->parent[i] = k;
        i = next;
      }
    }
  }
}

/* Build G's pattern, its elimination tree and L's pattern. */
int ks_rank_gram_init(ks_rank_gram *g, int n, const int *rb) {
  memset(g, 0, sizeof *g);
  g->n = n;
  size_t sn = (size_t)n + 1;
  g->Gp = malloc(sizeof(int64_t) * sn);
  g->parent = malloc(sizeof(int) * sn);
  g->Lp = calloc(sn, sizeof(int64_t));
  g->Lfill = malloc(sizeof(int64_t) * sn);
  g->Ldiag = malloc(sizeof(double) * sn);
  g->x = calloc(sn, sizeof(double));
  g->stack = malloc(sizeof(int) * sn);
  g->mark = malloc(sizeof(int) * sn);
  if (!g->Gp || !g->parent || !g->Lp || !g->Lfill || !g->Ldiag || !g->x || !g->stack || !g->mark)
    return KS_ERR_MEMORY;
  if (build_pattern(g, rb)) return KS_ERR_MEMORY;
  etree(g);
  /* column counts of L: row k's pattern adds one entry to each column it
   * reaches. Counting stops past the affordable fill: then L is never stored
   * (Lp[n] says how much was counted, ks_rank_gram_affordable is false and
   * ks_rank_gram_decide must not be called). Counting a ladder's whole fill
   * took minutes at 3000 rungs and storing it ran out of 24 GB at 33333. */
  int64_t limit = (int64_t)KS_RANK_GRAM_MAX_FILL * n, counted = 0;
  for (int k = 0; k < n; k++) g->mark[k] = -1;
  for (int k = 0; k < n && counted <= limit; k++) {
    int top = ereach(g, k, g->stack, g->mark);
    counted += n - top;
    for (int t = top; t < n; t++) g->Lp[g->stack[t] + 1]++;
  }
  if (counted > limit) {
    g->Lp[n] = counted;
    return 0;
  }
  for (int k = 0; k < n; k++) g->Lp[k + 1] += g->Lp[k];
  size_t nl = (size_t)g->Lp[n] + 1;
  g->Li = malloc(sizeof(int) * nl);
  g->Lx = malloc(sizeof(double) * nl);
  if (!g->Li || !g->Lx) return KS_ERR_MEMORY;
  return 0;
}

/* Whether a per-step decision is affordable (see rank_gram.h). */
int ks_rank_gram_affordable(const ks_rank_gram *g) {
  return g->Lp[g->n] <= (int64_t)KS_RANK_GRAM_MAX_FILL * g->n;
}

/* G's values over the bodies the rows share (see rank_gram.h). */
void ks_rank_gram_fill(ks_rank_gram *g, const double *rv, int w,
                       void (*bodies)(const void *ctx, int i, int b[2]), const void *ctx) {
  for (int jr = 0; jr < g->n; jr++) {
    int bj[2];
    bodies(ctx, jr, bj);
    for (int64_t p = g->Gp[jr]; p < g->Gp[jr + 1]; p++) {
      int ir = g->Gi[p], bi[2];
      bodies(ctx, ir, bi);
      double sum = 0;
      for (int si = 0; si < 2; si++)
        for (int sj = 0; sj < 2; sj++)
          if (bi[si] >= 0 && bi[si] == bj[sj])
            for (int c = 0; c < w; c++) sum += rv[2 * w * ir + w * si + c] * rv[2 * w * jr + w * sj + c];
      g->Gx[p] = sum;
    }
  }
}

/* Up-looking Cholesky of G in row order, leaving out the dependent rows. */
int ks_rank_gram_decide(ks_rank_gram *g, double tol, int *dependent) {
  if (!g->Li) return -1; /* not affordable: L was never stored */
  int n = g->n, rank = 0;
  double tol2 = tol * tol;
  for (int k = 0; k < n; k++) {
    g->Lfill[k] = g->Lp[k];
    g->mark[k] = -1;
  }
  for (int k = 0; k < n; k++) {
    int top = ereach(g, k, g->stack, g->mark);
    double gkk = 0;
    for (int64_t p = g->Gp[k]; p < g->Gp[k + 1]; p++) {
      if (g->Gi[p] == k)
        gkk = g->Gx[p];
      else
        g->x[g->Gi[p]] = g->Gx[p];
    }
    double d = gkk;
    for (int t = top; t < n; t++) { /* solve L(0:k-1, 0:k-1) l = G(0:k-1, k) */
      int j = g->stack[t];
      double lkj = g->Ldiag[j] > 0 ? g->x[j] / g->Ldiag[j] : 0.0;
      g->x[j] = 0;
      for (int64_t p = g->Lp[j]; p < g->Lfill[j]; p++) g->x[g->Li[p]] -= g->Lx[p] * lkj;
      d -= lkj * lkj;
      g->Li[g->Lfill[j]] = k;
      g->Lx[g->Lfill[j]++] = lkj;
    }
    int dep = !(gkk > 0) || d <= tol2 * gkk;
    dependent[k] = dep;
    g->Ldiag[k] = dep ? 0.0 : sqrt(d);
    rank += !dep;
  }
  return rank;
}

/* Free. */
void ks_rank_gram_free(ks_rank_gram *g) {
  free(g->Gp); free(g->Gi); free(g->Gx); free(g->parent); free(g->Lp); free(g->Li); free(g->Lx);
  free(g->Lfill); free(g->Ldiag); free(g->x); free(g->stack); free(g->mark);
  memset(g, 0, sizeof *g);
}
