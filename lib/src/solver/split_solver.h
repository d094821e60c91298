/* A SUNLinearSolver for two cores: the Newton matrix's unknowns split into two
 * halves and a small separator (a two-way bisection of the mechanism's bodies,
 * split_plan.c), each half factored by its own KLU on its own thread, closed by
 * the dense Schur complement of the separator:
 *
 *   [A00  0   A0s] [x0]   [b0]
 *   [ 0  A11  A1s] [x1] = [b1]     S = Ass - As0 A00⁻¹ A0s - As1 A11⁻¹ A1s.
 *   [As0 As1  Ass] [xs]   [bs]
 *
 * Each half is ordered so that the unknowns next to the separator come last;
 * with KLU's factors P (R⁻¹ App) Q = L U the coupling blocks X = L⁻¹ P R⁻¹ Aps
 * and Y = U⁻ᵀ (Asp Q)ᵀ are then nonzero only on a short tail of the pivot
 * order, so S costs a few dense tail products per factorisation and every
 * solve is one forward and one backward substitution per half, in parallel,
 * plus the ns x ns separator solve. The arithmetic does not depend on the
 * thread count (same operations in the same order): results are bitwise equal
 * with 1 and 2 threads. */
#ifndef KANESIM_SPLIT_SOLVER_H
#define KANESIM_SPLIT_SOLVER_H

#include <stdint.h>

#include <sundials/sundials_linearsolver.h>

#include "kanesim/model.h"
#include "solver/klu_solver.h"

/* Which half each unknown of an n x n Newton matrix belongs to, and the order
 * each half eliminates its unknowns in. */
typedef struct {
  int64_t n;
  signed char *part; /* (n) 0 or 1: a half; 2: the separator */
  int64_t *order;    /* (n) order[k] = the unknown placed k-th (halves take their own in this order) */
  int separator_bodies; /* bodies in the separator */
} ks_split_plan;

/* The plan for a matrix whose unknown i belongs to the bodies owner[2i] and
 * owner[2i + 1] (-1: the ground; a body's own coordinates name it twice, a
 * joint's rows its two bodies): METIS bisects the graph of bodies (joints and
 * springs), one body of every joint or spring that joins the halves moves to
 * the separator, an unknown whose owners lie in one half (or the ground)
 * goes there, the rest (the separator bodies' unknowns, the rows of joints
 * touching them) is the separator; within a half, bodies far from it come
 * first and each joint's rows follow the later of its two bodies (so KLU keeps
 * diagonal pivots, ordering.c). 0, KS_ERR_MEMORY, or KS_ERR_ARGUMENT when the
 * mechanism has fewer than 4 bodies or METIS fails. */
int ks_split_plan_init(ks_split_plan *sp, const ks_model *m, int64_t n, const int *owner);
/* Free the arrays. */
void ks_split_plan_free(ks_split_plan *sp);

/* Entries of the n x n CSC pattern (cp, ri) that couple the two halves of
 * plan directly (must be 0 for the split solver). */
int64_t ks_split_plan_cross(const ks_split_plan *sp, const int64_t *cp, const int64_t *ri);

/* The split solver for plan (copied; the plan may be freed afterwards), using
 * up to threads OpenMP threads (1 or 2 make a difference). NULL when out of
 * memory. Its first setup fails (SUNLS_ILL_INPUT) when the matrix's pattern
 * couples the halves directly (ks_split_plan_cross). */
SUNLinearSolver ks_split_solver_new(SUNContext ctx, const ks_split_plan *plan, int threads);
/* 1 when S was made by ks_split_solver_new. */
int ks_split_solver_is(SUNLinearSolver S);
/* The counters (factorisations of the halves count once per setup). */
void ks_split_solver_counts(SUNLinearSolver S, ks_klu_counts *c);
/* Separator size and half sizes after the first setup (0 before). */
void ks_split_solver_sizes(SUNLinearSolver S, int64_t *ns, int64_t *n0, int64_t *n1);

#endif
