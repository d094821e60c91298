/* Pseudo-uptriangular decomposition (PUTD, paper section III): dense kernel.
 *
 * Householder reflections H(q) = I - 2 u uᵀ applied to A = Bᵀ column by
 * column, H kept implicit (one unit vector per step). Two sign choices for
 * the target w(q): the paper's positive pivot (eq. 26, computed literally as
 * u = (w - x)/‖w - x‖, cancellation included) and the stable one (pivot sign
 * opposite to x_q). Optional column pivoting for rank detection.
 *
 * No heap: every array lives in the caller's workspace.
 */
#include "kanesim/putd.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "kanesim/status.h"

/* Below this sum of squares (or above the next) the plain 2-norm is redone scaled. */
#define KS_PUTD_SSQ_TINY 1e-290
#define KS_PUTD_SSQ_HUGE 1e290

/* Smaller of two ints. */
static int ks_imin(int a, int b) { return a < b ? a : b; }

/* Larger of two ints. */
static int ks_imax(int a, int b) { return a > b ? a : b; }

/* 2-norm of x[0..len), safe from overflow and underflow. */
static double ks_vec_norm(const double *x, int len) {
  double ssq = 0.0;
  for (int i = 0; i < len; i++) ssq += x[i] * x[i];
  if (ssq > KS_PUTD_SSQ_TINY && ssq < KS_PUTD_SSQ_HUGE) return sqrt(ssq);
  double big = 0.0;
  for (int i = 0; i < len; i++) {
    double a = fabs(x[i]);
    if (a > big) big = a;
  }
  if (big == 0.0 || !isfinite(big)) return big;
  ssq = 0.0;
  for (int i = 0; i < len; i++) {
    double t = x[i] / big;
    ssq += t * t;
  }
  return big * sqrt(ssq);
}

/* Dot product of x[0..len) and y[0..len) (four partial sums: vectorisable, no long chain). */
static double ks_vec_dot(const double *x, const double *y, int len) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  int i = 0;
  for (; i + 4 <= len; i += 4) {
    s0 += x[i] * y[i];
    s1 += x[i + 1] * y[i + 1];
    s2 += x[i + 2] * y[i + 2];
    s3 += x[i + 3] * y[i + 3];
  }
  for (; i < len; i++) s0 += x[i] * y[i];
  return (s0 + s1) + (s2 + s3);
}

/* Dot products of u with x and with y in one pass: *sx = uᵀx, *sy = uᵀy. */
static void ks_vec_dot2(const double *u, const double *x, const double *y, int len, double *sx,
                        double *sy) {
  double a0 = 0.0, a1 = 0.0, b0 = 0.0, b1 = 0.0;
  int i = 0;
  for (; i + 2 <= len; i += 2) {
    a0 += u[i] * x[i];
    a1 += u[i + 1] * x[i + 1];
    b0 += u[i] * y[i];
    b1 += u[i + 1] * y[i + 1];
  }
  for (; i < len; i++) {
    a0 += u[i] * x[i];
    b0 += u[i] * y[i];
  }
  *sx = a0 + a1;
  *sy = b0 + b1;
}

/* x := (I - 2 u uᵀ) x and y := (I - 2 u uᵀ) y for a unit u, sharing the passes over u. */
static void ks_reflect2(double *x, double *y, const double *u, int len) {
  double tx, ty;
  ks_vec_dot2(u, x, y, len, &tx, &ty);
  tx *= 2.0;
  ty *= 2.0;
  for (int i = 0; i < len; i++) {
    x[i] -= tx * u[i];
    y[i] -= ty * u[i];
  }
}

/* x[0..len) := (I - 2 u uᵀ) x for a unit u[0..len). */
static void ks_reflect(double *x, const double *u, int len) {
  double t = 2.0 * ks_vec_dot(u, x, len);
  if (t == 0.0) return;
  for (int i = 0; i < len; i++) x[i] -= t * u[i];
}

/* Doubles of workspace ks_putd_factor needs for an n x m input. */
size_t ks_putd_workspace(int n, int m) {
  if (n < 0 || m < 0) return 0;
  size_t nn = (size_t)n, mm = (size_t)m, k = (size_t)ks_imin(n, m);
  /* qr (n x m), hv (n x min(n,m)), three norm arrays (m), one column (n) */
  return nn * mm + nn * k + 3 * mm + nn;
}

/* Ints of integer workspace (the permutation). */
size_t ks_putd_iworkspace(int n, int m) {
  (void)n;
  return m < 0 ? 0 : (size_t)m;
}

/* Build the reflection of step q (0-based) from column `col` (length n, entries q.. live):
 * writes u into `u` (full length n, zero above q, all zero for H(q) = I) and overwrites
 * col[q..n) with w (col[q] = pivot, zeros below). nrm is ‖col[q..n)‖ (> 0). */
static void ks_make_reflection(double *u, double *col, int n, int q, double nrm,
                               ks_putd_variant variant) {
  int len = n - q;
  double *x = col + q;
  double *v = u + q;
  memset(u, 0, sizeof(double) * (size_t)n);
  double alpha = x[0];
  if (variant == KS_PUTD_SEED) {
    /* eq. (26): w = (x_1..x_{q-1}, +nrm, 0...), u = (w - x)/‖w - x‖, literally. */
    v[0] = nrm - alpha;
    for (int i = 1; i < len; i++) v[i] = -x[i];
    double vn = ks_vec_norm(v, len);
    if (vn <= DBL_EPSILON * nrm) {
      /* w = x (column already in place): 0/0 in the paper, take H(q) = I. */
      memset(v, 0, sizeof(double) * (size_t)len);
      x[0] = alpha;
    } else {
      for (int i = 0; i < len; i++) v[i] /= vn;
      x[0] = nrm;
    }
  } else {
    /* Stable: w_q = -sign(x_q) nrm, so w - x has no cancellation in entry q. */
    double sigma = len > 1 ? ks_vec_norm(x + 1, len - 1) : 0.0;
    if (sigma == 0.0) {
      /* Nothing below the pivot: H(q) = I, the pivot keeps its sign. */
      x[0] = alpha;
    } else {
      double beta = alpha >= 0.0 ? -nrm : nrm;
      v[0] = alpha - beta;
      for (int i = 1; i < len; i++) v[i] = x[i];
      double vn = ks_vec_norm(v, len);
      for (int i = 0; i < len; i++) v[i] /= vn;
      x[0] = beta;
    }
  }
  for (int i = 1; i < len; i++) x[i] = 0.0;
}

/* Move column k of the n x m array a (ld n) to the last position, shifting k+1.. left. */
static void ks_defer_column(double *a, int n, int m, int k, int *perm, double *orig,
                            double *tmp) {
  size_t nn = (size_t)n;
  memcpy(tmp, a + (size_t)k * nn, sizeof(double) * nn);
  memmove(a + (size_t)k * nn, a + (size_t)(k + 1) * nn, sizeof(double) * nn * (size_t)(m - 1 - k));
  memcpy(a + (size_t)(m - 1) * nn, tmp, sizeof(double) * nn);
  int p = perm[k];
  double o = orig[k];
  for (int j = k; j < m - 1; j++) {
    perm[j] = perm[j + 1];
    orig[j] = orig[j + 1];
  }
  perm[m - 1] = p;
  orig[m - 1] = o;
}

/* Swap columns i and j of the n-row array a (ld n), with their bookkeeping. */
static void ks_swap_columns(double *a, int n, int i, int j, int *perm, double *vn1,
                            double *vn2) {
  if (i == j) return;
  double *ci = a + (size_t)i * (size_t)n, *cj = a + (size_t)j * (size_t)n;
  for (int r = 0; r < n; r++) {
    double t = ci[r];
    ci[r] = cj[r];
    cj[r] = t;
  }
  int p = perm[i];
  perm[i] = perm[j];
  perm[j] = p;
  double t = vn1[i];
  vn1[i] = vn1[j];
  vn1[j] = t;
  t = vn2[i];
  vn2[i] = vn2[j];
  vn2[j] = t;
}

/* Apply the reflection of step q to columns q+1..m-1 of a (ld n). */
static void ks_apply_step(double *a, int n, int m, int q, const double *u) {
  int len = n - q;
  const double *v = u + q;
  if (v[0] == 0.0 && ks_vec_dot(v, v, len) == 0.0) return;
  int j = q + 1;
  for (; j + 2 <= m; j += 2)
    ks_reflect2(a + (size_t)j * (size_t)n + q, a + (size_t)(j + 1) * (size_t)n + q, v, len);
  for (; j < m; j++) ks_reflect(a + (size_t)j * (size_t)n + q, v, len);
}

/* Factor A (not modified). work/iwork as sized by ks_putd_workspace / ks_putd_iworkspace.
 * Returns 0, or KS_ERR_ARGUMENT on bad arguments. */
int ks_putd_factor(ks_putd *f, int n, int m, const double *A, int lda, const ks_putd_options *opt,
                   double *work, int *iwork) {
  if (!f || n < 0 || m < 0 || lda < ks_imax(1, n)) return KS_ERR_ARGUMENT;
  if (m > 0 && !iwork) return KS_ERR_ARGUMENT;
  if ((size_t)n * (size_t)m > 0 && (!A || !work)) return KS_ERR_ARGUMENT;
  ks_putd_options o = {KS_PUTD_STABLE, KS_PUTD_PIVOT_NONE, 0.0};
  if (opt) o = *opt;
  if (o.variant != KS_PUTD_STABLE && o.variant != KS_PUTD_SEED) return KS_ERR_ARGUMENT;
  if (o.pivot != KS_PUTD_PIVOT_NONE && o.pivot != KS_PUTD_PIVOT_NORM &&
      o.pivot != KS_PUTD_PIVOT_ORDERED)
    return KS_ERR_ARGUMENT;
  if (!(o.rank_tol > 0.0)) o.rank_tol = 10.0 * (double)ks_imax(n, m) * DBL_EPSILON;

  size_t nn = (size_t)n, mm = (size_t)m;
  int kmax = ks_imin(n, m);
  f->n = n;
  f->m = m;
  f->rank = 0;
  f->variant = o.variant;
  f->qr = work;
  f->hv = work + nn * mm;
  f->perm = iwork;
  double *vn1 = f->hv + nn * (size_t)kmax; /* remaining (partial) column norms */
  double *vn2 = vn1 + mm;                  /* norms at the last exact computation */
  double *orig = vn2 + mm;                 /* original column norms */
  double *tmp = orig + mm;                 /* one column */
  if (n == 0 || m == 0) {
    for (int k = 0; k < m; k++) iwork[k] = k;
    return KS_OK;
  }

  for (int j = 0; j < m; j++) {
    memcpy(f->qr + (size_t)j * nn, A + (size_t)j * (size_t)lda, sizeof(double) * nn);
    f->perm[j] = j;
    orig[j] = ks_vec_norm(f->qr + (size_t)j * nn, n);
    vn1[j] = orig[j];
    vn2[j] = orig[j];
  }
  double maxorig = 0.0;
  for (int j = 0; j < m; j++)
    if (orig[j] > maxorig) maxorig = orig[j];
  /* PIVOT_NONE: only exactly zero remaining columns are set aside. */
  double tol = o.pivot == KS_PUTD_PIVOT_NONE ? 0.0 : o.rank_tol;
  double tol3z = sqrt(DBL_EPSILON);

  int q = 0;    /* reflections done = independent columns so far */
  int mc = m;   /* columns q..mc-1 are candidates, mc..m-1 deferred (dependent) */
  /* With ORDERED / NONE every column is examined (once q = n the remaining norm is empty,
   * zero, so the rest are deferred in order); NORM stops at the first dependent pick. */
  while (q < mc) {
    double *col;
    double nrm;
    if (o.pivot == KS_PUTD_PIVOT_NORM) {
      if (q >= n) break;
      int best = q;
      for (int j = q + 1; j < mc; j++)
        if (vn1[j] > vn1[best]) best = j;
      ks_swap_columns(f->qr, n, q, best, f->perm, vn1, vn2);
      double t = orig[q];
      orig[q] = orig[best];
      orig[best] = t;
      col = f->qr + (size_t)q * nn;
      nrm = ks_vec_norm(col + q, n - q);
      if (nrm <= tol * maxorig) break; /* every remaining column is dependent */
    } else {
      col = f->qr + (size_t)q * nn;
      nrm = ks_vec_norm(col + q, n - q);
      if (nrm <= tol * orig[q]) {
        ks_defer_column(f->qr, n, m, q, f->perm, orig, tmp);
        mc--;
        continue;
      }
    }
    double *u = f->hv + (size_t)q * nn;
    ks_make_reflection(u, col, n, q, nrm, o.variant);
    for (int i = q + 1; i < n; i++) col[i] = u[i]; /* Householder vector below R */
    ks_apply_step(f->qr, n, m, q, u);
    if (o.pivot == KS_PUTD_PIVOT_NORM) {
      /* Downdate the remaining norms (LAPACK dlaqp2), recomputing when they lose digits. */
      for (int j = q + 1; j < mc; j++) {
        if (vn1[j] == 0.0) continue;
        double *cj = f->qr + (size_t)j * nn;
        double t = fabs(cj[q]) / vn1[j];
        t = 1.0 - t * t;
        if (t < 0.0) t = 0.0;
        double r = vn1[j] / vn2[j];
        if (t * r * r <= tol3z) {
          vn1[j] = q + 1 < n ? ks_vec_norm(cj + q + 1, n - q - 1) : 0.0;
          vn2[j] = vn1[j];
        } else {
          vn1[j] *= sqrt(t);
        }
      }
    }
    q++;
  }
  f->rank = q;
  return KS_OK;
}

/* y := H x (apply all reflections, first to last). x and y may alias. Length n. */
void ks_putd_apply_h(const ks_putd *f, double *y, const double *x) {
  int n = f->n;
  if (y != x) memmove(y, x, sizeof(double) * (size_t)n);
  for (int q = 0; q < f->rank; q++) ks_reflect(y + q, f->hv + (size_t)q * (size_t)n + q, n - q);
}

/* y := Hᵀ x (apply all reflections, last to first). x and y may alias. Length n. */
void ks_putd_apply_ht(const ks_putd *f, double *y, const double *x) {
  int n = f->n;
  if (y != x) memmove(y, x, sizeof(double) * (size_t)n);
  for (int q = f->rank - 1; q >= 0; q--)
    ks_reflect(y + q, f->hv + (size_t)q * (size_t)n + q, n - q);
}

/* Column c := Hᵀ e_k (k 0-based); reflections after step k leave e_k alone when k < rank. */
static void ks_ht_unit(const ks_putd *f, double *c, int k) {
  int n = f->n;
  memset(c, 0, sizeof(double) * (size_t)n);
  c[k] = 1.0;
  int last = k < f->rank ? k : f->rank - 1;
  for (int q = last; q >= 0; q--) ks_reflect(c + q, f->hv + (size_t)q * (size_t)n + q, n - q);
}

/* The complement Hᵀ D₂ into C (n x (n - rank), column-major, ldc >= n). */
void ks_putd_complement(const ks_putd *f, double *C, int ldc) {
  int n = f->n, k = n - f->rank, j = 0;
  for (; j + 2 <= k; j += 2) { /* two columns per pass over each u */
    double *c0 = C + (size_t)j * (size_t)ldc, *c1 = c0 + ldc;
    memset(c0, 0, sizeof(double) * (size_t)n);
    memset(c1, 0, sizeof(double) * (size_t)n);
    c0[f->rank + j] = 1.0;
    c1[f->rank + j + 1] = 1.0;
    for (int q = f->rank - 1; q >= 0; q--)
      ks_reflect2(c0 + q, c1 + q, f->hv + (size_t)q * (size_t)n + q, n - q);
  }
  for (; j < k; j++) ks_ht_unit(f, C + (size_t)j * (size_t)ldc, f->rank + j);
}

/* Hᵀ D₁ into C (n x rank, column-major, ldc >= n). */
void ks_putd_range(const ks_putd *f, double *C, int ldc) {
  for (int j = 0; j < f->rank; j++) ks_ht_unit(f, C + (size_t)j * (size_t)ldc, j);
}

/* The explicit reflection H(q), q = 1..rank, into Hq (n x n, column-major). */
void ks_putd_reflection(const ks_putd *f, int q, double *Hq) {
  int n = f->n;
  const double *u = f->hv + (size_t)(q - 1) * (size_t)n;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) Hq[(size_t)j * (size_t)n + i] = (i == j ? 1.0 : 0.0) - 2.0 * u[i] * u[j];
}

/* R (rank x rank upper triangle, column-major, ldr >= rank; zero below the diagonal). */
void ks_putd_r(const ks_putd *f, double *R, int ldr) {
  int r = f->rank;
  size_t nn = (size_t)f->n;
  for (int j = 0; j < r; j++)
    for (int i = 0; i < r; i++) R[(size_t)j * (size_t)ldr + i] = i <= j ? f->qr[(size_t)j * nn + i] : 0.0;
}

/* z := R11⁻¹ y[0..rank) by back substitution (R11 from f->qr); z and y may alias. */
static void ks_solve_r11(const ks_putd *f, double *z, const double *y) {
  size_t nn = (size_t)f->n;
  for (int i = f->rank - 1; i >= 0; i--) {
    double s = y[i];
    for (int j = i + 1; j < f->rank; j++) s -= f->qr[(size_t)j * nn + i] * z[j];
    z[i] = s / f->qr[(size_t)i * nn + i];
  }
}

/* Multipliers of the independent columns by back substitution, λ = R⁻¹ D₁ᵀ H r
 * (original column order, zero for dependent columns). work: n doubles. */
void ks_putd_multipliers(const ks_putd *f, double *lambda, const double *r, double *work) {
  for (int k = 0; k < f->m; k++) lambda[k] = 0.0;
  if (f->rank == 0) return;
  ks_putd_apply_h(f, work, r);
  ks_solve_r11(f, work, work);
  for (int k = 0; k < f->rank; k++) lambda[f->perm[k]] = work[k];
}

/* Doubles of work ks_putd_minnorm_multipliers needs. */
size_t ks_putd_minnorm_workspace(int n, int m) {
  if (n < 0 || m < 0) return 0;
  size_t k = (size_t)ks_imin(n, m), mm = (size_t)m;
  /* H r (n), T = [R11 R12] row-major (k x m), tau (k), μ (m) */
  return (size_t)n + k * mm + k + mm;
}

/* Minimum-norm least-squares multipliers over all m columns: the complete orthogonal
 * decomposition [R11 R12] Z = [T11 0] (RZ factorisation, LAPACK dtzrzf), then
 * λ = P Z [T11⁻¹ D₁ᵀ H r; 0]. work: ks_putd_minnorm_workspace doubles. */
void ks_putd_minnorm_multipliers(const ks_putd *f, double *lambda, const double *r, double *work) {
  int n = f->n, m = f->m, rk = f->rank, l = m - rk;
  size_t nn = (size_t)n, mm = (size_t)m;
  for (int k = 0; k < m; k++) lambda[k] = 0.0;
  if (rk == 0) return;
  double *y = work;                                  /* n */
  double *T = y + nn;                                /* rk x m, row-major */
  double *tau = T + (size_t)ks_imin(n, m) * mm;      /* rk */
  double *mu = tau + (size_t)ks_imin(n, m);          /* m */
  for (int i = 0; i < rk; i++)
    for (int j = 0; j < m; j++) T[(size_t)i * mm + j] = j >= i ? f->qr[(size_t)j * nn + i] : 0.0;
  /* Reflector i acts on entries {i} ∪ {rk..m-1} of a row, zeroing T(i, rk..m-1). */
  for (int i = rk - 1; i >= 0; i--) {
    double *row = T + (size_t)i * mm;
    tau[i] = 0.0;
    if (l == 0) continue;
    double sigma = ks_vec_norm(row + rk, l);
    if (sigma == 0.0) continue;
    double alpha = row[i];
    double nrm = hypot(alpha, sigma);
    double beta = alpha >= 0.0 ? -nrm : nrm;
    tau[i] = (beta - alpha) / beta;
    double scale = 1.0 / (alpha - beta);
    for (int j = 0; j < l; j++) row[rk + j] *= scale; /* v (v_i = 1 implicit) */
    row[i] = beta;
    for (int k = 0; k < i; k++) {
      double *rowk = T + (size_t)k * mm;
      double s = rowk[i] + ks_vec_dot(rowk + rk, row + rk, l);
      if (s == 0.0) continue;
      s *= tau[i];
      rowk[i] -= s;
      for (int j = 0; j < l; j++) rowk[rk + j] -= s * row[rk + j];
    }
  }
  /* ν = [T11⁻¹ y1; 0] with y = H r. */
  ks_putd_apply_h(f, y, r);
  for (int i = rk - 1; i >= 0; i--) {
    double s = y[i];
    for (int j = i + 1; j < rk; j++) s -= T[(size_t)i * mm + j] * mu[j];
    mu[i] = s / T[(size_t)i * mm + i];
  }
  for (int j = rk; j < m; j++) mu[j] = 0.0;
  /* μ = Z(rk)...Z(1) ν: apply Z(1) first. */
  for (int i = 0; i < rk; i++) {
    if (tau[i] == 0.0) continue;
    const double *v = T + (size_t)i * mm + rk;
    double s = mu[i] + ks_vec_dot(v, mu + rk, l);
    s *= tau[i];
    mu[i] -= s;
    for (int j = 0; j < l; j++) mu[rk + j] -= s * v[j];
  }
  for (int k = 0; k < m; k++) lambda[f->perm[k]] = mu[k];
}
