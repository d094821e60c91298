/* The planar engine's residual and Newton-matrix fill on threads (issue #4,
 * "Both cores"), with the same bits on any number of threads and the same
 * bits as the one-row-at-a-time loops they replace.
 *
 * Constraint rows scatter into entries shared by several rows (the bodies'
 * F_q, F_v and Hessian blocks), so each pass runs twice over the problem:
 *   residual: rows (φ, J v, gradients kept per row), then coordinates, each
 *     gathering its rows' terms in the order of an incidence list built once
 *     (rows ascending, then the row's six locations), as the loop over rows
 *     added them (on one thread that loop itself: one pass over memory);
 *   Newton matrix: coordinates and rows write their terms ("puts") at value
 *     indices found once at create; an entry with one put is written by it,
 *     an entry with several gets its puts in a slot buffer and is then summed
 *     from 0 in the puts' order, the order of the loop over rows.
 * No floating-point sum depends on the thread count. The force elements'
 * finite differences stay with the caller (serial, after the fill: few). */
#ifndef KANESIM_PLANAR_FILL_H
#define KANESIM_PLANAR_FILL_H

#include <stdint.h>

#include "engine/planar/planar_rows.h"
#include "linalg/sparse.h"

typedef struct {
  int threads;        /* OpenMP threads of the passes (1: serial) */
  int np, na;         /* coordinates, active rows */
  const int *act;     /* (na) active rows into p->rows (the engine's) */
  int64_t off_v, off_lam, off_mu;
  double *row_g;      /* (na x 6) gradients of the rows in the last residual (threads > 1, else NULL) */
  int64_t *inc_ptr;   /* (np + 1; threads > 1, else NULL) incidences of coordinate i: inc_slot[inc_ptr[i] .. inc_ptr[i+1]) */
  int64_t *inc_slot;  /* (ninc) 6 a + z: location z of active row a, index into row_g */
  int32_t *body_dest; /* (np x 3) where the coordinate's three puts go (row_dest coding) */
  int64_t *row_first; /* (na + 1) first put of row a in row_dest */
  int32_t *row_dest;  /* (nput) >= 0: value index written by this put alone; -1: outside the
                         pattern; <= -2: slot -2 - dest of slot (32-bit: ~80 puts a body) */
  double *slot;       /* (nslot) puts into shared entries */
  int64_t nsum;       /* shared entries (several puts, or none: summed from 0) */
  int32_t *sum_entry; /* (nsum) value index */
  int32_t *sum_first; /* (nsum + 1) slots of each: sum_slot[sum_first[e] .. sum_first[e+1]) */
  int32_t *sum_slot;  /* (nslot) slot indices in put order */
} ks_planar_fill;

/* Plan the passes for the active rows act (na; kept by reference) of p over
 * the Newton-matrix pattern A (kept by index only: its values' layout), on
 * threads threads. Returns 0 or KS_ERR_MEMORY. */
int ks_planar_fill_init(ks_planar_fill *pf, const ks_pmodel *p, const int *act, int na, const ks_csc *A,
                        int threads);

/* The residual's constraint part and mass terms:
 *   F_q = ẏ_q − v − φ_qᵀ μ,  F_v = M ẏ_v − f − Jᵀ λ,  F_λ = J v,  F_μ = φ,
 * rows with on[a] = 0 giving F_λ = λ, F_μ = μ; f (np) the applied forces. */
void ks_planar_fill_residual(ks_planar_fill *pf, const ks_pmodel *p, const int *on, const double *f,
                             const double *y, const double *yp, double *F);

/* Every value of the Newton matrix ∂F/∂y + cj ∂F/∂ẏ except the force
 * elements' terms (the caller adds those after): val (nnz of A). */
void ks_planar_fill_newton(ks_planar_fill *pf, const ks_pmodel *p, const int *on, double cj, const double *y,
                           double *val);

/* Free the plan. */
void ks_planar_fill_free(ks_planar_fill *pf);

#endif
