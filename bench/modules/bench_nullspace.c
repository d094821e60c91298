/* Complements side by side (issue #5, bench/nullspace): the null-space bases
 * of a constraint matrix B (m x n) that the paper discusses, on the loop-block
 * matrices of the scenes (at their initial state) and on random matrices up
 * to 200 x 400, full rank, rank-deficient and ill-conditioned.
 *
 * Methods (each decides the rank itself, relative tolerance tol = 10 max(m,n) eps
 * on the singular-value scale unless said otherwise):
 *   putd_seed, putd_stable  ks_putd_factor on Bᵀ (norm pivoting) + ks_putd_complement (Hᵀ D₂)
 *   eig      zero-eigenvalue theorem: dsyrk BᵀB, dsyev; eigenvectors of eigenvalues
 *            <= tol λmax (on the eigenvalue scale: BᵀB cannot resolve σ < √eps σmax)
 *   svd      dgesvd (all of Vᵀ): right singular vectors of σ <= tol σmax
 *   lu       coordinate partitioning (Wehage–Haug): dgetrf on Bᵀ picks the dependent
 *            coordinates d, C = P [−B_d⁻¹ B_i; I] = P [−L₁⁻ᵀ L₂ᵀ; I] (dtrsm); when a pivot
 *            is below tol, the independent rows are chosen first by complete-pivoting
 *            Gaussian elimination and dgetrf is run on them
 *   qr       dgeqrf on Bᵀ + dormqr Q [0; I]: no rank decision (n − m columns)
 *   qrp      dgeqp3 on Bᵀ (column pivoting), rank from |R_kk|, dormqr Q [0; I]
 * Per method and matrix: median time to form the complement (input copy
 * included), the number of columns against the nullity (SVD), orthogonality
 * max |CᵀC − I|, and max_k ‖B c_k‖ / (‖B‖_F ‖c_k‖).
 *
 * Then the simulated error: the planar rhombic linkage of the paper (three
 * rods, ℓ = 0.5 m, 9 coordinates, 8 pin rows, θ0 = 20°), integrated by
 * fixed-step RK4 in the paper's reduced form G v̇ = R, G = [Cᵀ M; B],
 * R = [Cᵀ f; γ] (eq. 53–55), with C from each method at every stage; error of
 * θ every 0.01 s over [0, 1] s against eq. 83, from θ0 = 20° and from 89.9°
 * (next to the flat singular configuration). And the scene's own 3-D model
 * (rhombic_linkage.json, maximal coordinates, 18 speeds) in the same reduced
 * form, C from all 20 rows of its loop block (rank 17), B_active and J̇v from
 * the library (ks_maximal_rows, ks_maximal_gamma).
 *
 *   bench_nullspace SCENE_DIR [--reps N]
 * lines: bench=nullspace matrix=.. m=.. n=.. rank=.. method=.. median_s=.. ncol=.. orth=.. bc=..
 *        bench=nullspace_sim theta0_deg=.. method=.. h=.. error=.. drift=.. wall_s=..
 *        bench=nullspace_sim3d method=.. h=.. error=.. drift=.. wall_s=.. */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "linalg/block_columns.h"
#include "model/joint_rows.h"
#include "kanesim/exact.h"
#include "kanesim/model.h"
#include "kanesim/putd.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "base/spatial.h"

/* LAPACK and BLAS (Fortran interface; hidden string lengths at the end). */
void dsyrk_(const char *uplo, const char *trans, const int *n, const int *k, const double *alpha,
            const double *a, const int *lda, const double *beta, double *c, const int *ldc, size_t, size_t);
void dsyev_(const char *jobz, const char *uplo, const int *n, double *a, const int *lda, double *w,
            double *work, const int *lwork, int *info, size_t, size_t);
void dgesvd_(const char *jobu, const char *jobvt, const int *m, const int *n, double *a, const int *lda,
             double *s, double *u, const int *ldu, double *vt, const int *ldvt, double *work, const int *lwork,
             int *info, size_t, size_t);
void dgetrf_(const int *m, const int *n, double *a, const int *lda, int *ipiv, int *info);
void dtrsm_(const char *side, const char *uplo, const char *transa, const char *diag, const int *m, const int *n,
            const double *alpha, const double *a, const int *lda, double *b, const int *ldb, size_t, size_t,
            size_t, size_t);
void dgeqrf_(const int *m, const int *n, double *a, const int *lda, double *tau, double *work, const int *lwork,
             int *info);
void dgeqp3_(const int *m, const int *n, double *a, const int *lda, int *jpvt, double *tau, double *work,
             const int *lwork, int *info);
void dormqr_(const char *side, const char *trans, const int *m, const int *n, const int *k, const double *a,
             const int *lda, const double *tau, double *c, const int *ldc, double *work, const int *lwork,
             int *info, size_t, size_t);
void dorgqr_(const int *m, const int *n, const int *k, double *a, const int *lda, const double *tau, double *work,
             const int *lwork, int *info);
void dgesv_(const int *n, const int *nrhs, double *a, const int *lda, int *ipiv, double *b, const int *ldb,
            int *info);

#define KS_HALF_PI 1.5707963267948966
#define NMAX 640
#define LWORK (64 * NMAX * NMAX / 8 + 64 * NMAX)

/* Workspace for every method, sized for n, m <= NMAX. */
typedef struct {
  double *a;      /* (NMAX x NMAX) copy of the input / factor */
  double *g;      /* (NMAX x NMAX) Gram matrix, Q, or the SVD's Vᵀ */
  double *w;      /* (NMAX) eigenvalues, singular values, tau */
  double *work;   /* (LWORK) */
  double *pw;     /* PUTD workspace */
  int *iw;        /* (4 NMAX) pivots */
} wspace;

/* The methods. */
enum { M_PUTD_SEED, M_PUTD_STABLE, M_EIG, M_SVD, M_LU, M_QR, M_QRP, NMETHOD };
static const char *method_name[NMETHOD] = {"putd_seed", "putd_stable", "eig", "svd", "lu", "qr", "qrp"};

static volatile double g_sink; /* keeps results alive */

/* Seconds on the monotonic clock. */
static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Uniform in (-1, 1) from a 64-bit LCG. */
static double rand_unit(uint64_t *st) {
  *st = *st * 6364136223846793005ull + 1442695040888963407ull;
  return 2.0 * ((double)(*st >> 11) * 0x1.0p-53) - 1.0;
}

/* Allocate or exit (a program, not the library). */
static void *xmalloc(size_t bytes) {
  void *p = calloc(1, bytes ? bytes : 1);
  if (!p) {
    fprintf(stderr, "bench_nullspace: out of memory\n");
    exit(2);
  }
  return p;
}

/* Relative rank tolerance on the singular-value scale. */
static double rank_tol(int m, int n) { return 10.0 * (m > n ? m : n) * DBL_EPSILON; }

/* Independent rows of B (m x n, row-major) by complete-pivoting Gaussian
 * elimination on a copy in a: rows[0..r) get their indices; returns r. */
static int indep_rows_complete_pivot(int m, int n, const double *B, double *a, int *rows, int *cols) {
  memcpy(a, B, sizeof(double) * (size_t)m * (size_t)n);
  for (int i = 0; i < m; i++) rows[i] = i;
  for (int j = 0; j < n; j++) cols[j] = j;
  double first = 0, tol = rank_tol(m, n);
  int k = 0;
  for (; k < m && k < n; k++) {
    int pi = k, pj = k;
    double best = 0;
    for (int i = k; i < m; i++)
      for (int j = k; j < n; j++)
        if (fabs(a[i * n + j]) > best) best = fabs(a[i * n + j]), pi = i, pj = j;
    if (k == 0) first = best;
    if (best <= tol * first || best == 0) break;
    if (pi != k) {
      for (int j = 0; j < n; j++) {
        double t = a[k * n + j];
        a[k * n + j] = a[pi * n + j];
        a[pi * n + j] = t;
      }
      int t = rows[k];
      rows[k] = rows[pi];
      rows[pi] = t;
    }
    if (pj != k) {
      for (int i = 0; i < m; i++) {
        double t = a[i * n + k];
        a[i * n + k] = a[i * n + pj];
        a[i * n + pj] = t;
      }
      int t = cols[k];
      cols[k] = cols[pj];
      cols[pj] = t;
    }
    for (int i = k + 1; i < m; i++) {
      double f = a[i * n + k] / a[k * n + k];
      if (f != 0)
        for (int j = k; j < n; j++) a[i * n + j] -= f * a[k * n + j];
    }
  }
  return k;
}

/* LU coordinate partitioning on the rows rows[0..r) of B: C (n x (n − r),
 * column-major, ldc n) = P [−L₁⁻ᵀ L₂ᵀ; I]. Returns n − r, or −1 if a pivot is
 * below tol (the rows are dependent). */
static int lu_partition(int m, int n, const double *B, const int *rows, int r, double *C, wspace *w) {
  double *a = w->a; /* Bᵀ restricted to the rows: n x r, column-major */
  for (int k = 0; k < r; k++) memcpy(a + (size_t)k * n, B + (size_t)rows[k] * n, sizeof(double) * (size_t)n);
  int info, *ipiv = w->iw, *perm = w->iw + NMAX;
  dgetrf_(&n, &r, a, &n, ipiv, &info);
  double umax = 0, umin = INFINITY;
  for (int k = 0; k < r; k++) {
    umax = fmax(umax, fabs(a[(size_t)k * n + k]));
    umin = fmin(umin, fabs(a[(size_t)k * n + k]));
  }
  if (info > 0 || umin <= rank_tol(m, n) * umax) return -1;
  for (int i = 0; i < n; i++) perm[i] = i;
  for (int k = 0; k < r; k++) {
    int p = ipiv[k] - 1, t = perm[k];
    perm[k] = perm[p];
    perm[p] = t;
  }
  /* X = L₂ᵀ (r x (n − r)) into the g buffer, then X := L₁⁻ᵀ X, C_d = −X */
  int nc = n - r;
  double *X = w->g, one = 1.0;
  for (int j = 0; j < nc; j++)
    for (int k = 0; k < r; k++) X[(size_t)j * r + k] = a[(size_t)k * n + r + j];
  if (nc > 0 && r > 0) dtrsm_("L", "L", "T", "U", &r, &nc, &one, a, &n, X, &r, 1, 1, 1, 1);
  for (int j = 0; j < nc; j++) {
    double *c = C + (size_t)j * n;
    for (int i = 0; i < n; i++) c[i] = 0;
    for (int k = 0; k < r; k++) c[perm[k]] = -X[(size_t)j * r + k];
    c[perm[r + j]] = 1.0;
  }
  return nc;
}

/* Complement of B (m x n, row-major) by method `meth` into C (n x ncol,
 * column-major, ldc n). Returns ncol. */
static int complement(int meth, int m, int n, const double *B, double *C, wspace *w) {
  int info, lw = LWORK;
  double tol = rank_tol(m, n);
  switch (meth) {
  case M_PUTD_SEED:
  case M_PUTD_STABLE: {
    ks_putd f;
    ks_putd_options o = {meth == M_PUTD_SEED ? KS_PUTD_SEED : KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, 0.0};
    ks_putd_factor(&f, n, m, B, n, &o, w->pw, w->iw);
    ks_putd_complement(&f, C, n);
    return n - f.rank;
  }
  case M_EIG: {
    double one = 1, zero = 0;
    dsyrk_("U", "N", &n, &m, &one, B, &n, &zero, w->g, &n, 1, 1); /* Bᵀ B = A Aᵀ, A = Bᵀ (n x m) */
    dsyev_("V", "U", &n, w->g, &n, w->w, w->work, &lw, &info, 1, 1);
    double lmax = fabs(w->w[n - 1]);
    int nc = 0;
    while (nc < n && w->w[nc] <= tol * lmax) nc++;
    memcpy(C, w->g, sizeof(double) * (size_t)n * (size_t)nc);
    return nc;
  }
  case M_SVD: {
    double *a = w->a; /* B column-major (m x n) */
    for (int i = 0; i < m; i++)
      for (int j = 0; j < n; j++) a[(size_t)j * m + i] = B[(size_t)i * n + j];
    int one = 1;
    dgesvd_("N", "A", &m, &n, a, &m, w->w, NULL, &one, w->g, &n, w->work, &lw, &info, 1, 1);
    int r = 0, k = m < n ? m : n;
    while (r < k && w->w[r] > tol * w->w[0]) r++;
    for (int j = 0; j < n - r; j++)
      for (int i = 0; i < n; i++) C[(size_t)j * n + i] = w->g[(size_t)i * n + r + j];
    return n - r;
  }
  case M_LU: {
    int *rows = w->iw + 2 * NMAX;
    for (int i = 0; i < m; i++) rows[i] = i;
    int nc = lu_partition(m, n, B, rows, m, C, w);
    if (nc >= 0) return nc;
    int r = indep_rows_complete_pivot(m, n, B, w->a, rows, w->iw + 3 * NMAX);
    return lu_partition(m, n, B, rows, r, C, w);
  }
  case M_QR:
  case M_QRP: {
    double *a = w->a;
    memcpy(a, B, sizeof(double) * (size_t)m * (size_t)n);
    int r = m < n ? m : n;
    if (meth == M_QR) {
      dgeqrf_(&n, &m, a, &n, w->w, w->work, &lw, &info);
    } else {
      for (int j = 0; j < m; j++) w->iw[j] = 0;
      dgeqp3_(&n, &m, a, &n, w->iw, w->w, w->work, &lw, &info);
      double r11 = fabs(a[0]);
      int k = 0;
      while (k < r && fabs(a[(size_t)k * n + k]) > tol * r11) k++;
      r = k;
    }
    int nc = n - r;
    for (int j = 0; j < nc; j++) {
      double *c = C + (size_t)j * n;
      for (int i = 0; i < n; i++) c[i] = 0;
      c[r + j] = 1.0;
    }
    if (nc > 0 && r > 0) dormqr_("L", "N", &n, &nc, &r, a, &n, w->w, C, &n, w->work, &lw, &info, 1, 1);
    return nc;
  }
  }
  return -1;
}

/* Orthogonality max |CᵀC − I| and max_k ‖B c_k‖ / (‖B‖_F ‖c_k‖). */
static void quality(int m, int n, const double *B, const double *C, int nc, double *orth, double *bc) {
  double bf = 0;
  for (size_t i = 0; i < (size_t)m * n; i++) bf += B[i] * B[i];
  bf = sqrt(bf);
  *orth = 0;
  *bc = 0;
  for (int a = 0; a < nc; a++) {
    const double *ca = C + (size_t)a * n;
    for (int b = a; b < nc; b++) {
      const double *cb = C + (size_t)b * n;
      double d = 0;
      for (int i = 0; i < n; i++) d += ca[i] * cb[i];
      *orth = fmax(*orth, fabs(d - (a == b)));
    }
    double s = 0, cn = 0;
    for (int i = 0; i < n; i++) cn += ca[i] * ca[i];
    for (int i = 0; i < m; i++) {
      double d = 0;
      for (int j = 0; j < n; j++) d += B[(size_t)i * n + j] * ca[j];
      s += d * d;
    }
    *bc = fmax(*bc, sqrt(s) / (bf * sqrt(cn)));
  }
}

/* Compare doubles for qsort. */
static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Every method on one matrix: one line each. */
static void measure(const char *name, int m, int n, const double *B, int reps, double *C, wspace *w) {
  int nullity = complement(M_SVD, m, n, B, C, w);
  for (int meth = 0; meth < NMETHOD; meth++) {
    double t0 = now_s();
    int nc = complement(meth, m, n, B, C, w);
    double one = now_s() - t0;
    int inner = one > 0 ? (int)(2e-3 / one) + 1 : 1000;
    if (inner > 20000) inner = 20000;
    double t[64];
    for (int r = 0; r < reps; r++) {
      double a = now_s();
      for (int i = 0; i < inner; i++) nc = complement(meth, m, n, B, C, w);
      t[r] = (now_s() - a) / inner;
    }
    qsort(t, (size_t)reps, sizeof(double), cmp_double);
    double orth, bc;
    g_sink = C[0];
    quality(m, n, B, C, nc, &orth, &bc);
    printf("bench=nullspace matrix=%s m=%d n=%d rank=%d method=%s median_s=%.4e ncol=%d nullity=%d orth=%.2e "
           "bc=%.2e reps=%d inner=%d\n", name, m, n, n - nullity, method_name[meth], t[reps / 2], nc, nullity, orth,
           bc, reps, inner);
    fflush(stdout);
  }
}

/* Loop-block constraint matrices of a scene at its initial state. */
static void scene_blocks(const char *label, const char *path, int reps, double *B, double *C, wspace *w) {
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  if (ks_scene_load_file(path, &sc, &err) || ks_model_compile(sc, &m, &err)) {
    fprintf(stderr, "%s: %s\n", path, err.text);
    ks_scene_free(&sc);
    return;
  }
  double *xpos = xmalloc(sizeof(double) * 3 * (size_t)m->nbody), *xmat = xmalloc(sizeof(double) * 9 * (size_t)m->nbody);
  int *col = xmalloc(sizeof(int) * (size_t)m->nbody);
  for (int b = 0; b < m->nbody; b++) col[b] = -1;
  ks_body_poses(m, m->q0, xpos, xmat);
  for (int k = 0; k < m->nblock; k++) {
    const int *rows = m->block_rows + m->block_rowadr[k];
    int nr = m->block_rowadr[k + 1] - m->block_rowadr[k];
    int nc = ks_block_columns(m, rows, nr, col);
    if (nr > NMAX || nc > NMAX) {
      printf("bench=nullspace matrix=%s_block%d m=%d n=%d status=too_large\n", label, k, nr, nc);
      ks_block_columns_clear(m, rows, nr, col);
      continue;
    }
    memset(B, 0, sizeof(double) * (size_t)nr * (size_t)nc);
    for (int i = 0; i < nr; i++) {
      int r = rows[i], j = m->row_joint[r];
      double phi, Jp[6], Jc[6];
      ks_row_eval(m, r, xpos, xmat, &phi, Jp, Jc);
      int bodies[2] = {m->joint_parent[j], m->joint_child[j]};
      const double *Js[2] = {Jp, Jc};
      for (int s = 0; s < 2; s++) {
        int b = bodies[s];
        if (b < 0) continue;
        int w6 = m->body_particle[b] ? 3 : 6;
        for (int c = 0; c < w6; c++) B[(size_t)i * nc + col[b] + c] += Js[s][c];
      }
    }
    ks_block_columns_clear(m, rows, nr, col);
    char name[128];
    snprintf(name, sizeof name, "%s_block%d", label, k);
    measure(name, nr, nc, B, reps, C, w);
  }
  free(xpos), free(xmat), free(col);
  ks_model_free(&m);
  ks_scene_free(&sc);
}

/* Random m x n matrix: kind 0 uniform (full rank), 1 rank r (product of
 * uniform m x r and r x n), 2 singular values 1 .. 1e-8 geometric (full rank),
 * 3 near the unit rows [I + 1e-9 E, 1e-9 F] (E, F uniform): every column of Bᵀ
 * close to a positive unit vector, where the paper's sign choice cancels. */
static void random_matrix(int m, int n, int kind, int r, uint64_t seed, double *B, wspace *w) {
  uint64_t st = seed;
  if (kind == 0 || kind == 3) {
    for (size_t i = 0; i < (size_t)m * n; i++) B[i] = rand_unit(&st) * (kind == 3 ? 1e-9 : 1.0);
    if (kind == 3)
      for (int i = 0; i < m; i++) B[(size_t)i * n + i] += 1.0;
    return;
  }
  if (kind == 1) {
    double *X = w->a, *Y = w->g;
    for (size_t i = 0; i < (size_t)m * r; i++) X[i] = rand_unit(&st);
    for (size_t i = 0; i < (size_t)r * n; i++) Y[i] = rand_unit(&st);
    for (int i = 0; i < m; i++)
      for (int j = 0; j < n; j++) {
        double s = 0;
        for (int k = 0; k < r; k++) s += X[(size_t)i * r + k] * Y[(size_t)k * n + j];
        B[(size_t)i * n + j] = s / sqrt((double)r);
      }
    return;
  }
  /* U (m x m) and V (n x m) orthonormal from QR of random matrices: B = U Σ Vᵀ */
  int info, lw = LWORK;
  double *U = xmalloc(sizeof(double) * (size_t)m * m), *V = xmalloc(sizeof(double) * (size_t)n * m);
  for (size_t i = 0; i < (size_t)m * m; i++) U[i] = rand_unit(&st);
  for (size_t i = 0; i < (size_t)n * m; i++) V[i] = rand_unit(&st);
  dgeqrf_(&m, &m, U, &m, w->w, w->work, &lw, &info);
  dorgqr_(&m, &m, &m, U, &m, w->w, w->work, &lw, &info);
  dgeqrf_(&n, &m, V, &n, w->w, w->work, &lw, &info);
  dorgqr_(&n, &m, &m, V, &n, w->w, w->work, &lw, &info);
  for (int i = 0; i < m; i++)
    for (int j = 0; j < n; j++) {
      double s = 0;
      for (int k = 0; k < m; k++) s += U[(size_t)k * m + i] * pow(1e-8, (double)k / (m - 1)) * V[(size_t)k * n + j];
      B[(size_t)i * n + j] = s;
    }
  free(U), free(V);
}

/* ------------------------------------------- the rhombic linkage, reduced form */

/* Planar rhombic linkage: rods k = 0..2 with (x, y, φ), ℓ = 0.5, m = 1,
 * I = mℓ²/12; pins: ground O1 = (0,0) to rod 0 at (−ℓ/2, 0); rod 0 (ℓ/2, 0) to
 * rod 1 (−ℓ/2, 0); rod 1 (ℓ/2, 0) to rod 2 (ℓ/2, 0); rod 2 (−ℓ/2, 0) to ground
 * P0 = (ℓ, 0). θ = φ0 + π/2. */
static const double RL = 0.5, RG = 9.81;
static const int pin_a[4] = {-1, 0, 1, 2}, pin_b[4] = {0, 1, 2, -1};
static const double pin_sa[4] = {0, 0.25, 0.25, -0.25}, pin_sb[4] = {-0.25, -0.25, 0.25, 0};
static const double pin_ground[4][2] = {{0, 0}, {0, 0}, {0, 0}, {0.5, 0}};

/* B (8 x 9, row-major), γ (8) with B v̇ = γ, and the position residual φ (8). */
static void rhombic_rows(const double *q, const double *v, double *B, double *gam, double *phi) {
  memset(B, 0, sizeof(double) * 72);
  for (int p = 0; p < 4; p++) {
    double pa[2] = {pin_ground[p][0], pin_ground[p][1]}, pb[2] = {pin_ground[p][0], pin_ground[p][1]};
    double ga[2] = {0, 0}, gb[2] = {0, 0};
    for (int s = 0; s < 2; s++) {
      int b = s ? pin_b[p] : pin_a[p];
      double sx = s ? pin_sb[p] : pin_sa[p];
      if (b < 0) continue;
      double c = cos(q[3 * b + 2]), sn = sin(q[3 * b + 2]), w = v[3 * b + 2];
      double Rs[2] = {c * sx, sn * sx}, sign = s ? -1.0 : 1.0;
      double *pt = s ? pb : pa, *gg = s ? gb : ga;
      pt[0] = q[3 * b] + Rs[0];
      pt[1] = q[3 * b + 1] + Rs[1];
      gg[0] = w * w * Rs[0];
      gg[1] = w * w * Rs[1];
      for (int d = 0; d < 2; d++) B[(2 * p + d) * 9 + 3 * b + d] = sign;
      B[(2 * p) * 9 + 3 * b + 2] = sign * -Rs[1]; /* E R s = (−(Rs)_y, (Rs)_x) */
      B[(2 * p + 1) * 9 + 3 * b + 2] = sign * Rs[0];
    }
    for (int d = 0; d < 2; d++) {
      phi[2 * p + d] = pa[d] - pb[d];
      gam[2 * p + d] = ga[d] - gb[d]; /* d²/dt² of R s is −φ̇² R s */
    }
  }
}

/* Speeds' derivatives from the reduced equations G v̇ = R with the complement
 * of `meth`. Returns 0, or −1 when the complement does not have one column. */
static int rhombic_accel(int meth, const double *q, const double *v, double *vdot, wspace *w) {
  double B[72], gam[8], phi[8], C[81], G[81], R[9];
  const double mass[3] = {1, 1, 1.0 / 12 * RL * RL};
  rhombic_rows(q, v, B, gam, phi);
  int nc = complement(meth, 8, 9, B, C, w);
  if (nc != 1) return -1;
  /* G column-major 9 x 9: row 0 = Cᵀ M, rows 1..8 = B */
  for (int j = 0; j < 9; j++) {
    G[j * 9] = C[j] * mass[j % 3];
    for (int i = 0; i < 8; i++) G[j * 9 + 1 + i] = B[i * 9 + j];
  }
  R[0] = 0;
  for (int k = 0; k < 3; k++) R[0] += C[3 * k + 1] * -RG; /* f = (0, −m g, 0) per rod */
  for (int i = 0; i < 8; i++) R[1 + i] = gam[i];
  int n9 = 9, one = 1, info, ipiv[9];
  dgesv_(&n9, &one, G, &n9, ipiv, R, &n9, &info);
  if (info) return -1;
  memcpy(vdot, R, sizeof R);
  return 0;
}

/* RK4 with step h over [0, 1] s from rest at th0; max |θ − θ_exact| every
 * 0.01 s, final position residual. Returns 0, or −1 on a failed complement. */
static int rhombic_sim(int meth, double th0, double h, double *err, double *drift, wspace *w) {
  const double omega = sqrt(6 * RG / (5 * RL));
  double y[18] = {0}, k[4][18], yt[18];
  /* rod 0 from O1 along (sin θ, −cos θ), rod 1 horizontal, rod 2 parallel to rod 0 */
  double ex = sin(th0), ey = -cos(th0);
  double st[9] = {0.25 * ex, 0.25 * ey, th0 - KS_HALF_PI, RL * ex + 0.25, RL * ey, 0, RL + 0.25 * ex, 0.25 * ey,
                  th0 - KS_HALF_PI};
  memcpy(y, st, sizeof st);
  int nsub = (int)lround(0.01 / h);
  *err = 0;
  for (int out = 1; out <= 100; out++) {
    for (int s = 0; s < nsub; s++) {
      static const double c[4] = {0, 0.5, 0.5, 1};
      for (int stg = 0; stg < 4; stg++) {
        for (int i = 0; i < 18; i++) yt[i] = y[i] + (stg ? c[stg] * h * k[stg - 1][i] : 0);
        memcpy(k[stg], yt + 9, sizeof(double) * 9);
        if (rhombic_accel(meth, yt, yt + 9, k[stg] + 9, w)) return -1;
      }
      for (int i = 0; i < 18; i++) y[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
    double th;
    ks_exact_pendulum(th0, omega, 0.01 * out, &th, NULL, NULL);
    *err = fmax(*err, fabs(y[2] + KS_HALF_PI - th));
  }
  double B[72], gam[8], phi[8];
  rhombic_rows(y, y + 9, B, gam, phi);
  *drift = 0;
  for (int i = 0; i < 8; i++) *drift = fmax(*drift, fabs(phi[i]));
  return 0;
}

/* ------------------------- the rhombic scene in 3-D maximal coordinates */

/* Speeds' derivatives of the compiled 3-D scene (maximal coordinates, v world,
 * ω body) from G v̇ = R, G = [Cᵀ M; B_active], R = [Cᵀ (f − ω × I ω); −J̇v],
 * C from `meth` on ALL rows of the loop block (20 x 18, rank 17: the three
 * out-of-plane rows of a planar loop are dependent, so each method must
 * decide the rank). Returns 0, or −1 when the complement has the wrong size. */
static int scene_accel(int meth, ks_maximal *e, const double *q, const double *v, double *vdot, double *B,
                       double *C, wspace *w) {
  const ks_model *m = e->m;
  int nv = m->nv, nr = m->nrow, na = m->nrow_active;
  ks_maximal_kinematics(e, q, v);
  ks_maximal_rows(e);
  ks_maximal_gamma(e);
  ks_maximal_forces(e, 0.0, q, v);
  memset(B, 0, sizeof(double) * (size_t)nr * (size_t)nv);
  for (int r = 0; r < nr; r++) {
    int j = m->row_joint[r], bodies[2] = {m->joint_parent[j], m->joint_child[j]};
    double phi, J[2][6];
    ks_row_eval(m, r, e->xpos, e->xmat, &phi, J[0], J[1]);
    for (int sd = 0; sd < 2; sd++)
      if (bodies[sd] >= 0)
        for (int c = 0; c < 6; c++) B[(size_t)r * nv + m->body_vadr[bodies[sd]] + c] += J[sd][c];
  }
  int nc = complement(meth, nr, nv, B, C, w);
  if (nc != nv - na) return -1;
  static double G[64 * 64], R[64];
  double f[64];
  memcpy(f, e->force, sizeof(double) * (size_t)nv);
  for (int b = 0; b < m->nbody; b++) {
    double Iw[3], g[3];
    const double *om = v + m->body_vadr[b] + 3;
    ks_mat3_mulvec(Iw, m->body_inertia + 9 * b, om);
    ks_vec3_cross(g, om, Iw);
    for (int i = 0; i < 3; i++) f[m->body_vadr[b] + 3 + i] -= g[i];
  }
  /* M C column by column (M block diagonal: m I3, body inertia) */
  for (int k = 0; k < nc; k++) {
    const double *ck = C + (size_t)k * nv;
    R[k] = 0;
    for (int i = 0; i < nv; i++) R[k] += ck[i] * f[i];
    for (int b = 0; b < m->nbody; b++) {
      int o = m->body_vadr[b];
      const double *I = m->body_inertia + 9 * b;
      for (int i = 0; i < 3; i++) {
        G[(o + i) * nv + k] = m->body_mass[b] * ck[o + i];
        G[(o + 3 + i) * nv + k] = I[3 * i] * ck[o + 3] + I[3 * i + 1] * ck[o + 4] + I[3 * i + 2] * ck[o + 5];
      }
    }
  }
  for (int a = 0; a < na; a++) {
    for (int i = 0; i < nv; i++) G[i * nv + nc + a] = B[(size_t)m->active_row[a] * nv + i];
    R[nc + a] = -e->gamma[a];
  }
  int one = 1, info, ipiv[64];
  dgesv_(&nv, &one, G, &nv, ipiv, R, &nv, &info);
  if (info) return -1;
  memcpy(vdot, R, sizeof(double) * (size_t)nv);
  return 0;
}

/* q̇ of the maximal coordinates: ṙ = v, quaternion ½ q ⊗ (0, ω_body). */
static void scene_qdot(const ks_model *m, const double *q, const double *v, double *qd) {
  for (int b = 0; b < m->nbody; b++) {
    const double *qb = q + m->body_qadr[b], *vb = v + m->body_vadr[b];
    double *d = qd + m->body_qadr[b], om[4] = {0, vb[3], vb[4], vb[5]}, r[4];
    for (int i = 0; i < 3; i++) d[i] = vb[i];
    ks_quat_mul(r, qb + 3, om);
    for (int i = 0; i < 4; i++) d[3 + i] = 0.5 * r[i];
  }
}

/* RK4 of the compiled rhombic scene (path) with step h over [0, 1] s;
 * quaternions normalised after each step; max error of θ (from rod1's mass
 * centre, pin1 at the origin) every 0.01 s against eq. 83. */
static int scene_sim(int meth, const char *path, double h, double *err, double *drift, wspace *w) {
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_error er = {0};
  if (ks_scene_load_file(path, &sc, &er) || ks_model_compile(sc, &m, &er)) {
    fprintf(stderr, "%s: %s\n", path, er.text);
    ks_scene_free(&sc);
    return -2;
  }
  ks_maximal e;
  ks_maximal_init(&e, m);
  int nq = m->nq, nv = m->nv, ny = nq + nv, rc = 0;
  double *y = xmalloc(sizeof(double) * (size_t)ny), *yt = xmalloc(sizeof(double) * (size_t)ny);
  double *k[4], *B = xmalloc(sizeof(double) * (size_t)m->nrow * nv), *C = xmalloc(sizeof(double) * (size_t)nv * nv);
  for (int i = 0; i < 4; i++) k[i] = xmalloc(sizeof(double) * (size_t)ny);
  memcpy(y, m->q0, sizeof(double) * (size_t)nq);
  memcpy(y + nq, m->v0, sizeof(double) * (size_t)nv);
  const double th0 = 0.3490658503988659, omega = sqrt(6 * 9.81 / (5 * 0.5));
  int nsub = (int)lround(0.01 / h);
  *err = 0;
  for (int out = 1; out <= 100 && !rc; out++) {
    for (int s = 0; s < nsub && !rc; s++) {
      static const double c[4] = {0, 0.5, 0.5, 1};
      for (int stg = 0; stg < 4 && !rc; stg++) {
        for (int i = 0; i < ny; i++) yt[i] = y[i] + (stg ? c[stg] * h * k[stg - 1][i] : 0);
        scene_qdot(m, yt, yt + nq, k[stg]);
        rc = scene_accel(meth, &e, yt, yt + nq, k[stg] + nq, B, C, w);
      }
      if (rc) break;
      for (int i = 0; i < ny; i++) y[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
      for (int b = 0; b < m->nbody; b++) ks_quat_normalize(y + m->body_qadr[b] + 3);
    }
    double th;
    ks_exact_pendulum(th0, omega, 0.01 * out, &th, NULL, NULL);
    const double *r1 = y + m->body_qadr[0];
    *err = fmax(*err, fabs(atan2(r1[0], -r1[1]) - th));
  }
  double pos, vel;
  ks_maximal_violation(&e, y, y + nq, &pos, &vel);
  *drift = pos;
  for (int i = 0; i < 4; i++) free(k[i]);
  free(y), free(yt), free(B), free(C);
  ks_maximal_free(&e);
  ks_model_free(&m);
  ks_scene_free(&sc);
  return rc;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: bench_nullspace SCENE_DIR [--reps N]\n");
    return 2;
  }
  int reps = 7;
  for (int i = 2; i + 1 < argc; i += 2)
    if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
  if (reps < 1) reps = 1;
  if (reps > 64) reps = 64;
  wspace w;
  w.a = xmalloc(sizeof(double) * NMAX * NMAX);
  w.g = xmalloc(sizeof(double) * NMAX * NMAX);
  w.w = xmalloc(sizeof(double) * NMAX);
  w.work = xmalloc(sizeof(double) * LWORK);
  w.pw = xmalloc(sizeof(double) * ks_putd_workspace(NMAX, NMAX));
  w.iw = xmalloc(sizeof(int) * 4 * NMAX);
  double *B = xmalloc(sizeof(double) * NMAX * NMAX), *C = xmalloc(sizeof(double) * NMAX * NMAX);
  /* loop blocks of the scenes */
  static const char *scenes[][2] = {{"rhombic", "rhombic_linkage.json"}, {"four_bar", "four_bar.json"},
                                    {"slider_crank", "slider_crank.json"}, {"andrews", "iftomm_andrews.json"},
                                    {"bricard", "iftomm_bricard.json"}, {"pendulum", "iftomm_simple_pendulum.json"}};
  char path[4096];
  for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
    snprintf(path, sizeof path, "%s/%s", argv[1], scenes[i][1]);
    scene_blocks(scenes[i][0], path, reps, B, C, &w);
  }
  {
    char tmpl[] = "/tmp/kanesim_ns_fourbars_XXXXXX";
    int fd = mkstemp(tmpl);
    FILE *f = fdopen(fd, "w");
    ks_gen_fourbars_write(f, 40);
    fclose(f);
    scene_blocks("fourbars40", tmpl, reps, B, C, &w);
    remove(tmpl);
  }
  /* random */
  static const int sizes[][4] = {{6, 12, 0, 0},     {20, 40, 0, 0},     {50, 100, 0, 0},  {100, 200, 0, 0},
                                 {200, 400, 0, 0},  {50, 100, 1, 40},   {200, 400, 1, 150}, {100, 200, 2, 0},
                                 {200, 400, 2, 0},  {20, 40, 3, 0},    {200, 400, 3, 0}};
  for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
    int m = sizes[i][0], n = sizes[i][1], kind = sizes[i][2], r = sizes[i][3];
    char name[64];
    if (kind == 0) snprintf(name, sizeof name, "random_%dx%d", m, n);
    if (kind == 1) snprintf(name, sizeof name, "random_%dx%d_rank%d", m, n, r);
    if (kind == 2) snprintf(name, sizeof name, "random_%dx%d_cond1e8", m, n);
    if (kind == 3) snprintf(name, sizeof name, "near_unit_%dx%d", m, n);
    random_matrix(m, n, kind, r, 12345u + (uint64_t)i, B, &w);
    measure(name, m, n, B, m >= 200 ? (reps < 5 ? reps : 5) : reps, C, &w);
  }
  /* simulated error with each complement: θ0 = 20° (the paper's run) and
   * θ0 = 89.9°, released next to the singular flat configuration (θ = 90°, all
   * rods on the horizontal axis), where B's smallest singular value is ~ cos θ */
  static const double th0s[2] = {0.3490658503988659, 1.5690509975429023};
  for (int c = 0; c < 2; c++)
    for (int meth = 0; meth < NMETHOD; meth++)
      for (double h = 1e-2; h > 0.5e-4; h /= 10) {
        double err, drift, t0 = now_s();
        int rc = rhombic_sim(meth, th0s[c], h, &err, &drift, &w);
        double wall = now_s() - t0;
        if (rc)
          printf("bench=nullspace_sim theta0_deg=%.1f method=%s h=%.0e status=failed reason=\"complement without "
                 "one column\"\n", th0s[c] * 180 / 3.141592653589793, method_name[meth], h);
        else
          printf("bench=nullspace_sim theta0_deg=%.1f method=%s h=%.0e status=ok error=%.3e drift=%.3e wall_s=%.4f\n",
                 th0s[c] * 180 / 3.141592653589793, method_name[meth], h, err, drift, wall);
        fflush(stdout);
      }
  /* the same with the scene's own 3-D model: the complement of the full,
   * rank-deficient loop block (20 x 18, rank 17) */
  snprintf(path, sizeof path, "%s/rhombic_linkage.json", argv[1]);
  for (int meth = 0; meth < NMETHOD; meth++)
    for (double h = 1e-2; h > 0.5e-4; h /= 10) {
      double err, drift, t0 = now_s();
      int rc = scene_sim(meth, path, h, &err, &drift, &w);
      double wall = now_s() - t0;
      if (rc)
        printf("bench=nullspace_sim3d method=%s h=%.0e status=failed reason=\"complement of the wrong size (the "
               "method found no rank deficiency)\"\n", method_name[meth], h);
      else
        printf("bench=nullspace_sim3d method=%s h=%.0e status=ok error=%.3e drift=%.3e wall_s=%.4f\n",
               method_name[meth], h, err, drift, wall);
      fflush(stdout);
    }
  free(w.a), free(w.g), free(w.w), free(w.work), free(w.pw), free(w.iw), free(B), free(C);
  return 0;
}
