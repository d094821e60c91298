/* Conditioning of the joint path's loop-closure rows (lib/src/engine/joint/
 * joint_rank.c): ρ_k of the ordered LDLᵀ of S = A Aᵀ (rows a_k of A in their
 * order) over s0_k = |a_k|² is the squared sine of a_k's angle to the span of
 * the rows before it. Checked against:
 *   gram: modified Gram-Schmidt of random rows (ρ_k = |a_k⊥|² / |a_k|²);
 *   angle: a row at angle θ to the one before it, ρ = sin² θ (closed form),
 *     θ from 1 down to 1e-6; an exactly dependent row gives ρ = 0 and leaves
 *     the later rows' ρ as if it were absent; scale and s0 <= 0 (the
 *     diagonal then) do not change ρ;
 *   weight: ks_jrank_lam_weight = min(1, ρ / rho_lam), 1 before the first
 *     update and when rho_lam <= 0; rho_min and the count of updates.
 *
 *   test_joint_rank gram|angle|weight */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/joint/joint_rank.h"
#include "testrand.h"
#include "testutil.h"

/* S = scale⁻¹ A Aᵀ (nc x nc, column-major) of rows A (nc x n, row-major), and s0 = diag(A Aᵀ). */
static void gram(const double *A, int nc, int n, double scale, double *S, double *s0) {
  for (int i = 0; i < nc; i++)
    for (int j = 0; j < nc; j++) {
      double s = 0;
      for (int k = 0; k < n; k++) s += A[i * n + k] * A[j * n + k];
      S[(size_t)j * nc + i] = s / scale;
      if (i == j && s0) s0[i] = s;
    }
}

/* ρ by modified Gram-Schmidt (twice, for orthogonality to round-off). */
static void gs_rho(const double *A, int nc, int n, double *rho) {
  double *Q = malloc(sizeof(double) * (size_t)(nc * n)), *w = malloc(sizeof(double) * (size_t)n);
  int nq = 0;
  for (int i = 0; i < nc; i++) {
    double a2 = 0;
    for (int k = 0; k < n; k++) a2 += A[i * n + k] * A[i * n + k], w[k] = A[i * n + k];
    for (int pass = 0; pass < 2; pass++)
      for (int j = 0; j < nq; j++) {
        double d = 0;
        for (int k = 0; k < n; k++) d += Q[j * n + k] * w[k];
        for (int k = 0; k < n; k++) w[k] -= d * Q[j * n + k];
      }
    double r2 = 0;
    for (int k = 0; k < n; k++) r2 += w[k] * w[k];
    rho[i] = r2 / a2;
    if (rho[i] > 1e-20) {
      double r = sqrt(r2);
      for (int k = 0; k < n; k++) Q[nq * n + k] = w[k] / r;
      nq++;
    }
  }
  free(Q);
  free(w);
}

/* Random rows, nc <= n: ρ against Gram-Schmidt. Both are backward-stable
 * orthogonalisations of well-conditioned random rows (ρ >= ~1e-2 here):
 * ρ's error ~ n eps / ρ_min ≲ 1e-13; 1e-12. */
static void test_gram(void) {
  tu_rnd_seed(1001);
  for (int trial = 0; trial < 20; trial++) {
    const int n = 3 + trial % 6, nc = 1 + trial % n;
    double *A = malloc(sizeof(double) * (size_t)(nc * n)), *S = malloc(sizeof(double) * (size_t)(nc * nc));
    double *s0 = malloc(sizeof(double) * (size_t)nc), *rho = malloc(sizeof(double) * (size_t)nc);
    for (int k = 0; k < nc * n; k++) A[k] = tu_rnd();
    gram(A, nc, n, 1.0, S, s0);
    gs_rho(A, nc, n, rho);
    ks_jrank R;
    CHECK(!ks_jrank_init(&R, nc), "init");
    ks_jrank_update(&R, S, 1.0, s0);
    double rmin = 1, worst = 0;
    for (int k = 0; k < nc; k++) {
      worst = fmax(worst, fabs(R.rho[k] - rho[k]));
      rmin = fmin(rmin, rho[k]);
      CHECK(fabs(R.rho[k] - rho[k]) < 1e-12, "trial %d (%d rows of %d): ρ_%d %.17g, Gram-Schmidt %.17g", trial, nc, n, k,
            R.rho[k], rho[k]);
    }
    CHECK(fabs(R.rho_min - rmin) < 1e-12, "trial %d: rho_min %.17g, want %.17g", trial, R.rho_min, rmin);
    CHECK(R.checks == 1, "trial %d: checks %ld", trial, R.checks);
    if (trial % 5 == 4) printf("gram: %d rows of %d: |ρ - Gram-Schmidt| %.2e, ρ_min %.3g\n", nc, n, worst, rmin);
    ks_jrank_free(&R);
    free(A); free(S); free(s0); free(rho);
  }
}

/* Closed forms. Row 2 = cos θ a1 + sin θ u (|a1| = |u| = 1, u ⟂ a1): its
 * pivot 1 − cos² θ is formed by cancellation with absolute error ~2 eps, so
 * |ρ − sin² θ| <= 1e-15 (+ the entries' own rounding, ~eps sin² θ). */
static void test_angle(void) {
  const double thetas[] = {1.0, 0.3, 1e-2, 1e-3, 1e-4, 1e-6};
  for (size_t t = 0; t < sizeof thetas / sizeof thetas[0]; t++) {
    const double th = thetas[t], c = cos(th), s = sin(th);
    /* rows in R^4: a1 = e1 (tilted by a fixed rotation in the e1-e3 plane), a2 at θ to it in the
     * a1-e2 plane, a3 = a1 + 2 a2 (dependent), a4 = e4 + a1 / 2: ρ_4 = 1 / (1 + 1/4) = 0.8 */
    const double ca = 0.8, sa = 0.6;
    double A[16] = {ca, 0, sa, 0, c * ca, s, c * sa, 0, 0, 0, 0, 0, 0.5 * ca, 0, 0.5 * sa, 1};
    for (int k = 0; k < 4; k++) A[8 + k] = A[k] + 2 * A[4 + k];
    double S[16], s0[4], Sd[16], z[4] = {0, 0, 0, 0};
    ks_jrank R;
    ks_jrank_init(&R, 4);
    for (int variant = 0; variant < 3; variant++) {
      /* 0: scale 1 with s0; 1: S / 8 with scale 8 (ρ = scale d / s0); 2: s0 = 0 (the diagonal is used) */
      double scale = variant == 1 ? 8.0 : 1.0;
      gram(A, 4, 4, scale, S, s0);
      memcpy(Sd, S, sizeof S);
      ks_jrank_update(&R, S, scale, variant == 2 ? z : s0);
      CHECK(!memcmp(S, Sd, sizeof S), "θ %g: S modified", th);
      const double want[4] = {1.0, s * s, 0.0, 0.8};
      for (int k = 0; k < 4; k++) {
        double tol = k == 1 ? 1e-15 + 4e-16 * s * s : 1e-14;
        CHECK(fabs(R.rho[k] - want[k]) <= tol, "θ %g variant %d: ρ_%d %.17g, want %.17g (diff %.3g)", th, variant, k,
              R.rho[k], want[k], R.rho[k] - want[k]);
        CHECK(R.rho[k] >= 0 && R.rho[k] <= 1, "θ %g: ρ_%d = %g outside [0, 1]", th, k, R.rho[k]);
      }
      CHECK(R.rho_min == fmin(R.rho[1], R.rho[2]), "θ %g: rho_min %g", th, R.rho_min);
    }
    printf("angle θ %-6g: ρ_2 %.17g (sin² θ %.17g), dependent ρ_3 %.3g, ρ_4 %.17g\n", th, R.rho[1], s * s, R.rho[2],
           R.rho[3]);
    CHECK(R.checks == 3, "checks %ld", R.checks);
    ks_jrank_free(&R);
  }
  ks_jrank R0; /* no rows */
  CHECK(!ks_jrank_init(&R0, 0), "init 0");
  ks_jrank_update(&R0, NULL, 1.0, NULL);
  CHECK(R0.rho_min == 1 && R0.checks == 0, "no rows: rho_min %g, checks %ld", R0.rho_min, R0.checks);
  ks_jrank_free(&R0);
}

/* The λ weight factor (exact arithmetic: one division). */
static void test_weight(void) {
  ks_jrank R;
  ks_jrank_init(&R, 3);
  for (int k = 0; k < 3; k++) CHECK(ks_jrank_lam_weight(&R, k) == 1, "before the first update: weight %g", ks_jrank_lam_weight(&R, k));
  CHECK(R.rho_min == 1, "rho_min before the first update %g", R.rho_min);
  /* S = diag(1, 1e-6, 0.5) with s0 = (1, 1, 1): ρ = (1, 1e-6, 0.5) */
  const double S[9] = {1, 0, 0, 0, 1e-6, 0, 0, 0, 0.5}, s0[3] = {1, 1, 1};
  ks_jrank_update(&R, S, 1.0, s0);
  R.rho_lam = 0.01;
  CHECK(ks_jrank_lam_weight(&R, 0) == 1, "ρ 1: weight %g", ks_jrank_lam_weight(&R, 0));
  CHECK(ks_jrank_lam_weight(&R, 1) == 1e-6 / 0.01, "ρ 1e-6: weight %.17g, want %.17g", ks_jrank_lam_weight(&R, 1), 1e-6 / 0.01);
  CHECK(ks_jrank_lam_weight(&R, 2) == 1, "ρ 0.5: weight %g", ks_jrank_lam_weight(&R, 2));
  CHECK(R.rho_min == 1e-6, "rho_min %.17g", R.rho_min);
  R.rho_lam = 0.6;
  CHECK(ks_jrank_lam_weight(&R, 2) == 0.5 / 0.6, "ρ 0.5, rho_lam 0.6: weight %.17g", ks_jrank_lam_weight(&R, 2));
  R.rho_lam = 0;
  CHECK(ks_jrank_lam_weight(&R, 1) == 1, "rho_lam 0: weight %g", ks_jrank_lam_weight(&R, 1));
  ks_jrank_free(&R);
  ks_jrank_init(&R, 1);
  printf("weight: default rho_lam %g\n", R.rho_lam);
  CHECK(R.rho_lam > 0 && R.rho_lam < 1, "default rho_lam %g", R.rho_lam);
  ks_jrank_free(&R);
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: test_joint_rank gram|angle|weight\n");
    return 2;
  }
  if (!strcmp(argv[1], "gram")) test_gram();
  else if (!strcmp(argv[1], "angle")) test_angle();
  else if (!strcmp(argv[1], "weight")) test_weight();
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("joint_rank");
}
