/* Our own SUNLinearSolver over KLU: analyse once, refactor at every setup. */
#include "klu_solver.h"
#include "split_solver.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_sparse.h>

typedef struct {
  int64_t n;
  klu_l_common common;
  klu_l_symbolic *sym;
  klu_l_numeric *num;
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

/* Analyse once, then refactor; a full factorisation when the refactorisation
 * breaks down or its pivots grew (KS_KLU_GROWTH). */
static int setup(SUNLinearSolver S, SUNMatrix A) {
  klu_content *c = CONTENT(S);
  int64_t *cp = SUNSparseMatrix_IndexPointers(A), *ri = SUNSparseMatrix_IndexValues(A);
  double *val = SUNSparseMatrix_Data(A);
  double t0 = now_s();
  if (!c->sym) {
    c->sym = klu_l_analyze(c->n, cp, ri, &c->common);
    c->counts.analyses++;
    c->counts.analyse_s += now_s() - t0;
    t0 = now_s();
    if (!c->sym) return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_UNREC);
  }
  if (c->num) {
    int ok = klu_l_refactor(cp, ri, val, c->sym, c->num, &c->common) && c->common.status == KLU_OK;
    if (ok) ok = klu_l_rcond(c->sym, c->num, &c->common);
    if (ok && !(c->common.rcond > KS_KLU_RCOND))
      ok = klu_l_rgrowth(cp, ri, val, c->sym, c->num, &c->common) &&
           c->common.rgrowth >= KS_KLU_GROWTH * c->growth;
    c->counts.refactor_s += now_s() - t0;
    t0 = now_s();
    if (ok) {
      c->counts.refactors++;
      return (int)(c->last_flag = SUNLS_SUCCESS);
    }
    c->counts.rejected++;
    klu_l_free_numeric(&c->num, &c->common);
  }
  c->num = klu_l_factor(cp, ri, val, c->sym, &c->common);
  c->counts.factors++;
  c->counts.factor_s += now_s() - t0;
  if (!c->num && c->common.status == KLU_OUT_OF_MEMORY) { /* a smaller step cannot help */
    c->counts.out_of_memory = 1;
    return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_UNREC);
  }
  if (!c->num || c->common.status == KLU_SINGULAR) {
    if (c->num) klu_l_free_numeric(&c->num, &c->common);
    return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_REC); /* IDA retries with a smaller step */
  }
  c->counts.lu_nnz = c->num->lnz + c->num->unz + c->num->nzoff;
  c->growth = klu_l_rgrowth(cp, ri, val, c->sym, c->num, &c->common) ? c->common.rgrowth : 0.0;
  return (int)(c->last_flag = SUNLS_SUCCESS);
}

/* x = A⁻¹ b with the current factors. */
static int solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  klu_content *c = CONTENT(S);
  if (!c->num) return (int)(c->last_flag = SUNLS_PACKAGE_FAIL_REC);
  double t0 = now_s();
  N_VScale(1.0, b, x);
  int ok = (int)klu_l_solve(c->sym, c->num, c->n, 1, N_VGetArrayPointer(x), &c->common);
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
    if (c->num) klu_l_free_numeric(&c->num, &c->common);
    if (c->sym) klu_l_free_symbolic(&c->sym, &c->common);
    free(c);
  }
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

/* A direct solver for n x n CSC matrices. */
SUNLinearSolver ks_klu_solver_new(SUNContext ctx, int64_t n, void (*configure)(klu_l_common *, void *),
                                  void *configure_data) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return NULL;
  klu_content *c = calloc(1, sizeof *c);
  if (!c) {
    SUNLinSolFreeEmpty(S);
    return NULL;
  }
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
  c->common.initmem = getenv("KS_KLU_INITMEM") ? atof(getenv("KS_KLU_INITMEM")) : 3.0;
  if (configure) configure(&c->common, configure_data);
  S->content = c;
  S->ops->gettype = gettype;
  S->ops->initialize = initialize;
  S->ops->setup = setup;
  S->ops->solve = solve;
  S->ops->lastflag = lastflag;
  S->ops->free = solver_free;
  return S;
}

/* The counters. */
void ks_klu_solver_counts(SUNLinearSolver S, ks_klu_counts *out) {
  if (ks_split_solver_is(S)) ks_split_solver_counts(S, out);
  else *out = CONTENT(S)->counts;
}
