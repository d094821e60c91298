/* Our own SUNLinearSolver over KLU (klu_* on 32-bit indices when the sizes
 * fit, else klu_l_*; klu_solver.c says why): symbolic analysis once, numeric
 * refactorisation at every setup and a full factorisation only when the
 * refactorisation breaks down (a zero pivot, or a pivot ratio below 1e-13
 * together with pivot growth 100 x that of the last full factorisation). SUNDIALS' own KLU
 * wrapper re-factors from scratch whenever its condition estimate exceeds
 * eps^(-2/3), which the index-2 Newton matrix always does: measured on a
 * 100-rod chain, that cost the full factorisation at every setup. */
#ifndef KANESIM_KLU_SOLVER_H
#define KANESIM_KLU_SOLVER_H

#include <klu.h>
#include <sundials/sundials_linearsolver.h>

/* Counters of a KLU solver. */
typedef struct {
  long analyses, factors, refactors, solves;
  long rejected;      /* refactorisations replaced by a full factorisation (breakdown or rcond <= 1e-13) */
  double analyse_s, factor_s, refactor_s, solve_s; /* wall seconds spent in each (the rcond
                                                      estimate counts with the refactorisation) */
  int64_t lu_nnz;     /* entries of L + U (+ off-diagonal BTF blocks) of the last factorisation */
  int out_of_memory;  /* 1: a factorisation failed for want of memory (setup failed unrecoverably) */
  int index_bits;     /* 32: KLU's int interface (klu_*), 64: klu_l_*; 0 before the first setup */
} ks_klu_counts;

/* A SUNLinearSolver on content with the operations of ops (copied; NULL
 * entries: not provided), as the solvers of this folder and the joint
 * engine's build theirs; NULL when out of memory (content stays the caller's). */
SUNLinearSolver ks_linsol_new(SUNContext ctx, void *content, const struct _generic_SUNLinearSolver_Ops *ops);

/* A direct solver for n x n CSC SUNMatrix_Sparse matrices. configure (may be
 * NULL) is called once on the klu_l_common before the analysis (orderings). */
SUNLinearSolver ks_klu_solver_new(SUNContext ctx, int64_t n, void (*configure)(klu_l_common *, void *),
                                  void *configure_data);

/* The largest n, nnz(A) and L + U estimate that KLU's 32-bit interface is
 * used for: INT32_MAX - 1, or the environment's KS_KLU_INT32_LIMIT (tests
 * lower it to force the 64-bit path). */
int64_t ks_klu_int32_limit(void);

/* The counters. */
void ks_klu_solver_counts(SUNLinearSolver S, ks_klu_counts *c);

#endif
