/* The planar engine's acceleration-level / projection system
 *     [ W  Jᵀ ] [x]   [f]
 *     [ J  0  ] [y] = [g]
 * over the planar coordinates (W the mass diagonal, J the active in-plane
 * rows), for consistent starts, projections and the output rows'
 * accelerations and multipliers. Pattern and KLU analysis once (32-bit
 * indices: KLU's klu_* on int32 instead of klu_l_*, the same algorithm and
 * the same numbers at 2/3 of the factor's memory), numeric factorisation per
 * solve, freed after it. */
#ifndef KANESIM_PLANAR_KKT_H
#define KANESIM_PLANAR_KKT_H

#include <klu.h>
#include <stdint.h>

#include "engine/planar/planar_rows.h"

typedef struct {
  int32_t n, nnz;      /* np + na; entries */
  int32_t *colptr;     /* (n + 1) */
  int32_t *rowind;     /* (nnz) sorted within each column */
  double *val;         /* (nnz) */
  double *rhs;         /* (n) right-hand side, the solution after ks_planar_kkt_solve */
  klu_common common;
  klu_symbolic *sym;
} ks_planar_kkt;

/* Pattern for the active rows act (na indices into p->rows; rows of loop
 * blocks, which the rank monitor may switch off, get a diagonal entry) and
 * its KLU analysis. Returns 0, KS_ERR_MEMORY, or KS_ERR_ARGUMENT when the
 * pattern does not fit 32-bit indices. */
int ks_planar_kkt_init(ks_planar_kkt *k, const ks_pmodel *p, const int *act, int na);

/* Solve in place (k->rhs) at planar coordinates q; rows with on[a] == 0 get J
 * = 0 and 1 on the diagonal (on NULL: every row enforced). Returns 0 or
 * KS_ERR_SINGULAR. */
int ks_planar_kkt_solve(ks_planar_kkt *k, const ks_pmodel *p, const int *act, int na, const double *q,
                        const int *on);

/* Free everything (a zeroed k is fine). */
void ks_planar_kkt_free(ks_planar_kkt *k);

#endif
