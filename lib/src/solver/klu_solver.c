/* Our own SUNLinearSolver over KLU: analyse once, refactor at every setup. */
#include "solver/klu_solver.h"
#include "solver/ordering.h"
#include "solver/split_solver.h"
#include "base/tuning.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_sparse.h>

/* The factorisation runs on KLU's 32-bit interface (klu_*) whenever the sizes
 * fit in int: KLU packs a row index beside each value of L and U, so 32-bit
 * indices take a quarter off the factor and half off its symbolic and
 * numeric arrays (gen chain --n 100000, planar: KB per body in the commit
 * message). The SUNMatrix keeps SUNDIALS' 64-bit indices; the pattern is
 * fixed for a run, so a 32-bit copy of it is made once at the analysis and
 * the values are read from the SUNMatrix directly. The 64-bit interface
 * (klu_l_*) stays as the fallback: when n or nnz(A) passes the limit
 * (ks_klu_int32_limit), when the ordering hook set a callback without a
 * 32-bit twin, or when the 32-bit factorisation overflows (KLU_TOO_LARGE: L
 * and U pass INT_MAX units, about 17 GB). Same orderings and pivots either
 * way, so the same arithmetic: results are bitwise equal. */
typedef struct {
  int64_t n;
  int wide;              /* 1: klu_l_* on the SUNMatrix's own arrays; 0: klu_* on cp32, ri32 */
  klu_l_common common;   /* the settings (the configure hook's); the 64-bit path's common */
  klu_l_symbolic *sym;
  klu_l_numeric *num;
  klu_common common32;   /* common's settings for klu_* */
  klu_symbolic *sym32;
  klu_numeric *num32;
  int32_t *cp32, *ri32;  /* (n + 1), (nnz): 32-bit copy of the pattern, made at the analysis */
  ks_klu_counts counts;
  double growth;   /* reciprocal pivot growth of the last full factorisation */
  long last_flag;
} klu_content;

/* A refactorisation is kept when its pivot ratio (klu_l_rcond, min/max |U_ii|)
 * is above KS_KLU_RCOND, or else when its reciprocal pivot growth is at least
 * KS_KLU_GROWTH of the one the last full factorisation (partial pivoting)
 * reached. The pivot ratio alone is not a stability test: it is a property of
 * the matrix's scaling too, and the index-2 Newton matrix of a long chain has
 * ratios of 1e-21 (COLAMD) to 1e-18 (AMD) that a fresh factorisation gives
 * exactly again (measured on gen chain --n 1000: every setup was a rejected
 * refactorisation plus a full one). Growth compares like with like: a stale
 * pivot sequence that meets a small pivot shows up as growth in U; at 1e-2 the
 * solve loses at most two more digits than a fresh factorisation would. */
#define KS_KLU_RCOND 1e-13
#ifndef KS_KLU_GROWTH /* -DKS_KLU_GROWTH=1e300 restores the pivot-ratio test alone (for comparisons) */
#define KS_KLU_GROWTH 1e-2
#endif

#define CONTENT(S) ((klu_content *)(S)->content)

/* Monotonic wall clock in seconds (for the counters; no allocation). */
static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A direct solver. */
static SUNLinearSolver_Type gettype(SUNLinearSolver S) { return SUNLINEARSOLVER_DIRECT; }

/* Nothing to do before the first setup. */
static int initialize(SUNLinearSolver S) { return SUNLS_SUCCESS; }

/* The largest n, nnz(A) or L + U estimate the 32-bit path takes. */
int64_t ks_klu_int32_limit(void) {
  return ks_tuning_from_env().klu_int32_limit;
}

/* Drop the 32-bit analysis, factors and pattern copy. */
static void free_narrow(klu_content *c) {
  if (c->num32) klu_free_numeric(&c->num32, &c->common32);
  if (c->sym32) klu_free_symbolic(&c->sym32, &c->common32);
  free(c->cp32);
  free(c->ri32);
  c->cp32 = c->ri32 = NULL;
}

/* The 32-bit analysis of the pattern (cp, ri) when it fits; 0 when it does
 * not (the caller takes the 64-bit path), 1 when analysed, -1 on failure. */
static int analyse_narrow(klu_content *c, const int64_t *cp, const int64_t *ri) {
  int64_t n = c->n, nnz = cp[n], limit = ks_klu_int32_limit();
  if (n > limit || nnz > limit || ks_ordering_klu32_settings(&c->common32, &c->common)) return 0;
  c->cp32 = malloc(sizeof(int32_t) * ((size_t)n + 1));
  c->ri32 = malloc(sizeof(int32_t) * ((size_t)nnz + 1));
  if (!c->cp32 || !c->ri32) {
    free_narrow(c);
    return -1;
  }
  for (int64_t k = 0; k <= n; k++) c->cp32[k] = (int32_t)cp[k];
  for (int64_t p = 0; p < nnz; p++) c->ri32[p] = (int32_t)ri[p];
  c->sym32 = klu_analyze((int)n, c->cp32, c->ri32, &c->common32);
  if (!c->sym32) {
    free_narrow(c);
    return c->common32.status == KLU_TOO_LARGE ? 0 : -1;
  }
  if (c->sym32->lnz + c->sym32->unz > (double)limit) { /* the estimate (AMD, METIS, given orders) */
    free_narrow(c);
    return 0;
  }
  return 1;
}

/* Analyse: 32-bit when the sizes fit, else 64-bit. 0 or -1. */
static int analyse(klu_content *c, const int64_t *cp, const int64_t *ri) {
  int narrow = c->wide ? 0 : analyse_narrow(c, cp, ri);
  if (narrow < 0) return -1;
  c->wide = !narrow;
  if (narrow) return 0;
  c->sym = klu_l_analyze(c->n, (int64_t *)cp, (int64_t *)ri, &c->common);
  return c->sym ? 0 : -1;
}

/* The status of the last KLU call. */
static long klu_status(const klu_content *c) { return c->wide ? c->common.status : c->common32.status; }

/* 1 when factors exist. */
static int have_factors(const klu_content *c) { return c->wide ? c->num != NULL : c->num32 != NULL; }

/* Free the numeric factors. */
static void free_factors(klu_content *c) {
  if (c->num) klu_l_free_numeric(&c->num, &c->common);
  if (c->num32) klu_free_numeric(&c->num32, &c->common32);
}

/* Reciprocal pivot growth of the current factors at values val; 0 on failure. */
static double rgrowth(klu_content *c, int64_t *cp, int64_t *ri, double *val) {
  if (c->wide) return klu_l_rgrowth(cp, ri, val, c->sym, c->num, &c->common) ? c->common.rgrowth : 0.0;
  return klu_rgrowth(c->cp32, c->ri32, val, c->sym32, c->num32, &c->common32) ? c->common32.rgrowth : 0.0;
}

/* Refactor with the current pivots; 1 when kept (the pivot ratio, else the
 * growth test), 0 when it is to be replaced by a full factorisation. */
static int refactor(klu_content *c, int64_t *cp, int64_t *ri, double *val) {
  int ok;
  double rcond;
  if (c->wide) {
    ok = klu_l_refactor(cp, ri, val, c->sym, c->num, &c->common) && c->common.status == KLU_OK &&
         klu_l_rcond(c->sym, c->num, &c->common);
    rcond = c->common.rcond;
  } else {
    ok = klu_refactor(c->cp32, c->ri32, val, c->sym32, c->num32, &c->common32) && c->common32.status == KLU_OK &&
         klu_rcond(c->sym32, c->num32, &c->common32);
    rcond = c->common32.rcond;
  }
  if (ok && !(rcond > KS_KLU_RCOND)) ok = rgrowth(c, cp, ri, val) >= KS_KLU_GROWTH * c->growth;
  return ok;
}

/* Factor from scratch; the 32-bit path gives way to the 64-bit one when L and
 * U overflow int (KLU_TOO_LARGE). 1 when factors exist. */
static int factor(klu_content *c, int64_t *cp, int64_t *ri, double *val) {
  if (!c->wide) {
    c->num32 = klu_factor(c->cp32, c->ri32, val, c->sym32, &c->common32);
    if (c->num32 || c->common32.status != KLU_TOO_LARGE) return c->num32 != NULL;
    free_narrow(c);
    c->wide = 1;
    if (analyse(c, cp, ri)) return 0;
  }
  c->num = klu_l_factor(cp, ri, val, c->sym, &c->common);
  return c->num != NULL;
}

/* Entries of L + U (+ off-diagonal BTF blocks) of the current factors. */
static int64_t lu_entries(const klu_content *c) {
  return c->wide ? c->num->lnz + c->num->unz + c->num->nzoff
                 : (int64_t)c->num32->lnz + c->num32->unz + c->num32->nzoff;
}

/* Analyse once, then refactor; a full factorisation when the refactorisation
 * breaks down or its pivots grew (KS_KLU_GROWTH). */
static int setup(SUNLinearSolver S, SUNMatrix A) {
  klu_content *c = CONTENT(S);
  int64_t *cp = SUNSparseMatrix_IndexPointers(A), *ri = SUNSparseMatrix_IndexValues(A);
  double *val = SUNSparseMatrix_Data(A);
  double t0 = now_s();
  if (!c->sym && !c->sym32) {
    int rc = analyse(c, cp, ri);
    c->counts.analyses++;
    c->counts.analyse_s += now_s() - t0;
    c->counts.index_bits = c->wide ? 64 : 32;
    t0 = now_s();
    if (rc) return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_UNREC);
  }
  if (have_factors(c)) {
    int ok = refactor(c, cp, ri, val);
    c->counts.refactor_s += now_s() - t0;
    t0 = now_s();
    if (ok) {
      c->counts.refactors++;
      return (int)(c->last_flag = SUNLS_SUCCESS);
    }
    c->counts.rejected++;
    free_factors(c);
  }
  int ok = factor(c, cp, ri, val);
  c->counts.factors++;
  c->counts.factor_s += now_s() - t0;
  c->counts.index_bits = c->wide ? 64 : 32;
  if (!ok && klu_status(c) == KLU_OUT_OF_MEMORY) { /* a smaller step cannot help */
    c->counts.out_of_memory = 1;
    return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_UNREC);
  }
  if (!ok || klu_status(c) == KLU_SINGULAR) {
    free_factors(c);
    return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_REC); /* IDA retries with a smaller step */
  }
  c->counts.lu_nnz = lu_entries(c);
  c->growth = rgrowth(c, cp, ri, val);
  return (int)(c->last_flag = SUNLS_SUCCESS);
}

/* x = A⁻¹ b with the current factors. */
static int solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  klu_content *c = CONTENT(S);
  if (!have_factors(c)) return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_REC);
  double t0 = now_s();
  N_VScale(1.0, b, x);
  double *xa = N_VGetArrayPointer(x);
  int ok = c->wide ? (int)klu_l_solve(c->sym, c->num, c->n, 1, xa, &c->common)
                   : klu_solve(c->sym32, c->num32, (int)c->n, 1, xa, &c->common32);
  c->counts.solve_s += now_s() - t0;
  if (!ok) return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_REC);
  c->counts.solves++;
  return (int)(c->last_flag = SUNLS_SUCCESS);
}

/* The last flag. */
static sunindextype lastflag(SUNLinearSolver S) { return CONTENT(S)->last_flag; }

/* Free factors, analysis and the solver. */
static int solver_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  klu_content *c = CONTENT(S);
  if (c) {
    free_factors(c);
    if (c->sym) klu_l_free_symbolic(&c->sym, &c->common);
    free_narrow(c);
    free(c);
  }
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

/* A SUNLinearSolver on content with the operations of ops. */
SUNLinearSolver ks_linsol_new(SUNContext ctx, void *content, const struct _generic_SUNLinearSolver_Ops *ops) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return NULL;
  *S->ops = *ops;
  S->content = content;
  return S;
}

static const struct _generic_SUNLinearSolver_Ops klu_ops = {
    .gettype = gettype, .initialize = initialize, .setup = setup,
    .solve = solve, .lastflag = lastflag, .free = solver_free};

/* A direct solver for n x n CSC matrices. */
SUNLinearSolver ks_klu_solver_new(SUNContext ctx, int64_t n, void (*configure)(klu_l_common *, void *),
                                  void *configure_data) {
  klu_content *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->n = n;
  klu_l_defaults(&c->common);
  /* COLAMD by default: the Newton matrix is a saddle point with zero diagonal
   * blocks (λ, μ rows), where an AMD ordering of A + Aᵀ assumes diagonal pivots
   * that partial pivoting then rejects; measured on a 100-rod chain, AMD took
   * 1.3 s per factorisation against 25 ms with COLAMD. */
  c->common.ordering = 1;
  /* First allocation of L + U, in nnz(A) (COLAMD gives no estimate): KLU's
   * default 10 asked for 22 GB for gen fourbars --n 100000 in 3-D (nnz(A) 1.4e8,
   * L + U needs 1.8 nnz(A): 1212 per body at 10^4) and the factorisation failed
   * at t = 0 out of memory; KLU grows the block by 1.2 x when 3 is short. */
  c->common.initmem = ks_tuning_from_env().klu_initmem; /* 3 */
  if (configure) configure(&c->common, configure_data);
  SUNLinearSolver S = ks_linsol_new(ctx, c, &klu_ops);
  if (!S) free(c);
  return S;
}

/* The counters. */
void ks_klu_solver_counts(SUNLinearSolver S, ks_klu_counts *out) {
  if (ks_split_solver_is(S)) ks_split_solver_counts(S, out);
  else *out = CONTENT(S)->counts;
}
