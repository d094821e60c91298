/* Tests of the PUTD kernel (lib/src/putd.c), LAPACK as the oracle.
 *
 * Usage: test_putd CASE   (paper, identities, lapack_qr, random_stable, svd_oracle, rank,
 *                          multipliers, cancellation, workspace; "all" runs every case)
 *
 * Norms: the bounds on B·C and CᵀC − I are 2-norms (largest singular value, from
 * dgesvd), ‖B·C‖₂ ≤ 10·n·ε·‖B‖₂ and ‖CᵀC − I‖₂ ≤ 10·n·ε with n the number of
 * columns of B; the Frobenius values are printed beside them.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/putd.h"
#include "kanesim/status.h"
#include "testrand.h"

#define KS_PI 3.14159265358979323846

/* LAPACK (Fortran interface; hidden string lengths at the end). */
void dgesvd_(const char *jobu, const char *jobvt, const int *m, const int *n, double *a,
             const int *lda, double *s, double *u, const int *ldu, double *vt, const int *ldvt,
             double *work, const int *lwork, int *info, size_t ljobu, size_t ljobvt);
void dgeqrf_(const int *m, const int *n, double *a, const int *lda, double *tau, double *work,
             const int *lwork, int *info);

static int g_fail = 0;  /* failed checks in this run */
static int g_checks = 0; /* checks made */

/* Record one check; print where it failed. */
static int check_at(int ok, const char *file, int line, const char *what) {
  g_checks++;
  if (!ok) {
    g_fail++;
    fprintf(stderr, "FAIL %s:%d: %s\n", file, line, what);
  }
  return ok;
}
#define CHECK(cond) check_at((cond) ? 1 : 0, __FILE__, __LINE__, #cond)
/* A check with a formatted explanation printed on failure. */
#define CHECKF(cond, ...)                                      \
  do {                                                         \
    if (!check_at((cond) ? 1 : 0, __FILE__, __LINE__, #cond)) { \
      fprintf(stderr, "    ");                                 \
      fprintf(stderr, __VA_ARGS__);                            \
      fputc('\n', stderr);                                     \
    }                                                          \
  } while (0)

/* ---------------------------------------------------------------- random numbers */

static uint64_t g_rng = 0x9e3779b97f4a7c15ull; /* splitmix64 state */

/* Next 64 random bits (splitmix64). */
static uint64_t rng_next(void) { return tu_splitmix64(&g_rng); }

/* Uniform in [0, 1). */
static double rng_unif(void) { return (double)(rng_next() >> 11) * 0x1.0p-53; }

/* Uniform integer in [lo, hi]. */
static int rng_int(int lo, int hi) { return lo + (int)(rng_next() % (uint64_t)(hi - lo + 1)); }

/* Standard normal (Box–Muller). */
static double rng_gauss(void) {
  double u1 = rng_unif(), u2 = rng_unif();
  if (u1 < 1e-300) u1 = 1e-300;
  return sqrt(-2.0 * log(u1)) * cos(2.0 * KS_PI * u2);
}

/* ---------------------------------------------------------------- dense helpers */
/* Matrices are column-major. B (m x n) is stored row-major, i.e. as A = Bᵀ (n x m, ld n):
 * B(i, j) = A[i*n + j]. */

/* Allocate n doubles (zeroed) or abort the test program. */
static double *dalloc(size_t n) {
  double *p = calloc(n ? n : 1, sizeof(double));
  if (!p) {
    fprintf(stderr, "out of memory\n");
    exit(2);
  }
  return p;
}

/* Frobenius norm of a rows x cols matrix (ld rows), scaled against overflow and underflow. */
static double norm_fro(const double *a, int rows, int cols) {
  size_t len = (size_t)rows * (size_t)cols;
  double big = 0.0, s = 0.0;
  for (size_t i = 0; i < len; i++) big = fmax(big, fabs(a[i]));
  if (big == 0.0) return 0.0;
  for (size_t i = 0; i < len; i++) s += (a[i] / big) * (a[i] / big);
  return big * sqrt(s);
}

/* 2-norm (largest singular value) of a rows x cols matrix (ld rows), by dgesvd. */
static double norm_two(const double *a, int rows, int cols) {
  if (rows == 0 || cols == 0) return 0.0;
  int mn = rows < cols ? rows : cols, info = 0, lwork = -1, one = 1;
  double *c = dalloc((size_t)rows * (size_t)cols), *s = dalloc((size_t)mn), q = 0.0, dummy = 0.0;
  memcpy(c, a, sizeof(double) * (size_t)rows * (size_t)cols);
  dgesvd_("N", "N", &rows, &cols, c, &rows, s, &dummy, &one, &dummy, &one, &q, &lwork, &info, 1, 1);
  lwork = (int)q;
  double *w = dalloc((size_t)lwork);
  dgesvd_("N", "N", &rows, &cols, c, &rows, s, &dummy, &one, &dummy, &one, w, &lwork, &info, 1, 1);
  double r = info == 0 ? s[0] : NAN;
  free(c), free(s), free(w);
  return r;
}

/* SVD of B (m x n, stored as A = Bᵀ): singular values s (min(m,n)) and Vᵀ (n x n, ld n). */
static int svd_b(const double *A, int m, int n, double *s, double *vt, double *u) {
  /* dgesvd wants B column-major (ld m): transpose A. */
  double *b = dalloc((size_t)m * (size_t)n), q = 0.0;
  for (int i = 0; i < m; i++)
    for (int j = 0; j < n; j++) b[(size_t)j * (size_t)m + i] = A[(size_t)i * (size_t)n + j];
  int info = 0, lwork = -1, ldu = m > 0 ? m : 1;
  dgesvd_("A", "A", &m, &n, b, &m, s, u, &ldu, vt, &n, &q, &lwork, &info, 1, 1);
  lwork = (int)q;
  double *w = dalloc((size_t)lwork);
  dgesvd_("A", "A", &m, &n, b, &m, s, u, &ldu, vt, &n, w, &lwork, &info, 1, 1);
  free(b), free(w);
  return info;
}

/* P = B C (m x k, ld m) for B stored as A (n x m, ld n) and C (n x k, ld n). */
static void mul_bc(double *P, const double *A, int m, int n, const double *C, int k) {
  for (int j = 0; j < k; j++)
    for (int i = 0; i < m; i++) {
      double s = 0.0;
      const double *bi = A + (size_t)i * (size_t)n, *cj = C + (size_t)j * (size_t)n;
      for (int l = 0; l < n; l++) s += bi[l] * cj[l];
      P[(size_t)j * (size_t)m + i] = s;
    }
}

/* G = CᵀC − I (k x k) for C (n x k, ld n). */
static void gram_minus_i(double *G, const double *C, int n, int k) {
  for (int j = 0; j < k; j++)
    for (int i = 0; i < k; i++) {
      double s = 0.0;
      for (int l = 0; l < n; l++) s += C[(size_t)i * (size_t)n + l] * C[(size_t)j * (size_t)n + l];
      G[(size_t)j * (size_t)k + i] = s - (i == j ? 1.0 : 0.0);
    }
}

/* ---------------------------------------------------------------- factor with canaries */

#define CANARY 64
static const double DCANARY = -123456.789;
static const int ICANARY = -987654;

/* A factorisation with its own (canary-guarded) workspace. */
typedef struct {
  ks_putd f;
  double *work;
  int *iwork;
  size_t nw, niw;
} fac;

/* Factor A (n x m, ld n) into F with exactly sized, guarded workspace. Returns the status. */
static int fac_run(fac *F, const double *A, int n, int m, ks_putd_variant v, ks_putd_pivot p,
                   double tol) {
  F->nw = ks_putd_workspace(n, m);
  F->niw = ks_putd_iworkspace(n, m);
  F->work = dalloc(F->nw + 2 * CANARY);
  F->iwork = malloc(sizeof(int) * (F->niw + 2 * CANARY));
  if (!F->iwork) exit(2);
  for (size_t i = 0; i < F->nw + 2 * CANARY; i++) F->work[i] = DCANARY;
  for (size_t i = 0; i < F->niw + 2 * CANARY; i++) F->iwork[i] = ICANARY;
  ks_putd_options o = {v, p, tol};
  return ks_putd_factor(&F->f, n, m, A, n > 0 ? n : 1, &o, F->work + CANARY, F->iwork + CANARY);
}

/* True if the canaries around F's workspace are intact. */
static int fac_canaries_ok(const fac *F) {
  for (size_t i = 0; i < CANARY; i++) {
    if (F->work[i] != DCANARY || F->work[CANARY + F->nw + i] != DCANARY) return 0;
    if (F->iwork[i] != ICANARY || F->iwork[CANARY + F->niw + i] != ICANARY) return 0;
  }
  return 1;
}

/* Release F's workspace. */
static void fac_free(fac *F) {
  free(F->work);
  free(F->iwork);
  F->work = NULL;
  F->iwork = NULL;
}

/* The complement of a factorisation, newly allocated (n x (n - rank)). */
static double *complement_of(const ks_putd *f) {
  double *C = dalloc((size_t)f->n * (size_t)(f->n - f->rank));
  ks_putd_complement(f, C, f->n);
  return C;
}

/* ---------------------------------------------------------------- case: paper */

/* True if |a - b| rounds away at 4 decimals (half a unit of the 4th decimal, plus slack). */
static int near4(double a, double b) { return fabs(a - b) <= 0.5e-4 + 1e-9; }

/* Paper example 1 (eq. 60–65): the seed variant reproduces H1, H2, HᵀD₂ and H Bᵀ. */
static void case_paper(void) {
  const double A[6] = {0.5, 0.866, 0.866, 0.866, -1.5, -0.5}; /* B row-major = Bᵀ */
  const double H1p[9] = {0.3780, 0.6547, 0.6547, 0.6547, 0.3110, -0.6890,
                         0.6547, -0.6890, 0.3110}; /* eq. (63), (2,3) misprint corrected */
  const double H2p[9] = {1, 0, 0, 0, 0.2943, 0.9557, 0, 0.9557, -0.2943}; /* eq. (64) */
  const double Cp[3] = {0.4330, 0.5000, -0.7500};                         /* eq. (65) */
  const double HBt[6] = {1.3229, 0, 0, -0.9820, 1.5118, 0};               /* H Bᵀ, col-major */
  fac F;
  CHECK(fac_run(&F, A, 3, 2, KS_PUTD_SEED, KS_PUTD_PIVOT_NONE, 0.0) == 0);
  CHECK(F.f.rank == 2);
  double H[9];
  ks_putd_reflection(&F.f, 1, H);
  for (int i = 0; i < 9; i++) CHECKF(near4(H[i], H1p[i]), "H1[%d] = %.6f, paper %.4f", i, H[i], H1p[i]);
  /* the printed (2,3) entry -0.6940 is a misprint: H1 is symmetric */
  CHECK(!near4(H[7], -0.6940) && fabs(H[7] - H[5]) < 1e-15);
  ks_putd_reflection(&F.f, 2, H);
  for (int i = 0; i < 9; i++) CHECKF(near4(H[i], H2p[i]), "H2[%d] = %.6f, paper %.4f", i, H[i], H2p[i]);
  double *C = complement_of(&F.f);
  for (int i = 0; i < 3; i++) CHECKF(near4(C[i], Cp[i]), "HtD2[%d] = %.6f, paper %.4f", i, C[i], Cp[i]);
  printf("paper: HtD2 = (%.4f, %.4f, %.4f) (eq. 65: 0.4330, 0.5000, -0.7500)\n", C[0], C[1], C[2]);
  /* H Bᵀ = [1.3229 −0.9820; 0 1.5118; 0 0] (PAPER.md). With the printed 0.866 the (1,1) entry
   * is ‖x⁽¹⁾‖ = sqrt(1.749912) = 1.32284: the paper's w⁽¹⁾ = 1.3229 (eq. 62) is sqrt(1.75), from
   * cos 30° unrounded. So: every entry to 4 decimals but that one, which is within one unit. */
  for (int j = 0; j < 2; j++) {
    double y[3];
    ks_putd_apply_h(&F.f, y, A + 3 * j);
    for (int i = 0; i < 3; i++) {
      int ok = (i == 0 && j == 0) ? fabs(y[i] - HBt[0]) <= 1e-4 : near4(y[i], HBt[3 * j + i]);
      CHECKF(ok, "(H Bt)(%d,%d) = %.6f, expected %.4f", i, j, y[i], HBt[3 * j + i]);
    }
    if (j == 0) CHECK(fabs(y[0] - sqrt(0.25 + 2 * 0.866 * 0.866)) <= 1e-15);
  }
  double R[4];
  ks_putd_r(&F.f, R, 2);
  CHECK(fabs(R[0] - 1.3229) <= 1e-4 && near4(R[2], -0.9820) && near4(R[3], 1.5118) && R[1] == 0.0);
  /* with the unrounded sqrt(3)/2 the seed variant gives eq. (62)–(65) to 4 decimals as well,
   * w⁽¹⁾ = 1.3229, HᵀD₂ = (sqrt(3)/4, 1/2, -3/4); then (H Bᵀ)(2,2) = 1.51186 (PAPER.md: 1.5118) */
  {
    const double c = sqrt(3.0) / 2.0, Ae[6] = {0.5, c, c, c, -1.5, -0.5};
    fac E;
    CHECK(fac_run(&E, Ae, 3, 2, KS_PUTD_SEED, KS_PUTD_PIVOT_NONE, 0.0) == 0);
    ks_putd_reflection(&E.f, 1, H);
    for (int i = 0; i < 9; i++) CHECKF(near4(H[i], H1p[i]), "exact: H1[%d] = %.6f", i, H[i]);
    ks_putd_reflection(&E.f, 2, H);
    for (int i = 0; i < 9; i++) CHECKF(near4(H[i], H2p[i]), "exact: H2[%d] = %.6f", i, H[i]);
    double *Ce = complement_of(&E.f);
    CHECK(fabs(Ce[0] - sqrt(3.0) / 4.0) < 1e-15 && fabs(Ce[1] - 0.5) < 1e-15 && fabs(Ce[2] + 0.75) < 1e-15);
    CHECK(near4(E.f.qr[0], 1.3229) && near4(E.f.qr[3], -0.9820) && fabs(E.f.qr[4] - 1.5118) <= 1e-4);
    printf("paper: with sqrt(3)/2: w1 = %.6f, (H Bt)(2,2) = %.6f; with 0.866: w1 = %.6f\n",
           E.f.qr[0], E.f.qr[4], R[0]);
    free(Ce);
    fac_free(&E);
  }
  /* Wampler et al.'s α = (1.0, 1.1547, −1.7320) = 2.309 HᵀD₂ (eq. 71–72) */
  CHECK(fabs(C[1] / C[0] - 1.1547) < 1e-3 && fabs(C[2] / C[0] + 1.7320) < 1e-3);
  /* the stable variant spans the same complement (±) */
  fac S;
  CHECK(fac_run(&S, A, 3, 2, KS_PUTD_STABLE, KS_PUTD_PIVOT_NONE, 0.0) == 0);
  double *Cs = complement_of(&S.f);
  double dot = Cs[0] * C[0] + Cs[1] * C[1] + Cs[2] * C[2];
  CHECKF(fabs(fabs(dot) - 1.0) < 1e-14, "|<C_seed, C_stable>| = %.17g", fabs(dot));
  free(C), free(Cs);
  fac_free(&F), fac_free(&S);
}

/* ---------------------------------------------------------------- case: identities */

/* Fill A (B m x n row-major) with standard normal entries. */
static void fill_gauss(double *A, int m, int n) {
  for (size_t i = 0; i < (size_t)m * (size_t)n; i++) A[i] = rng_gauss();
}

/* Factor pieces agree with each other: H = product of reflections, H Hᵀ = I, H A P = [R; 0],
 * [HᵀD₁ HᵀD₂] = Hᵀ. */
static void check_identities(const double *A, int n, int m, ks_putd_variant v, ks_putd_pivot p) {
  fac F;
  CHECK(fac_run(&F, A, n, m, v, p, 0.0) == 0);
  const ks_putd *f = &F.f;
  int r = f->rank;
  size_t nn = (size_t)n;
  double *Hexp = dalloc(nn * nn), *Hq = dalloc(nn * nn), *T = dalloc(nn * nn);
  for (size_t i = 0; i < nn; i++) Hexp[i * nn + i] = 1.0;
  for (int q = 1; q <= r; q++) { /* Hexp := H(q) Hexp */
    ks_putd_reflection(f, q, Hq);
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) {
        double s = 0.0;
        for (int l = 0; l < n; l++) s += Hq[l * nn + i] * Hexp[j * nn + l];
        T[j * nn + i] = s;
      }
    memcpy(Hexp, T, sizeof(double) * nn * nn);
  }
  double tol = 100.0 * n * DBL_EPSILON;
  double *x = dalloc(nn), *y = dalloc(nn), *z = dalloc(nn);
  double worst = 0.0;
  for (int j = 0; j < n; j++) { /* H e_j, Hᵀ e_j versus the explicit product */
    memset(x, 0, sizeof(double) * nn);
    x[j] = 1.0;
    ks_putd_apply_h(f, y, x);
    ks_putd_apply_ht(f, z, x);
    for (int i = 0; i < n; i++) {
      worst = fmax(worst, fabs(y[i] - Hexp[j * nn + i]));
      worst = fmax(worst, fabs(z[i] - Hexp[i * nn + j]));
    }
    memcpy(y, x, sizeof(double) * nn); /* in place (x and y alias): Hᵀ H x = x */
    ks_putd_apply_h(f, y, y);
    ks_putd_apply_ht(f, y, y);
    for (int i = 0; i < n; i++) worst = fmax(worst, fabs(y[i] - x[i]));
  }
  CHECKF(worst <= tol, "apply vs explicit H: %.3g", worst);
  /* [HᵀD₁ HᵀD₂] = Hᵀ */
  double *Q = dalloc(nn * nn);
  ks_putd_range(f, Q, n);
  ks_putd_complement(f, Q + (size_t)r * nn, n);
  worst = 0.0;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) worst = fmax(worst, fabs(Q[j * nn + i] - Hexp[i * nn + j]));
  CHECKF(worst <= tol, "range|complement vs Ht: %.3g", worst);
  /* H A P = [R11 R12; 0 ~0]: R from ks_putd_r, R12 from f->qr, a small rest below row r */
  double *R = dalloc((size_t)(r > 0 ? r : 1) * (size_t)(r > 0 ? r : 1));
  ks_putd_r(f, R, r > 0 ? r : 1);
  double anorm = norm_fro(A, n, m);
  worst = 0.0;
  for (int k = 0; k < m; k++) {
    ks_putd_apply_h(f, y, A + (size_t)f->perm[k] * nn);
    for (int i = 0; i < r; i++) {
      double want = k < r ? (i <= k ? R[(size_t)k * r + i] : 0.0) : f->qr[(size_t)k * nn + i];
      worst = fmax(worst, fabs(y[i] - want));
    }
    double rest = r < n ? norm_fro(y + r, n - r, 1) : 0.0;
    if (k < r) worst = fmax(worst, rest);
    else CHECKF(rest <= 1e-10 * anorm + 1e-300, "dependent column %d residual %.3g", k, rest);
  }
  CHECKF(worst <= tol * (anorm + 1.0), "H A P vs [R; 0]: %.3g", worst);
  /* perm is a permutation */
  int *seen = calloc((size_t)m + 1, sizeof(int));
  int okp = 1;
  for (int k = 0; k < m; k++) {
    if (f->perm[k] < 0 || f->perm[k] >= m || seen[f->perm[k]]) okp = 0;
    else seen[f->perm[k]] = 1;
  }
  CHECK(okp);
  CHECK(fac_canaries_ok(&F));
  free(seen), free(R), free(Q), free(x), free(y), free(z), free(Hexp), free(Hq), free(T);
  fac_free(&F);
}

/* Consistency of the explicit and implicit forms on random and rank-deficient blocks. */
static void case_identities(void) {
  int sizes[][2] = {{1, 1}, {1, 3}, {2, 3}, {3, 3}, {4, 9}, {7, 12}, {12, 30}, {20, 21}, {6, 4}};
  ks_putd_variant vs[2] = {KS_PUTD_STABLE, KS_PUTD_SEED};
  ks_putd_pivot ps[3] = {KS_PUTD_PIVOT_NONE, KS_PUTD_PIVOT_NORM, KS_PUTD_PIVOT_ORDERED};
  for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
    int m = sizes[s][0], n = sizes[s][1];
    double *A = dalloc((size_t)m * (size_t)n);
    for (int vi = 0; vi < 2; vi++)
      for (int pi = 0; pi < 3; pi++) {
        if (m > n && ps[pi] == KS_PUTD_PIVOT_NONE) continue;
        fill_gauss(A, m, n);
        check_identities(A, n, m, vs[vi], ps[pi]);
        if (m >= 3) { /* make row 1 = row 0 + row 2: rank-deficient */
          for (int j = 0; j < n; j++) A[n + j] = A[j] + A[2 * n + j];
          if (ps[pi] != KS_PUTD_PIVOT_NONE) check_identities(A, n, m, vs[vi], ps[pi]);
        }
      }
    free(A);
  }
  printf("identities: %d checks\n", g_checks);
}

/* ---------------------------------------------------------------- case: lapack_qr */

/* Without pivoting R is unique up to row signs: compare with LAPACK dgeqrf. */
static void case_lapack_qr(void) {
  int sizes[][2] = {{1, 2}, {3, 5}, {10, 20}, {50, 60}, {100, 200}, {30, 30}};
  for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++)
    for (int vi = 0; vi < 2; vi++) {
      int m = sizes[s][0], n = sizes[s][1];
      double *A = dalloc((size_t)m * (size_t)n), *Q = dalloc((size_t)m * (size_t)n);
      fill_gauss(A, m, n);
      memcpy(Q, A, sizeof(double) * (size_t)m * (size_t)n);
      fac F;
      CHECK(fac_run(&F, A, n, m, vi ? KS_PUTD_SEED : KS_PUTD_STABLE, KS_PUTD_PIVOT_NONE, 0.0) == 0);
      CHECK(F.f.rank == m);
      int info = 0, lwork = -1;
      double q = 0.0, *tau = dalloc((size_t)m);
      dgeqrf_(&n, &m, Q, &n, tau, &q, &lwork, &info);
      lwork = (int)q;
      double *w = dalloc((size_t)lwork);
      dgeqrf_(&n, &m, Q, &n, tau, w, &lwork, &info);
      CHECK(info == 0);
      double worst = 0.0, rmax = 0.0;
      for (int i = 0; i < m; i++) {
        double sg = (F.f.qr[(size_t)i * n + i] >= 0) == (Q[(size_t)i * n + i] >= 0) ? 1.0 : -1.0;
        for (int j = i; j < m; j++) {
          worst = fmax(worst, fabs(F.f.qr[(size_t)j * n + i] - sg * Q[(size_t)j * n + i]));
          rmax = fmax(rmax, fabs(Q[(size_t)j * n + i]));
        }
      }
      CHECKF(worst <= 100.0 * n * DBL_EPSILON * rmax, "%dx%d %s: |R - S R_lapack| = %.3g", m, n,
             vi ? "seed" : "stable", worst);
      free(A), free(Q), free(tau), free(w);
      fac_free(&F);
    }
  printf("lapack_qr: R agrees with dgeqrf up to row signs\n");
}

/* ---------------------------------------------------------------- case: random_stable */

/* The kinds of test matrix. */
enum {
  MK_GAUSS, MK_GRADED_ROWS, MK_GRADED_COLS, MK_NEAR_IDENTITY, MK_IDENTITY, MK_NEG_IDENTITY,
  MK_SPARSE, MK_PRODUCT, MK_ORTHO_ROWS, MK_LOWRANK, MK_DUPLICATE, MK_TINY, MK_HUGE, MK_KINDS
};
static const char *const mk_name[MK_KINDS] = {
    "gauss", "graded_rows", "graded_cols", "near_identity", "identity", "neg_identity",
    "sparse", "product", "ortho_rows", "lowrank", "duplicate", "tiny", "huge"};

/* Fill B (m x n, as A) with a matrix of the given kind. Returns its exact rank (or min(m,n)). */
static int make_matrix(double *A, int m, int n, int kind) {
  size_t mn = (size_t)m * (size_t)n;
  int full = m < n ? m : n;
  switch (kind) {
  case MK_GAUSS: fill_gauss(A, m, n); return full;
  case MK_GRADED_ROWS:
    fill_gauss(A, m, n);
    for (int i = 0; i < m; i++)
      for (int j = 0; j < n; j++) A[(size_t)i * n + j] *= pow(10.0, -8.0 * i / (m > 1 ? m - 1 : 1));
    return full;
  case MK_GRADED_COLS:
    fill_gauss(A, m, n);
    for (int i = 0; i < m; i++)
      for (int j = 0; j < n; j++) A[(size_t)i * n + j] *= pow(10.0, -6.0 * j / (n > 1 ? n - 1 : 1));
    return full;
  case MK_NEAR_IDENTITY: /* B = [I 0] + 1e-9 noise: columns nearly in place */
    for (size_t i = 0; i < mn; i++) A[i] = 1e-9 * rng_gauss();
    for (int i = 0; i < full; i++) A[(size_t)i * n + i] += 1.0;
    return full;
  case MK_IDENTITY: /* columns exactly in place: H(q) = I steps */
  case MK_NEG_IDENTITY:
    memset(A, 0, sizeof(double) * mn);
    for (int i = 0; i < full; i++) A[(size_t)i * n + i] = kind == MK_IDENTITY ? 1.0 : -1.0;
    for (int i = 0; i < m; i++) /* plus couplings to the right of the diagonal */
      for (int j = i + 1; j < n; j++)
        if (rng_unif() < 0.2) A[(size_t)i * n + j] = rng_gauss();
    return full;
  case MK_SPARSE: /* constraint-like rows: a few entries, direction cosines and lever arms */
    memset(A, 0, sizeof(double) * mn);
    for (int i = 0; i < m; i++) {
      int k = rng_int(1, 6 < n ? 6 : n);
      for (int t = 0; t < k; t++) {
        double th = 2.0 * KS_PI * rng_unif();
        A[(size_t)i * n + rng_int(0, n - 1)] = t % 2 ? cos(th) : 0.5 * sin(th);
      }
      A[(size_t)i * n + (i * 7) % n] += 1.0;
    }
    return -1; /* rank not known a priori */
  case MK_PRODUCT: { /* B = G1 D G2 with D spanning 1e-10: ill-conditioned, full rank */
    double *G1 = dalloc((size_t)m * (size_t)m), *G2 = dalloc((size_t)m * (size_t)n);
    fill_gauss(G1, m, m);
    fill_gauss(G2, m, n);
    for (int k = 0; k < m; k++)
      for (int j = 0; j < n; j++) G2[(size_t)k * n + j] *= pow(10.0, -10.0 * k / (m > 1 ? m - 1 : 1));
    for (int i = 0; i < m; i++)
      for (int j = 0; j < n; j++) {
        double s = 0.0;
        for (int k = 0; k < m; k++) s += G1[(size_t)k * m + i] * G2[(size_t)k * n + j];
        A[(size_t)i * n + j] = s;
      }
    free(G1), free(G2);
    return -1;
  }
  case MK_ORTHO_ROWS: { /* orthonormal rows: Gram–Schmidt (twice) of Gaussian rows */
    fill_gauss(A, m, n);
    for (int i = 0; i < m; i++)
      for (int pass = 0; pass < 2; pass++) {
        for (int k = 0; k < i; k++) {
          double s = 0.0;
          for (int j = 0; j < n; j++) s += A[(size_t)i * n + j] * A[(size_t)k * n + j];
          for (int j = 0; j < n; j++) A[(size_t)i * n + j] -= s * A[(size_t)k * n + j];
        }
        double s = 0.0;
        for (int j = 0; j < n; j++) s += A[(size_t)i * n + j] * A[(size_t)i * n + j];
        for (int j = 0; j < n; j++) A[(size_t)i * n + j] /= sqrt(s);
      }
    return full;
  }
  case MK_LOWRANK: { /* B = X Y, rank k < m */
    int k = rng_int(0, m - 1);
    double *X = dalloc((size_t)m * (size_t)(k + 1)), *Y = dalloc((size_t)(k + 1) * (size_t)n);
    fill_gauss(X, m, k);
    fill_gauss(Y, k, n);
    for (int i = 0; i < m; i++)
      for (int j = 0; j < n; j++) {
        double s = 0.0;
        for (int l = 0; l < k; l++) s += X[(size_t)i * k + l] * Y[(size_t)l * n + j];
        A[(size_t)i * n + j] = s;
      }
    free(X), free(Y);
    return k;
  }
  case MK_DUPLICATE: { /* every third row repeats an earlier one; one zero row */
    fill_gauss(A, m, n);
    int dep = 0;
    for (int i = 1; i < m; i++)
      if (i % 3 == 2) {
        memcpy(A + (size_t)i * n, A + (size_t)rng_int(0, i - 1) * n, sizeof(double) * (size_t)n);
        dep++;
      }
    if (m >= 2 && (m - 1) % 3 != 2) {
      memset(A + (size_t)(m - 1) * n, 0, sizeof(double) * (size_t)n);
      dep++;
    }
    return m - dep < n ? m - dep : n;
  }
  case MK_TINY:
  case MK_HUGE:
    fill_gauss(A, m, n);
    for (size_t i = 0; i < mn; i++) A[i] *= kind == MK_TINY ? 1e-200 : 1e200;
    return full;
  }
  return full;
}

/* Worst ratios seen in random_stable, per bound. */
static double g_worst_bc = 0.0, g_worst_orth = 0.0, g_worst_bc_f = 0.0, g_worst_orth_f = 0.0;

/* Check ‖B C‖₂ ≤ 10 n ε ‖B‖₂ and ‖CᵀC − I‖₂ ≤ 10 n ε for one matrix; returns 1 if both hold. */
static int check_complement(const double *A, int m, int n, int kind, ks_putd_variant v,
                            ks_putd_pivot p, int rank_expected) {
  fac F;
  CHECK(fac_run(&F, A, n, m, v, p, 0.0) == 0);
  int r = F.f.rank, k = n - r;
  if (rank_expected >= 0)
    CHECKF(r == rank_expected, "%s %dx%d pivot %d: rank %d, expected %d", mk_name[kind], m, n, p, r,
           rank_expected);
  double *C = complement_of(&F.f);
  double *P = dalloc((size_t)m * (size_t)k), *G = dalloc((size_t)k * (size_t)k);
  mul_bc(P, A, m, n, C, k);
  gram_minus_i(G, C, n, k);
  /* B is m x n column-major-as-A; its 2-norm is that of A */
  double bn = norm_two(A, n, m), bf = norm_fro(A, n, m);
  double eps = DBL_EPSILON, bound = 10.0 * n * eps;
  double bc = norm_two(P, m, k), orth = norm_two(G, k, k);
  double bc_f = norm_fro(P, m, k), orth_f = norm_fro(G, k, k);
  double rbc = bn > 0 ? bc / (n * eps * bn) : 0.0, ror = orth / (n * eps);
  g_worst_bc = fmax(g_worst_bc, rbc);
  g_worst_orth = fmax(g_worst_orth, ror);
  g_worst_bc_f = fmax(g_worst_bc_f, bf > 0 ? bc_f / (n * eps * bf) : 0.0);
  g_worst_orth_f = fmax(g_worst_orth_f, orth_f / (n * eps));
  int ok = bc <= bound * bn && orth <= bound;
  CHECKF(bc <= bound * bn, "%s %dx%d pivot %d: |B C|_2 = %.3g > 10 n eps |B|_2 = %.3g",
         mk_name[kind], m, n, p, bc, bound * bn);
  CHECKF(orth <= bound, "%s %dx%d pivot %d: |CtC - I|_2 = %.3g > %.3g", mk_name[kind], m, n, p,
         orth, bound);
  CHECK(fac_canaries_ok(&F));
  free(C), free(P), free(G);
  fac_free(&F);
  return ok;
}

/* Hundreds of random and structured blocks up to B 200 x 400, stable variant. */
static void case_random_stable(void) {
  int count = 0, bad = 0;
  for (int t = 0; t < 320; t++) {
    int kind = t % MK_KINDS;
    int n, m;
    if (t < 13) { /* the largest size, one of each kind */
      n = 400;
      m = 200;
    } else {
      n = rng_int(1, 120);
      m = rng_int(1, n);
    }
    double *A = dalloc((size_t)m * (size_t)n);
    int rk = make_matrix(A, m, n, kind);
    int deficient = kind == MK_LOWRANK || kind == MK_DUPLICATE;
    ks_putd_pivot p = deficient ? (t % 2 ? KS_PUTD_PIVOT_NORM : KS_PUTD_PIVOT_ORDERED)
                                : (ks_putd_pivot)(t % 3);
    if (kind == MK_PRODUCT || kind == MK_GRADED_ROWS) {
      p = KS_PUTD_PIVOT_NONE; /* full rank but ill-conditioned: no rank test */
      rk = m;
    }
    if (kind == MK_SPARSE && p == KS_PUTD_PIVOT_NONE) p = KS_PUTD_PIVOT_NORM;
    if (!check_complement(A, m, n, kind, KS_PUTD_STABLE, p, rk)) bad++;
    count++;
    free(A);
  }
  /* m > n with pivoting: rank <= n, empty or small complement */
  for (int t = 0; t < 20; t++) {
    int n = rng_int(1, 40), m = n + rng_int(1, 20);
    double *A = dalloc((size_t)m * (size_t)n);
    fill_gauss(A, m, n);
    if (!check_complement(A, m, n, MK_GAUSS, KS_PUTD_STABLE,
                          t % 2 ? KS_PUTD_PIVOT_NORM : KS_PUTD_PIVOT_ORDERED, n))
      bad++;
    count++;
    free(A);
  }
  printf("random_stable: %d matrices, %d over the bound; worst |BC|_2/(n eps |B|_2) = %.3g, "
         "|CtC-I|_2/(n eps) = %.3g (bound 10); Frobenius: %.3g, %.3g\n",
         count, bad, g_worst_bc, g_worst_orth, g_worst_bc_f, g_worst_orth_f);
}

/* ---------------------------------------------------------------- case: svd_oracle */

/* The complement spans the SVD null space: ‖V₁ᵀ C‖₂ small and C Cᵀ = V₂ V₂ᵀ. */
static void case_svd_oracle(void) {
  double worst_v1 = 0.0, worst_proj = 0.0;
  int count = 0;
  for (int t = 0; t < 120; t++) {
    int n = t < 4 ? 400 : rng_int(2, 80), m = t < 4 ? 200 : rng_int(1, n - 1);
    int kind = t % 3 == 0 ? MK_LOWRANK : (t % 3 == 1 ? MK_GAUSS : MK_DUPLICATE);
    double *A = dalloc((size_t)m * (size_t)n);
    make_matrix(A, m, n, kind);
    ks_putd_pivot p = t % 2 ? KS_PUTD_PIVOT_NORM : KS_PUTD_PIVOT_ORDERED;
    ks_putd_variant v = t % 5 == 4 ? KS_PUTD_SEED : KS_PUTD_STABLE;
    fac F;
    CHECK(fac_run(&F, A, n, m, v, p, 0.0) == 0);
    int r = F.f.rank, k = n - r;
    double *s = dalloc((size_t)m), *vt = dalloc((size_t)n * n), *u = dalloc((size_t)m * m);
    CHECK(svd_b(A, m, n, s, vt, u) == 0);
    int rsvd = 0;
    for (int i = 0; i < m; i++)
      if (s[i] > 10.0 * n * DBL_EPSILON * s[0]) rsvd++;
    CHECKF(r == rsvd, "%s %dx%d: PUTD rank %d, SVD rank %d", mk_name[kind], m, n, r, rsvd);
    double *C = complement_of(&F.f);
    /* V₁ᵀ C: rows 0..r-1 of Vᵀ times C */
    double *P = dalloc((size_t)(r + 1) * (size_t)(k + 1)), *D = dalloc((size_t)n * n);
    for (int j = 0; j < k; j++)
      for (int i = 0; i < r; i++) {
        double acc = 0.0;
        for (int l = 0; l < n; l++) acc += vt[(size_t)l * n + i] * C[(size_t)j * n + l];
        P[(size_t)j * r + i] = acc;
      }
    /* C Cᵀ − V₂ V₂ᵀ */
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) {
        double acc = 0.0;
        for (int l = 0; l < k; l++) acc += C[(size_t)l * n + i] * C[(size_t)l * n + j];
        for (int l = r; l < n; l++) acc -= vt[(size_t)i * n + l] * vt[(size_t)j * n + l];
        D[(size_t)j * n + i] = acc;
      }
    double gap = r > 0 ? s[0] / s[r - 1] : 1.0; /* σ₁/σ_r */
    double bound = 10.0 * n * DBL_EPSILON * gap;
    double ev1 = norm_two(P, r, k), epr = norm_two(D, n, n);
    worst_v1 = fmax(worst_v1, ev1 / (n * DBL_EPSILON * gap));
    worst_proj = fmax(worst_proj, epr / (n * DBL_EPSILON * gap));
    CHECKF(ev1 <= bound, "%s %dx%d: |V1t C|_2 = %.3g > %.3g", mk_name[kind], m, n, ev1, bound);
    CHECKF(epr <= bound, "%s %dx%d: |CCt - V2V2t|_2 = %.3g > %.3g", mk_name[kind], m, n, epr, bound);
    count++;
    free(A), free(s), free(vt), free(u), free(C), free(P), free(D);
    fac_free(&F);
  }
  printf("svd_oracle: %d matrices; worst |V1t C|_2 and |CCt - V2V2t|_2 over n eps sigma1/sigma_r: "
         "%.3g, %.3g (bound 10)\n", count, worst_v1, worst_proj);
}

/* ---------------------------------------------------------------- case: rank */

/* Rank detection on blocks with known dependent rows; ORDERED names the later ones. */
static void case_rank(void) {
  for (int t = 0; t < 60; t++) {
    int n = rng_int(3, 60), m = rng_int(2, n + 10);
    double *A = dalloc((size_t)m * (size_t)n);
    fill_gauss(A, m, n);
    /* mark rows dependent at random (combinations of earlier rows, scaled widely) */
    int *dep = calloc((size_t)m, sizeof(int));
    int nind = 0;
    for (int i = 0; i < m; i++) {
      int make_dep = (nind == n) || (i > 0 && rng_unif() < 0.35);
      if (!make_dep) {
        nind++;
        continue;
      }
      dep[i] = 1;
      double scale = pow(10.0, rng_int(-6, 6));
      memset(A + (size_t)i * n, 0, sizeof(double) * (size_t)n);
      for (int k = 0; k < i; k++) {
        if (dep[k] || rng_unif() < 0.5) continue;
        double c = scale * rng_gauss();
        for (int j = 0; j < n; j++) A[(size_t)i * n + j] += c * A[(size_t)k * n + j];
      }
    }
    /* ORDERED: rank and exactly the dependent rows deferred, in order */
    fac F;
    CHECK(fac_run(&F, A, n, m, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, 0.0) == 0);
    CHECKF(F.f.rank == nind, "ordered %dx%d: rank %d, expected %d", m, n, F.f.rank, nind);
    int ok_ind = 1, ok_dep = 1, ki = 0, kd = F.f.rank;
    for (int i = 0; i < m; i++) {
      if (!dep[i]) {
        if (ki >= F.f.rank || F.f.perm[ki++] != i) ok_ind = 0;
      } else if (kd >= m || F.f.perm[kd++] != i) {
        ok_dep = 0;
      }
    }
    CHECKF(ok_ind && ok_dep, "ordered %dx%d: perm does not list the dependent rows last in order",
           m, n);
    fac_free(&F);
    /* NORM: same rank; the seed variant agrees */
    CHECK(fac_run(&F, A, n, m, KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, 0.0) == 0);
    CHECKF(F.f.rank == nind, "norm %dx%d: rank %d, expected %d", m, n, F.f.rank, nind);
    fac_free(&F);
    CHECK(fac_run(&F, A, n, m, KS_PUTD_SEED, KS_PUTD_PIVOT_ORDERED, 0.0) == 0);
    CHECKF(F.f.rank == nind, "seed ordered %dx%d: rank %d, expected %d", m, n, F.f.rank, nind);
    fac_free(&F);
    free(A), free(dep);
  }
  /* NORM is relative to the largest column, ORDERED to each column's own norm */
  {
    const double A[6] = {1, 0, 0, 0, 1e-20, 0};
    fac F;
    CHECK(fac_run(&F, A, 3, 2, KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, 0.0) == 0);
    CHECK(F.f.rank == 1 && F.f.perm[0] == 0 && F.f.perm[1] == 1);
    fac_free(&F);
    CHECK(fac_run(&F, A, 3, 2, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, 0.0) == 0);
    CHECK(F.f.rank == 2);
    fac_free(&F);
  }
  /* NORM picks the largest column first */
  {
    const double A[6] = {1, 0, 0, 0, 5, 0};
    fac F;
    CHECK(fac_run(&F, A, 3, 2, KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, 0.0) == 0);
    CHECK(F.f.rank == 2 && F.f.perm[0] == 1 && F.f.perm[1] == 0);
    fac_free(&F);
  }
  /* PIVOT_NONE sets aside only exactly zero rows; a zero first row is deferred */
  {
    const double A[9] = {0, 0, 0, 1, 2, 0, 1, 2, 0}; /* rows: 0, r, r */
    fac F;
    CHECK(fac_run(&F, A, 3, 3, KS_PUTD_STABLE, KS_PUTD_PIVOT_NONE, 0.0) == 0);
    /* the repeat of r leaves a remainder that NONE does not test unless it is exactly 0 */
    CHECK(F.f.perm[0] == 1);
    if (F.f.rank == 2) CHECK(F.f.perm[1] == 2 && F.f.perm[2] == 0);
    else CHECK(F.f.rank == 1 && F.f.perm[1] == 0 && F.f.perm[2] == 2);
    fac_free(&F);
    CHECK(fac_run(&F, A, 3, 3, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, 0.0) == 0);
    CHECK(F.f.rank == 1 && F.f.perm[0] == 1 && F.f.perm[1] == 0 && F.f.perm[2] == 2);
    fac_free(&F);
  }
  /* a user tolerance: a row dependent to 1e-8 counts as dependent with tol 1e-6, not default */
  {
    double A[6] = {1, 2, 3, 2, 4, 6 + 1e-8};
    fac F;
    CHECK(fac_run(&F, A, 3, 2, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, 0.0) == 0);
    CHECK(F.f.rank == 2);
    fac_free(&F);
    CHECK(fac_run(&F, A, 3, 2, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, 1e-6) == 0);
    CHECK(F.f.rank == 1 && F.f.perm[1] == 1);
    fac_free(&F);
  }
  /* all-zero block: rank 0, complement = I */
  {
    double A[8] = {0};
    fac F;
    CHECK(fac_run(&F, A, 4, 2, KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, 0.0) == 0);
    CHECK(F.f.rank == 0);
    double *C = complement_of(&F.f);
    int okc = 1;
    for (int j = 0; j < 4; j++)
      for (int i = 0; i < 4; i++) okc &= C[j * 4 + i] == (i == j ? 1.0 : 0.0);
    CHECK(okc);
    free(C);
    fac_free(&F);
  }
  printf("rank: %d checks\n", g_checks);
}

/* ---------------------------------------------------------------- case: multipliers */

/* λ = pinv(Bᵀ) r from the SVD of B, truncated at rank r (U is m x m, Vᵀ n x n). */
static void pinv_solve(double *lam, const double *A, int m, int n, int rank, const double *r) {
  double *s = dalloc((size_t)m), *vt = dalloc((size_t)n * n), *u = dalloc((size_t)m * m);
  svd_b(A, m, n, s, vt, u);
  /* Bᵀ = V Σ Uᵀ, pinv = U Σ⁺ Vᵀ */
  double *t = dalloc((size_t)m);
  for (int i = 0; i < rank; i++) {
    double acc = 0.0;
    for (int l = 0; l < n; l++) acc += vt[(size_t)l * n + i] * r[l];
    t[i] = acc / s[i];
  }
  for (int k = 0; k < m; k++) {
    double acc = 0.0;
    for (int i = 0; i < rank; i++) acc += u[(size_t)i * m + k] * t[i];
    lam[k] = acc;
  }
  free(s), free(vt), free(u), free(t);
}

/* Relative 2-norm difference of two vectors. */
static double rel_diff(const double *a, const double *b, int len) {
  double d = 0.0, nb = 0.0;
  for (int i = 0; i < len; i++) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    nb += b[i] * b[i];
  }
  return nb > 0 ? sqrt(d / nb) : sqrt(d);
}

/* Bᵀλ = r by back substitution (full rank) and minimum-norm multipliers (rank-deficient). */
static void case_multipliers(void) {
  double worst_res = 0.0, worst_lam = 0.0, worst_mn = 0.0, worst_ls = 0.0;
  for (int t = 0; t < 80; t++) {
    int n = t < 2 ? 400 : rng_int(1, 80), m = t < 2 ? 200 : rng_int(1, n);
    if (m > n / 2 + 1) m = n / 2 + 1; /* well-conditioned Gaussian blocks */
    double *A = dalloc((size_t)m * n), *lam0 = dalloc((size_t)m), *r = dalloc((size_t)n);
    double *lam = dalloc((size_t)m), *lam2 = dalloc((size_t)m), *Bl = dalloc((size_t)n);
    fill_gauss(A, m, n);
    for (int i = 0; i < m; i++) lam0[i] = rng_gauss();
    for (int j = 0; j < n; j++) {
      double acc = 0.0;
      for (int i = 0; i < m; i++) acc += A[(size_t)i * n + j] * lam0[i];
      r[j] = acc;
    }
    ks_putd_variant v = t % 4 == 3 ? KS_PUTD_SEED : KS_PUTD_STABLE;
    ks_putd_pivot p = (ks_putd_pivot)(t % 3);
    fac F;
    CHECK(fac_run(&F, A, n, m, v, p, 0.0) == 0);
    CHECK(F.f.rank == m);
    double *w = dalloc((size_t)n), *wm = dalloc(ks_putd_minnorm_workspace(n, m));
    ks_putd_multipliers(&F.f, lam, r, w);
    for (int j = 0; j < n; j++) {
      double acc = 0.0;
      for (int i = 0; i < m; i++) acc += A[(size_t)i * n + j] * lam[i];
      Bl[j] = acc;
    }
    double res = rel_diff(Bl, r, n), dl = rel_diff(lam, lam0, m);
    worst_res = fmax(worst_res, res);
    worst_lam = fmax(worst_lam, dl);
    CHECKF(res <= 1e-12, "%dx%d: |Bt lambda - r|/|r| = %.3g", m, n, res);
    CHECKF(dl <= 1e-12, "%dx%d: |lambda - lambda0|/|lambda0| = %.3g", m, n, dl);
    /* full rank: the minimum-norm multipliers are the same */
    ks_putd_minnorm_multipliers(&F.f, lam2, r, wm);
    CHECKF(rel_diff(lam2, lam, m) <= 1e-12, "%dx%d: minnorm != basic at full rank (%.3g)", m, n,
           rel_diff(lam2, lam, m));
    /* r outside the range: the least-squares solution, as the pseudo-inverse gives */
    for (int j = 0; j < n; j++) r[j] += rng_gauss();
    ks_putd_multipliers(&F.f, lam, r, w);
    pinv_solve(lam2, A, m, n, m, r);
    double dls = rel_diff(lam, lam2, m);
    worst_ls = fmax(worst_ls, dls);
    CHECKF(dls <= 1e-12, "%dx%d: least-squares lambda vs pinv %.3g", m, n, dls);
    free(A), free(lam0), free(r), free(lam), free(lam2), free(Bl), free(w), free(wm);
    fac_free(&F);
  }
  /* rank-deficient: minimum-norm multipliers = pseudo-inverse solution */
  for (int t = 0; t < 60; t++) {
    int n = t < 2 ? 400 : rng_int(2, 80), m = t < 2 ? 200 : rng_int(2, n);
    double *A = dalloc((size_t)m * n), *r = dalloc((size_t)n), *lam = dalloc((size_t)m);
    double *lam2 = dalloc((size_t)m), *lamb = dalloc((size_t)m), *x = dalloc((size_t)m);
    int rk = make_matrix(A, m, n, t % 2 ? MK_LOWRANK : MK_DUPLICATE);
    for (int i = 0; i < m; i++) x[i] = rng_gauss();
    for (int j = 0; j < n; j++) { /* r = Bᵀ x (in range) plus, every other time, noise */
      double acc = 0.0;
      for (int i = 0; i < m; i++) acc += A[(size_t)i * n + j] * x[i];
      r[j] = acc + (t % 4 < 2 ? 0.0 : rng_gauss());
    }
    ks_putd_pivot p = t % 3 ? KS_PUTD_PIVOT_NORM : KS_PUTD_PIVOT_ORDERED;
    fac F;
    CHECK(fac_run(&F, A, n, m, t % 5 == 4 ? KS_PUTD_SEED : KS_PUTD_STABLE, p, 0.0) == 0);
    CHECKF(F.f.rank == rk, "rank-deficient %dx%d: rank %d, expected %d", m, n, F.f.rank, rk);
    size_t nwm = ks_putd_minnorm_workspace(n, m);
    double *wm = dalloc(nwm + CANARY);
    for (size_t i = 0; i < nwm + CANARY; i++) wm[i] = DCANARY;
    ks_putd_minnorm_multipliers(&F.f, lam, r, wm);
    int wok = 1;
    for (size_t i = nwm; i < nwm + CANARY; i++) wok &= wm[i] == DCANARY;
    CHECK(wok);
    pinv_solve(lam2, A, m, n, F.f.rank, r);
    double d = rel_diff(lam, lam2, m);
    worst_mn = fmax(worst_mn, d);
    CHECKF(d <= 1e-10, "rank-deficient %dx%d rank %d: minnorm vs pinv %.3g", m, n, rk, d);
    /* the basic solution has the same residual, zero dependent multipliers, larger norm */
    double *w = dalloc((size_t)n);
    ks_putd_multipliers(&F.f, lamb, r, w);
    double nb = 0.0, nm = 0.0;
    for (int i = 0; i < m; i++) nb += lamb[i] * lamb[i], nm += lam[i] * lam[i];
    CHECK(nm <= nb * (1.0 + 1e-12));
    int zero_dep = 1;
    for (int k = F.f.rank; k < m; k++) zero_dep &= lamb[F.f.perm[k]] == 0.0;
    CHECK(zero_dep);
    double *ra = dalloc((size_t)n), *rb = dalloc((size_t)n);
    for (int j = 0; j < n; j++) {
      double a1 = 0.0, a2 = 0.0;
      for (int i = 0; i < m; i++) a1 += A[(size_t)i * n + j] * lam[i], a2 += A[(size_t)i * n + j] * lamb[i];
      ra[j] = a1 - r[j];
      rb[j] = a2 - r[j];
    }
    double rn = norm_fro(r, n, 1);
    CHECK(fabs(norm_fro(ra, n, 1) - norm_fro(rb, n, 1)) <= 1e-10 * rn);
    free(A), free(r), free(lam), free(lam2), free(lamb), free(x), free(wm), free(w), free(ra), free(rb);
    fac_free(&F);
  }
  printf("multipliers: worst |Bt l - r|/|r| = %.3g, |l - l0|/|l0| = %.3g, least squares vs pinv "
         "%.3g, minnorm vs pinv %.3g\n", worst_res, worst_lam, worst_ls, worst_mn);
}

/* ---------------------------------------------------------------- case: cancellation */

/* ‖B C‖_F / ‖B‖_F and ‖CᵀC − I‖_F of one factorisation. */
static void complement_errors(const double *A, int m, int n, ks_putd_variant v, double *ebc,
                              double *eorth) {
  fac F;
  CHECK(fac_run(&F, A, n, m, v, KS_PUTD_PIVOT_NONE, 0.0) == 0);
  int k = n - F.f.rank;
  double *C = complement_of(&F.f), *P = dalloc((size_t)m * k), *G = dalloc((size_t)k * k);
  mul_bc(P, A, m, n, C, k);
  gram_minus_i(G, C, n, k);
  *ebc = norm_fro(P, m, k) / norm_fro(A, n, m);
  *eorth = norm_fro(G, k, k);
  free(C), free(P), free(G);
  fac_free(&F);
}

/* The paper's positive pivot loses digits in w − x when x is nearly along +e_q. */
static void case_cancellation(void) {
  int m = 5, n = 12;
  double *A = dalloc((size_t)m * n);
  printf("cancellation: B %dx%d, row 1 = e_1 + delta*g (x nearly along +e_1), others Gaussian\n", m, n);
  printf("  %-8s %-12s %-12s %-12s %-12s %s\n", "delta", "seed |BC|", "stable |BC|", "seed orth",
         "stable orth", "digits lost");
  double seed_at_1e8 = 0.0, stable_worst = 0.0;
  for (int e = 1; e <= 15; e++) {
    double delta = pow(10.0, -e), bs = 0.0, os = 0.0, bt = 0.0, ot = 0.0;
    for (int trial = 0; trial < 8; trial++) { /* worst of 8 random blocks */
      fill_gauss(A, m, n);
      A[0] = 1.0;
      for (int j = 1; j < n; j++) A[j] = delta * rng_gauss();
      double b1, o1, b2, o2;
      complement_errors(A, m, n, KS_PUTD_SEED, &b1, &o1);
      complement_errors(A, m, n, KS_PUTD_STABLE, &b2, &o2);
      bs = fmax(bs, b1), os = fmax(os, o1), bt = fmax(bt, b2), ot = fmax(ot, o2);
    }
    double lost = log10(fmax(bs, DBL_EPSILON) / fmax(bt, DBL_EPSILON));
    printf("  1e-%02d    %-12.3g %-12.3g %-12.3g %-12.3g %.1f\n", e, bs, bt, os, ot, lost);
    if (e == 8) seed_at_1e8 = bs;
    stable_worst = fmax(stable_worst, fmax(bt / (n * DBL_EPSILON), ot / (n * DBL_EPSILON)));
    CHECKF(bt <= 10.0 * n * DBL_EPSILON && ot <= 10.0 * n * DBL_EPSILON,
           "stable variant at delta 1e-%d: |BC| %.3g, orth %.3g", e, bt, ot);
    /* u is normalised, so the seed reflections stay orthogonal: the loss is in B C */
    CHECKF(os <= 10.0 * n * DBL_EPSILON, "seed orthogonality at delta 1e-%d: %.3g", e, os);
    if (e >= 6 && e <= 10) /* the window where fl(‖x‖) - x_q has lost most of its digits */
      CHECKF(bs >= 1e4 * fmax(bt, DBL_EPSILON), "seed |BC| %.3g not much worse than stable %.3g at 1e-%d",
             bs, bt, e);
  }
  CHECKF(seed_at_1e8 >= 1e-11, "seed |BC| at delta 1e-8 only %.3g", seed_at_1e8);
  printf("  at delta 1e-8 the seed variant's |BC|/|B| = %.3g (%.1f digits lost vs eps); stable "
         "worst %.3g n eps\n", seed_at_1e8, log10(seed_at_1e8 / DBL_EPSILON), stable_worst);
  /* exactly in place (x = +e_1 |x|): the seed variant takes H(1) = I */
  fill_gauss(A, m, n);
  A[0] = 2.0;
  for (int j = 1; j < n; j++) A[j] = 0.0;
  fac F;
  CHECK(fac_run(&F, A, n, m, KS_PUTD_SEED, KS_PUTD_PIVOT_NONE, 0.0) == 0);
  int zero = 1;
  for (int i = 0; i < n; i++) zero &= F.f.hv[i] == 0.0;
  CHECK(zero && F.f.qr[0] == 2.0);
  fac_free(&F);
  /* nearly in place, ‖w − x‖ ≤ ε‖x‖ (entries below rounding level, some subnormal): still
   * H(1) = I; normalising such a w − x would give a u that is not unit and an H not orthogonal */
  fill_gauss(A, m, n);
  A[0] = 2.0;
  for (int j = 1; j < n; j++) A[j] = j % 2 ? 1e-310 * j : -1e-17 * j;
  CHECK(fac_run(&F, A, n, m, KS_PUTD_SEED, KS_PUTD_PIVOT_NONE, 0.0) == 0);
  zero = 1;
  for (int i = 0; i < n; i++) zero &= F.f.hv[i] == 0.0;
  CHECK(zero && F.f.qr[0] == 2.0);
  fac_free(&F);
  double eb, eo;
  complement_errors(A, m, n, KS_PUTD_SEED, &eb, &eo);
  CHECKF(eb <= 10.0 * n * DBL_EPSILON && eo <= 10.0 * n * DBL_EPSILON,
         "seed, column in place to rounding: |BC| %.3g, orth %.3g", eb, eo);
  free(A);
}

/* ---------------------------------------------------------------- case: workspace */

/* Sizes, bad arguments and degenerate shapes. */
static void case_workspace(void) {
  ks_putd f;
  double A[6] = {1, 2, 3, 4, 5, 6}, w[64];
  int iw[8];
  ks_putd_options o = {KS_PUTD_STABLE, KS_PUTD_PIVOT_NONE, 0.0};
  CHECK(ks_putd_workspace(3, 2) <= 64 && ks_putd_iworkspace(3, 2) <= 8);
  CHECK(ks_putd_factor(NULL, 3, 2, A, 3, &o, w, iw) == KS_ERR_ARGUMENT);
  CHECK(ks_putd_factor(&f, -1, 2, A, 3, &o, w, iw) == KS_ERR_ARGUMENT);
  CHECK(ks_putd_factor(&f, 3, -2, A, 3, &o, w, iw) == KS_ERR_ARGUMENT);
  CHECK(ks_putd_factor(&f, 3, 2, A, 2, &o, w, iw) == KS_ERR_ARGUMENT);
  CHECK(ks_putd_factor(&f, 3, 2, NULL, 3, &o, w, iw) == KS_ERR_ARGUMENT);
  CHECK(ks_putd_factor(&f, 3, 2, A, 3, &o, NULL, iw) == KS_ERR_ARGUMENT);
  ks_putd_options bad = {(ks_putd_variant)7, KS_PUTD_PIVOT_NONE, 0.0};
  CHECK(ks_putd_factor(&f, 3, 2, A, 3, &bad, w, iw) == KS_ERR_ARGUMENT);
  /* NULL options = defaults (stable, no pivoting) */
  CHECK(ks_putd_factor(&f, 3, 2, A, 3, NULL, w, iw) == 0 && f.rank == 2 && f.variant == KS_PUTD_STABLE);
  /* a small block entirely on the stack, lda > n */
  double Ald[8] = {1, 2, 3, -99, 4, 5, 6, -99}, w2[64];
  int iw2[8];
  ks_putd g;
  CHECK(ks_putd_factor(&g, 3, 2, Ald, 4, &o, w2, iw2) == 0 && g.rank == 2);
  CHECK(memcmp(f.qr, g.qr, sizeof(double) * 6) == 0);
  /* m = 0: complement = I; n = 1 */
  CHECK(ks_putd_factor(&f, 3, 0, A, 3, &o, w, iw) == 0 && f.rank == 0);
  double C[9];
  ks_putd_complement(&f, C, 3);
  CHECK(C[0] == 1 && C[4] == 1 && C[8] == 1 && C[1] == 0);
  CHECK(ks_putd_factor(&f, 1, 1, A, 1, &o, w, iw) == 0 && f.rank == 1);
  /* n = 0: nothing to reflect, every column dependent; iwork still required for perm */
  CHECK(ks_putd_factor(&f, 0, 2, NULL, 1, &o, NULL, iw) == 0 && f.rank == 0 && iw[1] == 1);
  CHECK(ks_putd_factor(&f, 0, 2, NULL, 1, &o, NULL, NULL) == KS_ERR_ARGUMENT);
  CHECK(ks_putd_factor(&f, 3, 2, A, 3, &o, w, NULL) == KS_ERR_ARGUMENT);
  /* square full rank: empty complement; the last step has one entry */
  double Sq[4] = {0, 1, 1, 0};
  CHECK(ks_putd_factor(&f, 2, 2, Sq, 2, &o, w, iw) == 0 && f.rank == 2);
  /* canaries around exact sizes on random shapes (all options) */
  for (int t = 0; t < 40; t++) {
    int n = rng_int(1, 30), m = rng_int(1, 40);
    double *B = dalloc((size_t)m * n);
    make_matrix(B, m, n, t % 2 ? MK_DUPLICATE : MK_GAUSS);
    fac F;
    ks_putd_pivot p = m > n ? (ks_putd_pivot)(1 + t % 2) : (ks_putd_pivot)(t % 3);
    CHECK(fac_run(&F, B, n, m, (ks_putd_variant)(t % 2), p, 0.0) == 0);
    CHECK(fac_canaries_ok(&F));
    CHECK(F.f.rank <= (m < n ? m : n));
    fac_free(&F);
    free(B);
  }
  printf("workspace: %d checks\n", g_checks);
}

/* ---------------------------------------------------------------- main */

/* One named case. */
typedef struct {
  const char *name;
  void (*run)(void);
} test_case;

static const test_case g_cases[] = {
    {"paper", case_paper},           {"identities", case_identities},
    {"lapack_qr", case_lapack_qr},   {"random_stable", case_random_stable},
    {"svd_oracle", case_svd_oracle}, {"rank", case_rank},
    {"multipliers", case_multipliers}, {"cancellation", case_cancellation},
    {"workspace", case_workspace},
};

/* Run the case named by argv[1] (or all); exit status 1 if any check failed. */
int main(int argc, char **argv) {
  const char *want = argc > 1 ? argv[1] : "all";
  int ran = 0;
  for (size_t i = 0; i < sizeof g_cases / sizeof g_cases[0]; i++) {
    if (strcmp(want, "all") && strcmp(want, g_cases[i].name)) continue;
    g_rng = 0x9e3779b97f4a7c15ull ^ (uint64_t)(i + 1) * 0x2545f4914f6cdd1dull;
    g_cases[i].run();
    ran++;
  }
  if (!ran) {
    fprintf(stderr, "unknown case '%s'\n", want);
    return 2;
  }
  printf("%d checks, %d failed\n", g_checks, g_fail);
  return g_fail ? 1 : 0;
}
