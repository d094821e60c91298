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

#include "kanesim/model.h"
#include "linalg/sparse.h"

/* Below this many unknowns two threads do not pay (measured: bench_scaling --threads). */
#define KS_PARALLEL_MIN_UNKNOWNS 20000

/* 1 when a matrix of ny unknowns goes to the split solver with threads threads. */
int ks_parallel_split_wanted(int64_t ny, int threads);

/* The two bodies of joint j (-1: the ground) into owner[0..1]. */
void ks_parallel_joint_owners(const ks_model *m, int j, int *owner);

/* The split solver for a Newton matrix of n unknowns with pattern A, each
 * unknown i owned by the bodies owner[2i], owner[2i + 1] (the engine's layout
 * decides them; -1 the ground), or NULL when there is no plan (an owner
 * missing, fewer than 4 bodies, METIS fails, an entry of A joins the halves)
 * or memory runs out: the caller then uses KLU. Frees owner (malloc'd, 2n). */
SUNLinearSolver ks_parallel_split_owners(SUNContext ctx, const ks_model *m, int64_t n, int *owner, const ks_csc *A,
                                         int threads);

/* A state vector of length n: OpenMP with threads threads when threads > 1
 * and n >= KS_PARALLEL_MIN_UNKNOWNS (or KS_OMP_VECTORS=1), else serial. */
N_Vector ks_parallel_vector(sunindextype n, int threads, SUNContext ctx);

#endif
