/* The sparse Gram-matrix rank check (rank_gram.c) against the dense ordered
 * PUTD it replaces on large blocks: on random blocks shaped like mechanisms
 * (each row touches one or two bodies of six speed columns), with rows made
 * dependent on earlier ones up to a perturbation of 1e-12 .. 0.5, both must
 * call the same rows dependent at the monitor's tolerances — except rows whose
 * remaining norm lies within 1e-6 (relative) of the tolerance, where the
 * squared Gram pivots and the Householder norms may round either way.
 *
 *   test_rank_gram */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/putd.h"
#include "linalg/rank_gram.h"
#include "testrand.h"
#include "testutil.h"

/* One random block: nb bodies, nr rows; returns the number of rows compared. */
static int one_block(unsigned long long *seed, int nb, int nr, double tol, double perturb) {
  int n = 6 * nb;
  double *A = calloc((size_t)n * nr, sizeof(double)); /* column i = row i of B */
  int *rb = malloc(sizeof(int) * 2 * (size_t)nr);
  for (int i = 0; i < nr; i++) {
    int b0 = (int)((tu_lcg(seed) + 1) * 0.5 * nb) % nb, b1 = tu_lcg(seed) > -0.6 ? (b0 + 1) % nb : -1;
    if (nb == 1) b1 = -1;
    rb[2 * i] = b0;
    rb[2 * i + 1] = b1;
    int dep = i > 2 && tu_lcg(seed) > 0.3; /* a combination of earlier rows on the same bodies */
    int found = 0;
    if (dep)
      for (int k = i - 1; k >= 0 && found < 2; k--) {
        int ok = 1;
        for (int t = 0; t < 2; t++)
          if (rb[2 * k + t] >= 0 && rb[2 * k + t] != b0 && rb[2 * k + t] != b1) ok = 0;
        if (!ok) continue;
        double c = tu_lcg(seed);
        for (int r = 0; r < n; r++) A[(size_t)i * n + r] += c * A[(size_t)k * n + r];
        found++;
      }
    for (int t = 0; t < 2; t++) {
      int b = rb[2 * i + t];
      if (b < 0) continue;
      for (int c = 0; c < 6; c++) A[(size_t)i * n + 6 * b + c] += (found ? perturb : 1.0) * tu_lcg(seed);
    }
  }
  /* dense ordered PUTD at tol, and at tol(1 +- 1e-6) to find the borderline rows */
  int *dense = malloc(sizeof(int) * (size_t)nr), *lo = malloc(sizeof(int) * (size_t)nr),
      *hi = malloc(sizeof(int) * (size_t)nr), *sparse = malloc(sizeof(int) * (size_t)nr);
  double *work = malloc(sizeof(double) * ks_putd_workspace(n, nr));
  int *iwork = malloc(sizeof(int) * ks_putd_iworkspace(n, nr));
  double tols[3] = {tol, tol * (1 - 1e-6), tol * (1 + 1e-6)};
  int *outs[3] = {dense, lo, hi};
  for (int v = 0; v < 3; v++) {
    ks_putd f;
    ks_putd_options opt = {KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, tols[v]};
    CHECK(ks_putd_factor(&f, n, nr, A, n, &opt, work, iwork) == 0, "putd failed");
    for (int i = 0; i < nr; i++) outs[v][i] = 0;
    for (int i = f.rank; i < nr; i++) outs[v][f.perm[i]] = 1;
  }
  /* the Gram check: G(i, j) = (b_i . b_j) over the shared bodies, rows normalised */
  ks_rank_gram g;
  CHECK(ks_rank_gram_init(&g, nr, rb) == 0, "rank_gram_init failed");
  for (int j = 0; j < nr; j++)
    for (int64_t p = g.Gp[j]; p < g.Gp[j + 1]; p++) {
      int i = g.Gi[p];
      double s = 0, ni = 0, nj = 0;
      for (int r = 0; r < n; r++) {
        s += A[(size_t)i * n + r] * A[(size_t)j * n + r];
        ni += A[(size_t)i * n + r] * A[(size_t)i * n + r];
        nj += A[(size_t)j * n + r] * A[(size_t)j * n + r];
      }
      g.Gx[p] = s / sqrt(ni * nj);
    }
  /* the pattern must hold every nonzero of G */
  for (int j = 0; j < nr; j++)
    for (int i = 0; i <= j; i++) {
      double s = 0;
      for (int r = 0; r < n; r++) s += A[(size_t)i * n + r] * A[(size_t)j * n + r];
      int in = 0;
      for (int64_t p = g.Gp[j]; p < g.Gp[j + 1]; p++) in |= g.Gi[p] == i;
      CHECK(in || s == 0, "G(%d, %d) = %.3g outside the pattern", i, j, s);
    }
  ks_rank_gram_decide(&g, tol, sparse);
  int compared = 0;
  for (int i = 0; i < nr; i++) {
    if (lo[i] != hi[i]) continue; /* borderline at this tolerance */
    compared++;
    CHECK(sparse[i] == dense[i], "row %d of %d (%d bodies, tol %g, perturbation %g): gram %d, putd %d", i, nr,
          nb, tol, perturb, sparse[i], dense[i]);
  }
  ks_rank_gram_free(&g);
  free(A); free(rb); free(dense); free(lo); free(hi); free(sparse); free(work); free(iwork);
  return compared;
}

int main(void) {
  unsigned long long seed = 12345;
  int blocks = 0, rows = 0;
  const double tols[] = {6e-2, 5e-2, 1e-3};
  const double perturbs[] = {1e-12, 1e-6, 1e-3, 4e-2, 0.5};
  const int sizes[][2] = {{1, 4}, {2, 10}, {5, 25}, {12, 60}, {30, 140}};
  for (size_t a = 0; a < sizeof tols / sizeof *tols; a++)
    for (size_t b = 0; b < sizeof perturbs / sizeof *perturbs; b++)
      for (size_t c = 0; c < sizeof sizes / sizeof *sizes; c++)
        for (int rep = 0; rep < 4; rep++) {
          rows += one_block(&seed, sizes[c][0], sizes[c][1], tols[a], perturbs[b]);
          blocks++;
        }
  printf("rank_gram: %d blocks, %d rows decided as the dense ordered PUTD does\n", blocks, rows);
  if (tu_failures) fprintf(stderr, "rank_gram: %d failure(s)\n", tu_failures);
  return tu_failures ? 1 : 0;
}
