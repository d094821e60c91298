/* Fill-reducing orderings for KLU (klu_l_*, 64-bit indices): METIS nested
 * dissection, AMD, COLAMD and the natural body-by-body order, set on a
 * klu_l_common (our solvers) or on SUNDIALS' KLU linear solver before the
 * symbolic analysis (klu_l_analyze, once per pattern).
 *
 * Two levels. On a bare pattern, METIS_NodeND on A + Aᵀ goes through KLU's
 * user-ordering hook and AMD, COLAMD are KLU's own. But the Newton and KKT
 * matrices are saddle points whose multiplier (λ, μ) diagonals are zero:
 * a symmetric ordering of A + Aᵀ (METIS, AMD) assumes diagonal pivots, KLU's
 * partial pivoting then rejects them and the fill explodes (bench/results/
 * ordering.md: 33 x nnz(A) with AMD on a 100-rod chain, 53 x on a 100-rung
 * ladder; METIS 5 - 10 x). So with the model
 * known, METIS, AMD and natural order the BODIES (the graph of bodies and
 * joints) and expand that order to the unknowns, each joint's rows right
 * after the later of its two bodies: every multiplier pivot is then a Schur
 * complement J W⁻¹ Jᵀ, nonzero, and KLU keeps the diagonal. COLAMD (a column
 * ordering meant for partial pivoting) stays on the pattern, and is measured
 * fastest: refactorisation 1.4 - 1.7 x faster than body-level AMD or natural,
 * 4 - 5 x than body-level METIS, on chains and ladders of 10² - 10⁵ rods; it
 * is what AUTO means.
 *
 * KLU's BTF pre-ordering stays as klu_l_defaults sets it (on) for the
 * pattern-level orderings; a given (body-level) order switches it off, since
 * BTF's own permutation would replace it (a connected mechanism is one BTF
 * block anyway). */
#ifndef KANESIM_ORDERING_H
#define KANESIM_ORDERING_H

#include <stdint.h>

#include <klu.h>
#include <sundials/sundials_linearsolver.h>

#include "model/maximal.h"
#include "linalg/sparse.h"

typedef enum {
  KS_ORDER_AUTO = 0,   /* the measured default (ks_ordering_resolve_model): COLAMD */
  KS_ORDER_METIS = 1,  /* nested dissection (METIS_NodeND) */
  KS_ORDER_AMD = 2,    /* approximate minimum degree */
  KS_ORDER_COLAMD = 3, /* KLU ordering 1: COLAMD on the columns of A */
  KS_ORDER_NATURAL = 4 /* body by body, breadth-first from the ground; on a bare pattern its own order */
} ks_ordering;

/* "auto", "metis", "amd", "colamd", "natural" (exact, lower case) to the
 * enum; -1 for anything else or NULL. */
int ks_ordering_parse(const char *name);
/* The name of an ordering ("auto", ...), "?" when out of range. */
const char *ks_ordering_name(int ordering);
/* KS_ORDER_AUTO on a bare pattern (no model): COLAMD; any other value
 * unchanged. */
int ks_ordering_resolve(int ordering);
/* KS_ORDER_AUTO for model m: the fastest measured for its topology
 * (bench/results/ordering.md); any other value unchanged. */
int ks_ordering_resolve_model(int ordering, const ks_model *m);

/* A fixed order of a matrix's unknowns for KLU. */
typedef struct {
  int64_t n;     /* unknowns */
  int64_t *perm; /* (n) perm[k] = unknown placed k-th; NULL: none (KLU orders) */
} ks_matrix_order;

/* The graph of bodies, joined by joints and springs, as a symmetric CSC
 * pattern (nbody x nbody, both directions, no diagonal). 0 or KS_ERR_MEMORY. */
int ks_body_graph(const ks_model *m, ks_csc *g);

/* The order of the bodies for ordering (AUTO resolved for m): natural m->tree_order;
 * metis METIS_NodeND, amd AMD, on the graph of bodies joined by joints and
 * springs (vertex weights: unknowns per body). order (nbody): order[k] = body
 * placed k-th. KS_ERR_ARGUMENT for COLAMD (no body-level form), KS_ERR_MEMORY. */
int ks_body_order(const ks_model *m, int ordering, int *order);
/* The Newton matrix's unknowns (ks_maximal layout [q | v | λ | μ | quaternion
 * rows]) in the body order of ordering (AUTO resolved for the model): each
 * body's q, v and quaternion row, then the λ and μ rows of the joints whose
 * later body it is. For COLAMD, o->perm = NULL (KLU orders). 0, KS_ERR_MEMORY,
 * KS_ERR_ARGUMENT. */
int ks_newton_order_init(ks_matrix_order *o, const ks_maximal *e, int ordering);
/* The same for the KKT matrix (ks_kkt layout [v (nv) | rows (nrow_active)]):
 * each body's speeds, then the rows of the joints whose later body it is. */
int ks_kkt_order_init(ks_matrix_order *o, const ks_model *m, int ordering);
/* Free (o->perm = NULL, n = 0). */
void ks_matrix_order_free(ks_matrix_order *o);

/* KLU user_order callbacks (Common->ordering = 3). KLU calls them once per BTF
 * block bigger than 3 x 3 with that block's n x n CSC pattern (Ap, Ai:
 * block-local row indices, no duplicates, maybe unsorted) and expects
 * Perm[k] = the block-local index of the row and column placed k-th (one
 * symmetric permutation for both). They return the number of nonzeros of the
 * Cholesky factor of the symmetrised pattern in that order, diagonal
 * included (KLU sizes L and U from it), -1 when not counted (too much fill:
 * KLU then sizes as for COLAMD), and 0 on failure (klu_l_analyze then fails
 * with Common->status = KLU_INVALID). */
/* METIS_NodeND on A + Aᵀ without its diagonal; fails when n or the edge
 * count does not fit METIS' 32-bit idx_t, or out of memory. */
SuiteSparse_long ks_ordering_metis_klu(SuiteSparse_long n, SuiteSparse_long *Ap, SuiteSparse_long *Ai,
                                       SuiteSparse_long *Perm, klu_l_common *Common);
/* The ks_matrix_order in Common->user_data when it has the block's size (BTF
 * off: the block is the whole matrix, in its own indices), else the identity. */
SuiteSparse_long ks_ordering_given_klu(SuiteSparse_long n, SuiteSparse_long *Ap, SuiteSparse_long *Ai,
                                       SuiteSparse_long *Perm, klu_l_common *Common);

/* The same two for KLU's 32-bit interface (klu_common; what ks_klu_solver and
 * the split solver use when the sizes fit in int): the same orders and
 * estimates (-1 also when the estimate passes INT_MAX). */
int ks_ordering_metis_klu32(int n, int *Ap, int *Ai, int *Perm, klu_common *Common);
int ks_ordering_given_klu32(int n, int *Ap, int *Ai, int *Perm, klu_common *Common);

/* Copy the settings of c64 (the parameters: ordering, btf, scale, tol,
 * memory sizes, user_data) onto c32, the ordering callbacks above to their
 * 32-bit twins. KS_ERR_ARGUMENT when c64 has another user_order (no twin). */
int ks_ordering_klu32_settings(klu_common *c32, const klu_l_common *c64);

/* The METIS ordering of an n x n CSC pattern: perm (n), perm[k] = original
 * index placed k-th; lnz (may be NULL) as the callbacks return. 0,
 * KS_ERR_ARGUMENT (too big for idx_t, or a bad index) or KS_ERR_MEMORY. */
int ks_ordering_metis(int64_t n, const int64_t *Ap, const int64_t *Ai, int64_t *perm, double *lnz);

/* Set Common for ordering (AUTO resolved). With a given order (o and o->perm
 * not NULL: from ks_newton_order_init / ks_kkt_order_init for the same
 * ordering; it must outlive klu_l_analyze): ordering = 3, user_order =
 * ks_ordering_given_klu, user_data = o, btf = 0. Without: METIS ordering = 3
 * with ks_ordering_metis_klu, AMD 0, COLAMD 1, natural 3 with
 * ks_ordering_given_klu (the matrix's own order) and btf = 0. Everything
 * else stays as klu_l_defaults set it. Call before klu_l_analyze. 0 or
 * KS_ERR_ARGUMENT. */
int ks_ordering_apply_klu_given(klu_l_common *Common, int ordering, const ks_matrix_order *o);
/* The same without a given order (pattern level). */
int ks_ordering_apply_klu(klu_l_common *Common, int ordering);

/* What the configure hook takes. */
typedef struct {
  int ordering;               /* ks_ordering */
  const ks_matrix_order *order; /* may be NULL */
} ks_ordering_choice;
/* ks_ordering_apply_klu_given as a configure hook of ks_klu_solver_new: data
 * a const ks_ordering_choice * (NULL: AUTO, no given order). */
void ks_ordering_configure_klu(klu_l_common *Common, void *data);

/* The same on SUNDIALS' KLU solver (SUNLinSol_KLU) through
 * SUNLinSol_KLUGetCommon, before its first setup. 0 or KS_ERR_ARGUMENT. */
int ks_ordering_apply_sunklu_given(SUNLinearSolver LS, int ordering, const ks_matrix_order *o);
int ks_ordering_apply_sunklu(SUNLinearSolver LS, int ordering);

#endif
