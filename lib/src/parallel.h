/* What a second core changes on the maximal-coordinate engines (3-D and
 * planar): the Newton matrix goes to the split solver (split_solver.h: two
 * halves factored and solved on two threads, the separator's Schur
 * complement between them) and IDA's state vectors to SUNDIALS' OpenMP
 * vectors. With one thread, or below KS_PARALLEL_MIN_UNKNOWNS unknowns, both
 * stay serial (KLU on the whole matrix, serial vectors).
 *
 * KS_SPLIT=1 in the environment forces the split solver (also on one thread:
 * the tests compare it bitwise across thread counts), KS_SPLIT=0 keeps KLU;
 * KS_OMP_VECTORS=1 / 0 forces OpenMP / serial vectors when threads > 1. */
#ifndef KANESIM_PARALLEL_H
#define KANESIM_PARALLEL_H

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nvector.h>

#include "maximal.h"
#include "planar_rows.h"
#include "sparse.h"

/* Below this many unknowns two threads do not pay (measured: bench_scaling --threads). */
#define KS_PARALLEL_MIN_UNKNOWNS 20000

/* 1 when a matrix of ny unknowns goes to the split solver with threads threads. */
int ks_parallel_split_wanted(int64_t ny, int threads);

/* The split solver for the 3-D Newton matrix of e (layout of maximal.h,
 * pattern A), or NULL when there is no plan (fewer than 4 bodies, METIS
 * fails, an entry of A joins the halves) or memory runs out: the caller then
 * uses KLU. */
SUNLinearSolver ks_parallel_split_maximal(SUNContext ctx, const ks_maximal *e, const ks_csc *A, int threads);

/* The same for the planar engine's Newton matrix [p (np) | v (np) | λ (na) | μ (na)],
 * active rows act (na) into p->rows. */
SUNLinearSolver ks_parallel_split_planar(SUNContext ctx, const ks_pmodel *p, const int *act, int na,
                                         const ks_csc *A, int threads);

/* A state vector of length n: OpenMP with threads threads when threads > 1
 * and n >= KS_PARALLEL_MIN_UNKNOWNS (or KS_OMP_VECTORS=1), else serial. */
N_Vector ks_parallel_vector(sunindextype n, int threads, SUNContext ctx);

#endif
