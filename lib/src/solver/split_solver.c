/* The split solver (split_solver.h): two KLU factorisations on two threads and
 * the dense Schur complement of the separator. The triangular solves read
 * KLU's factors directly (klu.h's klu_l_numeric: one block when BTF is off;
 * column k of L or U is Llen[k] / Ulen[k] 64-bit row indices at LUbx[0] +
 * Lip[k] / Uip[k], in pivot order, followed by as many doubles; U's diagonal
 * in Udiag; row scale factors Rs in pivot order), because the coupling blocks
 * need solves that start at the tail of the pivot order, which klu_l_solve
 * cannot do. test_split_solver checks every piece against klu_l_solve on the
 * whole matrix. */
#include "solver/split_solver.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <klu.h>
#include <omp.h>
#include <sunmatrix/sunmatrix_sparse.h>

void dgetrf_(const int *m, const int *n, double *a, const int *lda, int *ipiv, int *info);
void dgetrs_(const char *trans, const int *n, const int *nrhs, const double *a, const int *lda, const int *ipiv,
             double *b, const int *ldb, int *info);

/* Refactorisations are kept as in klu_solver.c (pivot ratio, else pivot growth
 * within 100 x of the last full factorisation). */
#define SPLIT_RCOND 1e-13
#define SPLIT_GROWTH 1e-2

/* One half: its block of the matrix, its KLU factors and its coupling to the
 * separator. */
typedef struct {
  int64_t n;                 /* unknowns of the half */
  int64_t *glob;             /* (n) global index of local unknown k */
  int64_t *Ap, *Ai, *Asrc;   /* own block, CSC in local indices; Asrc: position in the global values */
  double *Ax;
  int64_t *ps_ptr, *ps_row, *ps_src; /* A_ps by separator column (local rows) */
  int64_t *sp_ptr, *sp_col, *sp_src; /* A_sp by separator row (local columns) */
  double *ps_val, *sp_val;
  int64_t *qinv;             /* (n) inverse of KLU's column order */
  klu_l_common common;
  klu_l_symbolic *sym;
  klu_l_numeric *num;
  double growth;             /* reciprocal pivot growth of the last full factorisation */
  int64_t tail, tail_cap;    /* X, Y live on pivot positions [tail, n); room for tail_cap */
  double *X, *Y;             /* (tail_cap x ns) column-major: X = L⁻¹ P R⁻¹ A_ps, Y = U⁻ᵀ (A_sp Q)ᵀ */
  double *C;                 /* (ns x ns) Yᵀ X = A_sp A_pp⁻¹ A_ps */
  double *g;                 /* (ns) A_sp A_pp⁻¹ b_p in a solve */
  double *z;                 /* (n) solve workspace */
  int status;                /* of the last setup: 0, or a SUNLS_* failure */
  int full;                  /* the last setup factored from scratch */
  int rejected;              /* ... because a refactorisation was rejected */
} half;

typedef struct {
  ks_klu_counts counts;
  int64_t n, ns;
  int threads;
  signed char *part;         /* the plan */
  int64_t *order;
  int64_t *loc;              /* (n) index within its half, or within the separator */
  int64_t *sep;              /* (ns) global index of separator unknown s */
  half h[2];
  int64_t nss, *ss_src, *ss_dst; /* separator block entries: global position, i + j ns */
  double *S;                 /* (ns x ns) Schur complement, factored by dgetrf */
  int *ipiv;
  int analysed;
  long last_flag;
} split_content;

#define CONTENT(S) ((split_content *)(S)->content)

/* Monotonic wall clock in seconds. */
static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Column k of L (or U) of a one-block KLU factorisation: its row indices, values, length. */
static int64_t lu_column(const klu_l_numeric *num, const int64_t *ip, const int64_t *len, int64_t k,
                         const int64_t **rows, const double **vals) {
  const double *base = (const double *)num->LUbx[0] + ip[k];
  *rows = (const int64_t *)base;
  *vals = base + len[k]; /* sizeof(int64_t) == sizeof(double): one unit per index */
  return len[k];
}

/* z = L⁻¹ z over pivot positions [from, n) of a vector zero before from (z indexed from offset). */
static void lower_solve(const klu_l_numeric *num, int64_t n, int64_t from, int64_t offset, double *z) {
  for (int64_t k = from; k < n; k++) {
    double zk = z[k - offset];
    if (zk == 0.0) continue;
    const int64_t *r;
    const double *v;
    int64_t len = lu_column(num, num->Lip, num->Llen, k, &r, &v);
    for (int64_t p = 0; p < len; p++) z[r[p] - offset] -= v[p] * zk;
  }
}

/* Columns ahead that the backward substitution prefetches: it walks KLU's
 * columns from the last to the first, against the order they lie in memory,
 * and stalled on loading their row indices (66 % of its samples, perf
 * annotate); prefetching 8 columns ahead cut a planar chain of 10^4 rods'
 * CPU per step by 15 - 20 % (4, 8, 16 alike; the forward sweep gains nothing). */
#define UPPER_PREFETCH 8

/* z = U⁻¹ z (all positions). */
static void upper_solve(const klu_l_numeric *num, int64_t n, double *z) {
  const double *ud = num->Udiag, *lu = (const double *)num->LUbx[0];
  for (int64_t k = n - 1; k >= 0; k--) {
    if (k >= UPPER_PREFETCH) __builtin_prefetch(lu + num->Uip[k - UPPER_PREFETCH]);
    double zk = z[k] / ud[k];
    z[k] = zk;
    if (zk == 0.0) continue;
    const int64_t *r;
    const double *v;
    int64_t len = lu_column(num, num->Uip, num->Ulen, k, &r, &v);
    for (int64_t p = 0; p < len; p++) z[r[p]] -= v[p] * zk;
  }
}

/* y = U⁻ᵀ y over positions [tail, n) of a vector zero before tail (y indexed from tail). */
static void upper_transpose_solve(const klu_l_numeric *num, int64_t n, int64_t tail, double *y) {
  const double *ud = num->Udiag;
  for (int64_t k = tail; k < n; k++) {
    const int64_t *r;
    const double *v;
    int64_t len = lu_column(num, num->Uip, num->Ulen, k, &r, &v);
    double s = y[k - tail];
    for (int64_t p = 0; p < len; p++)
      if (r[p] >= tail) s -= v[p] * y[r[p] - tail];
    y[k - tail] = s / ud[k];
  }
}

/* Factor half h (refactor when its pivots stay good, klu_solver.c's rule). */
static void factor_half(half *h) {
  h->full = h->rejected = 0;
  if (h->num) {
    int ok = klu_l_refactor(h->Ap, h->Ai, h->Ax, h->sym, h->num, &h->common) && h->common.status == KLU_OK;
    if (ok) ok = klu_l_rcond(h->sym, h->num, &h->common);
    if (ok && !(h->common.rcond > SPLIT_RCOND))
      ok = klu_l_rgrowth(h->Ap, h->Ai, h->Ax, h->sym, h->num, &h->common) &&
           h->common.rgrowth >= SPLIT_GROWTH * h->growth;
    if (ok) {
      h->status = SUNLS_SUCCESS;
      return;
    }
    h->rejected = 1;
    klu_l_free_numeric(&h->num, &h->common);
  }
  h->full = 1;
  h->num = klu_l_factor(h->Ap, h->Ai, h->Ax, h->sym, &h->common);
  if (!h->num || h->common.status == KLU_SINGULAR) {
    if (h->num) klu_l_free_numeric(&h->num, &h->common);
    h->status = SUNLS_PACKAGE_FAIL_REC;
    return;
  }
  h->growth = klu_l_rgrowth(h->Ap, h->Ai, h->Ax, h->sym, h->num, &h->common) ? h->common.rgrowth : 0.0;
  h->status = SUNLS_SUCCESS;
}

/* X, Y and C = Yᵀ X of a factored half (ns separator unknowns). */
static void couple_half(half *h, int64_t ns) {
  const klu_l_numeric *num = h->num;
  const double *rs = num->Rs;
  int64_t n = h->n, tail = n;
  for (int64_t e = 0; e < h->ps_ptr[ns]; e++)
    if (num->Pinv[h->ps_row[e]] < tail) tail = num->Pinv[h->ps_row[e]];
  for (int64_t e = 0; e < h->sp_ptr[ns]; e++)
    if (h->qinv[h->sp_col[e]] < tail) tail = h->qinv[h->sp_col[e]];
  int64_t nt = n - tail;
  if (nt > h->tail_cap || !h->X) { /* first time, or when pivoting moved a coupled row forward (a full factorisation) */
    double *X = realloc(h->X, sizeof(double) * (size_t)(nt * ns + 1));
    double *Y = X ? realloc(h->Y, sizeof(double) * (size_t)(nt * ns + 1)) : NULL;
    if (X) h->X = X;
    if (Y) h->Y = Y;
    if (!X || !Y) {
      h->status = SUNLS_MEM_FAIL;
      return;
    }
    h->tail_cap = nt;
  }
  h->tail = tail;
  memset(h->X, 0, sizeof(double) * (size_t)(nt * ns));
  memset(h->Y, 0, sizeof(double) * (size_t)(nt * ns));
  for (int64_t j = 0; j < ns; j++) {
    double *x = h->X + j * nt, *y = h->Y + j * nt;
    for (int64_t e = h->ps_ptr[j]; e < h->ps_ptr[j + 1]; e++) {
      int64_t k = num->Pinv[h->ps_row[e]];
      x[k - tail] += rs ? h->ps_val[e] / rs[k] : h->ps_val[e];
    }
    lower_solve(num, n, tail, tail, x);
    for (int64_t e = h->sp_ptr[j]; e < h->sp_ptr[j + 1]; e++) y[h->qinv[h->sp_col[e]] - tail] += h->sp_val[e];
    upper_transpose_solve(num, n, tail, y);
  }
  for (int64_t j = 0; j < ns; j++)
    for (int64_t i = 0; i < ns; i++) {
      const double *x = h->X + j * nt, *y = h->Y + i * nt;
      double s = 0.0;
      for (int64_t k = 0; k < nt; k++) s += y[k] * x[k];
      h->C[i + j * ns] = s;
    }
}

/* Values of half h's blocks from the global matrix's values. */
static void gather_half(half *h, int64_t ns, const double *val) {
  for (int64_t e = 0; e < h->Ap[h->n]; e++) h->Ax[e] = val[h->Asrc[e]];
  for (int64_t e = 0; e < h->ps_ptr[ns]; e++) h->ps_val[e] = val[h->ps_src[e]];
  for (int64_t e = 0; e < h->sp_ptr[ns]; e++) h->sp_val[e] = val[h->sp_src[e]];
}

/* Number of threads for the two halves. */
static int half_threads(const split_content *c) { return c->threads >= 2 ? 2 : 1; }

/* A direct solver. */
static SUNLinearSolver_Type gettype(SUNLinearSolver S) { return SUNLINEARSOLVER_DIRECT; }

/* Nothing to do before the first setup. */
static int initialize(SUNLinearSolver S) { return SUNLS_SUCCESS; }

/* Sort the entries [a, b) of a column by row, carrying their sources. */
static void sort_column(int64_t *row, int64_t *src, int64_t a, int64_t b) {
  for (int64_t i = a + 1; i < b; i++) {
    int64_t r = row[i], s = src[i], k = i;
    for (; k > a && row[k - 1] > r; k--) {
      row[k] = row[k - 1];
      src[k] = src[k - 1];
    }
    row[k] = r;
    src[k] = s;
  }
}

/* Allocate n int64 (at least one). */
static int64_t *new_index(int64_t n) { return malloc(sizeof(int64_t) * (size_t)(n + 1)); }

/* Local indices, block patterns and KLU analyses, from the pattern (cp, ri). */
static int analyse(split_content *c, const int64_t *cp, const int64_t *ri) {
  int64_t n = c->n;
  ks_split_plan plan = {.n = n, .part = c->part, .order = c->order};
  if (ks_split_plan_cross(&plan, cp, ri)) return SUNLS_ILL_INPUT;
  c->ns = c->h[0].n = c->h[1].n = 0;
  for (int64_t k = 0; k < n; k++) {
    int64_t i = c->order[k];
    c->loc[i] = c->part[i] < 2 ? c->h[c->part[i]].n++ : c->ns++;
  }
  int64_t ns = c->ns;
  if (c->h[0].n == 0 || c->h[1].n == 0 || ns == 0) return SUNLS_ILL_INPUT;
  c->sep = new_index(ns);
  c->S = malloc(sizeof(double) * (size_t)(ns * ns + 1));
  c->ipiv = malloc(sizeof(int) * (size_t)(ns + 1));
  if (!c->sep || !c->S || !c->ipiv) return SUNLS_MEM_FAIL;
  for (int p = 0; p < 2; p++) {
    half *h = &c->h[p];
    h->glob = new_index(h->n);
    h->Ap = calloc((size_t)h->n + 1, sizeof(int64_t));
    h->ps_ptr = calloc((size_t)ns + 1, sizeof(int64_t));
    h->sp_ptr = calloc((size_t)ns + 1, sizeof(int64_t));
    h->qinv = new_index(h->n);
    h->z = malloc(sizeof(double) * (size_t)(h->n + 1));
    h->C = malloc(sizeof(double) * (size_t)(ns * ns + 1));
    h->g = malloc(sizeof(double) * (size_t)(ns + 1));
    if (!h->glob || !h->Ap || !h->ps_ptr || !h->sp_ptr || !h->qinv || !h->z || !h->C || !h->g) return SUNLS_MEM_FAIL;
  }
  for (int64_t i = 0; i < n; i++) {
    if (c->part[i] < 2) c->h[c->part[i]].glob[c->loc[i]] = i;
    else c->sep[c->loc[i]] = i;
  }
  /* counts per local column (own block), separator column (A_ps), separator row (A_sp) */
  c->nss = 0;
  for (int64_t j = 0; j < n; j++)
    for (int64_t e = cp[j]; e < cp[j + 1]; e++) {
      int64_t i = ri[e];
      int pi = c->part[i], pj = c->part[j];
      if (pj < 2 && pi == pj) c->h[pj].Ap[c->loc[j] + 1]++;
      else if (pj < 2) c->h[pj].sp_ptr[c->loc[i] + 1]++;
      else if (pi < 2) c->h[pi].ps_ptr[c->loc[j] + 1]++;
      else c->nss++;
    }
  for (int p = 0; p < 2; p++) {
    half *h = &c->h[p];
    for (int64_t k = 0; k < h->n; k++) h->Ap[k + 1] += h->Ap[k];
    for (int64_t s = 0; s < ns; s++) {
      h->ps_ptr[s + 1] += h->ps_ptr[s];
      h->sp_ptr[s + 1] += h->sp_ptr[s];
    }
    h->Ai = new_index(h->Ap[h->n]);
    h->Asrc = new_index(h->Ap[h->n]);
    h->Ax = malloc(sizeof(double) * (size_t)(h->Ap[h->n] + 1));
    h->ps_row = new_index(h->ps_ptr[ns]);
    h->ps_src = new_index(h->ps_ptr[ns]);
    h->ps_val = malloc(sizeof(double) * (size_t)(h->ps_ptr[ns] + 1));
    h->sp_col = new_index(h->sp_ptr[ns]);
    h->sp_src = new_index(h->sp_ptr[ns]);
    h->sp_val = malloc(sizeof(double) * (size_t)(h->sp_ptr[ns] + 1));
    if (!h->Ai || !h->Asrc || !h->Ax || !h->ps_row || !h->ps_src || !h->ps_val || !h->sp_col || !h->sp_src ||
        !h->sp_val)
      return SUNLS_MEM_FAIL;
  }
  c->ss_src = new_index(c->nss);
  c->ss_dst = new_index(c->nss);
  if (!c->ss_src || !c->ss_dst) return SUNLS_MEM_FAIL;
  /* fill (the pointers advance to the ends of their ranges, then shift back) */
  int64_t nss = 0;
  for (int64_t j = 0; j < n; j++)
    for (int64_t e = cp[j]; e < cp[j + 1]; e++) {
      int64_t i = ri[e];
      int pi = c->part[i], pj = c->part[j];
      if (pj < 2 && pi == pj) {
        half *h = &c->h[pj];
        int64_t at = h->Ap[c->loc[j]]++;
        h->Ai[at] = c->loc[i];
        h->Asrc[at] = e;
      } else if (pj < 2) {
        half *h = &c->h[pj];
        int64_t at = h->sp_ptr[c->loc[i]]++;
        h->sp_col[at] = c->loc[j];
        h->sp_src[at] = e;
      } else if (pi < 2) {
        half *h = &c->h[pi];
        int64_t at = h->ps_ptr[c->loc[j]]++;
        h->ps_row[at] = c->loc[i];
        h->ps_src[at] = e;
      } else {
        c->ss_src[nss] = e;
        c->ss_dst[nss++] = c->loc[i] + c->loc[j] * ns;
      }
    }
  for (int p = 0; p < 2; p++) {
    half *h = &c->h[p];
    for (int64_t k = h->n; k > 0; k--) h->Ap[k] = h->Ap[k - 1];
    h->Ap[0] = 0;
    for (int64_t s = ns; s > 0; s--) {
      h->ps_ptr[s] = h->ps_ptr[s - 1];
      h->sp_ptr[s] = h->sp_ptr[s - 1];
    }
    h->ps_ptr[0] = h->sp_ptr[0] = 0;
    for (int64_t k = 0; k < h->n; k++) sort_column(h->Ai, h->Asrc, h->Ap[k], h->Ap[k + 1]);
    klu_l_defaults(&h->common);
    h->common.btf = 0; /* one block: the given order is the elimination order */
    h->sym = klu_l_analyze_given(h->n, h->Ap, h->Ai, NULL, NULL, &h->common);
    if (!h->sym) return SUNLS_PACKAGE_FAIL_UNREC;
    for (int64_t k = 0; k < h->n; k++) h->qinv[h->sym->Q[k]] = k;
  }
  c->analysed = 1;
  return SUNLS_SUCCESS;
}

/* Gather, factor both halves (in parallel), close with the Schur complement. */
static int setup(SUNLinearSolver S, SUNMatrix A) {
  split_content *c = CONTENT(S);
  int64_t *cp = SUNSparseMatrix_IndexPointers(A), *ri = SUNSparseMatrix_IndexValues(A);
  double *val = SUNSparseMatrix_Data(A);
  double t0 = now_s();
  if (!c->analysed) {
    int rc = analyse(c, cp, ri);
    c->counts.analyses++;
    c->counts.analyse_s += now_s() - t0;
    t0 = now_s();
    if (rc) return (int)(c->last_flag = rc);
  }
  int64_t ns = c->ns;
#pragma omp parallel for num_threads(half_threads(c)) schedule(static, 1)
  for (int p = 0; p < 2; p++) {
    half *h = &c->h[p];
    gather_half(h, ns, val);
    factor_half(h);
    if (h->status == SUNLS_SUCCESS) couple_half(h, ns);
  }
  half *h0 = &c->h[0], *h1 = &c->h[1];
  int full = h0->full || h1->full;
  c->counts.rejected += h0->rejected + h1->rejected;
  if (full) {
    c->counts.factors++;
    c->counts.factor_s += now_s() - t0;
  } else {
    c->counts.refactors++;
    c->counts.refactor_s += now_s() - t0;
  }
  if (h0->status || h1->status) return (int)(c->last_flag = h0->status ? h0->status : h1->status);
  memset(c->S, 0, sizeof(double) * (size_t)(ns * ns));
  for (int64_t e = 0; e < c->nss; e++) c->S[c->ss_dst[e]] += val[c->ss_src[e]];
  for (int64_t e = 0; e < ns * ns; e++) c->S[e] -= h0->C[e] + h1->C[e];
  int n = (int)ns, info = 0;
  dgetrf_(&n, &n, c->S, &n, c->ipiv, &info);
  if (info) return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_REC);
  c->counts.lu_nnz = h0->num->lnz + h0->num->unz + h1->num->lnz + h1->num->unz + ns * ns;
  return (int)(c->last_flag = SUNLS_SUCCESS);
}

/* Forward half of a solve on half h: z = L⁻¹ P R⁻¹ b_p, g = Yᵀ z. */
static void solve_forward(half *h, int64_t ns, const double *b) {
  const klu_l_numeric *num = h->num;
  const double *rs = num->Rs;
  for (int64_t k = 0; k < h->n; k++) {
    double bk = b[h->glob[num->Pnum[k]]];
    h->z[k] = rs ? bk / rs[k] : bk;
  }
  lower_solve(num, h->n, 0, 0, h->z);
  int64_t nt = h->n - h->tail;
  const double *zt = h->z + h->tail;
  for (int64_t i = 0; i < ns; i++) {
    const double *y = h->Y + i * nt;
    double s = 0.0;
    for (int64_t k = 0; k < nt; k++) s += y[k] * zt[k];
    h->g[i] = s;
  }
}

/* Backward half: z -= X xs, x_p = Q U⁻¹ z. */
static void solve_backward(half *h, int64_t ns, const double *xs, double *x) {
  int64_t nt = h->n - h->tail;
  double *zt = h->z + h->tail;
  for (int64_t j = 0; j < ns; j++) {
    const double *col = h->X + j * nt;
    double xj = xs[j];
    if (xj != 0.0)
      for (int64_t k = 0; k < nt; k++) zt[k] -= col[k] * xj;
  }
  upper_solve(h->num, h->n, h->z);
  const int64_t *Q = h->sym->Q;
  for (int64_t k = 0; k < h->n; k++) x[h->glob[Q[k]]] = h->z[k];
}

/* x = A⁻¹ b with the current factors. */
static int solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  split_content *c = CONTENT(S);
  if (!c->analysed || !c->h[0].num || !c->h[1].num) return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_REC);
  double t0 = now_s();
  if (x != b) N_VScale(1.0, b, x);
  double *xa = N_VGetArrayPointer(x);
  int64_t ns = c->ns;
  /* each half reads and writes only its own entries of xa; the separator's are read between */
#pragma omp parallel for num_threads(half_threads(c)) schedule(static, 1)
  for (int p = 0; p < 2; p++) solve_forward(&c->h[p], ns, xa);
  double *xs = c->h[0].g; /* reuse: xs overwrites half 0's g after use */
  for (int64_t s = 0; s < ns; s++) xs[s] = xa[c->sep[s]] - c->h[0].g[s] - c->h[1].g[s];
  int n = (int)ns, one = 1, info = 0;
  dgetrs_("N", &n, &one, c->S, &n, c->ipiv, xs, &n, &info);
  for (int64_t s = 0; s < ns; s++) xa[c->sep[s]] = xs[s];
#pragma omp parallel for num_threads(half_threads(c)) schedule(static, 1)
  for (int p = 0; p < 2; p++) solve_backward(&c->h[p], ns, xs, xa);
  c->counts.solve_s += now_s() - t0;
  c->counts.solves++;
  return (int)(c->last_flag = info ? SUNLS_PACKAGE_FAIL_REC : SUNLS_SUCCESS);
}

/* The last flag. */
static sunindextype lastflag(SUNLinearSolver S) { return CONTENT(S)->last_flag; }

/* Free one half. */
static void free_half(half *h) {
  if (h->num) klu_l_free_numeric(&h->num, &h->common);
  if (h->sym) klu_l_free_symbolic(&h->sym, &h->common);
  free(h->glob);
  free(h->Ap);
  free(h->Ai);
  free(h->Asrc);
  free(h->Ax);
  free(h->ps_ptr);
  free(h->ps_row);
  free(h->ps_src);
  free(h->ps_val);
  free(h->sp_ptr);
  free(h->sp_col);
  free(h->sp_src);
  free(h->sp_val);
  free(h->qinv);
  free(h->X);
  free(h->Y);
  free(h->C);
  free(h->g);
  free(h->z);
}

/* Free everything. */
static int solver_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  split_content *c = CONTENT(S);
  if (c) {
    free_half(&c->h[0]);
    free_half(&c->h[1]);
    free(c->part);
    free(c->order);
    free(c->loc);
    free(c->sep);
    free(c->ss_src);
    free(c->ss_dst);
    free(c->S);
    free(c->ipiv);
    free(c);
  }
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

static const struct _generic_SUNLinearSolver_Ops split_ops = {
    .gettype = gettype, .initialize = initialize, .setup = setup,
    .solve = solve, .lastflag = lastflag, .free = solver_free};

/* The split solver for plan. */
SUNLinearSolver ks_split_solver_new(SUNContext ctx, const ks_split_plan *plan, int threads) {
  split_content *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  SUNLinearSolver S = ks_linsol_new(ctx, c, &split_ops);
  if (!S) {
    free(c);
    return NULL;
  }
  c->n = plan->n;
  c->threads = threads < 1 ? 1 : threads;
  c->part = malloc((size_t)c->n + 1);
  c->order = new_index(c->n);
  c->loc = new_index(c->n);
  if (!c->part || !c->order || !c->loc) {
    solver_free(S);
    return NULL;
  }
  memcpy(c->part, plan->part, (size_t)c->n);
  memcpy(c->order, plan->order, sizeof(int64_t) * (size_t)c->n);
  return S;
}

/* 1 when S is a split solver. */
int ks_split_solver_is(SUNLinearSolver S) { return S && S->ops && S->ops->setup == setup; }

/* The counters. */
void ks_split_solver_counts(SUNLinearSolver S, ks_klu_counts *out) { *out = CONTENT(S)->counts; }

/* Sizes after the first setup. */
void ks_split_solver_sizes(SUNLinearSolver S, int64_t *ns, int64_t *n0, int64_t *n1) {
  const split_content *c = CONTENT(S);
  *ns = c->analysed ? c->ns : 0;
  *n0 = c->analysed ? c->h[0].n : 0;
  *n1 = c->analysed ? c->h[1].n : 0;
}
