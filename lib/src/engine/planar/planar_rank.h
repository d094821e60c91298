/* Rank of the planar engine's loop blocks: the in-plane rows of each loop
 * block in order (tree joints' rows first), and the ordered rank decision at
 * a configuration through the sparse Cholesky factor of the rows' Gram matrix
 * (rank_gram.h: the same decision as the ordered PUTD, O(fill)). Used for the
 * initial decision of blocks too large for the dense PUTD and, after every
 * step, as the rank monitor of rank_monitor.h (rows switched off when their
 * remaining relative norm falls below tau_off, on again above tau_on). */
#ifndef KANESIM_PLANAR_RANK_H
#define KANESIM_PLANAR_RANK_H

#include "kanesim/model.h"
#include "engine/planar/planar_rows.h"
#include "linalg/rank_gram.h"

typedef struct {
  int nblock;
  int *adr;          /* (nblock + 1) CSR into rows */
  int *rows;         /* indices into the caller's row list (ordered: tree rows first) */
  ks_rank_gram *gram;/* (nblock) */
  double *rowvec;    /* (6 x rows of the largest block) normalised gradients */
  int *dep;          /* (2 x rows of the largest block) */
  double tau_off, tau_on;
  int *hold;         /* (rows) checks left before a switched row may switch again */
  int hold_steps;
  long checks, switches;
} ks_planar_rank;

/* Blocks of the rows list[0..n) (indices into p->rows) by the model's loop
 * blocks; a switched row keeps its state for hold_steps checks (ks_tuning's
 * rank_hold, 30). Returns 0 or KS_ERR_MEMORY. */
int ks_planar_rank_init(ks_planar_rank *pr, const ks_pmodel *p, const int *list, int n, int hold_steps);
/* The ordered decision of block k at q and relative tolerance tol: dep[i] = 1
 * for the block's i-th row (pr->rows[adr[k] + i]) when dependent. Returns the rank. */
int ks_planar_rank_block(ks_planar_rank *pr, const ks_pmodel *p, const int *list, int k, const double *q,
                         double tol, int *dep);
/* Monitor after a step: re-decide row_on (indexed like list) at q with the
 * hysteresis band; returns the number of rows switched. */
int ks_planar_rank_update(ks_planar_rank *pr, const ks_pmodel *p, const int *list, const double *q,
                          int *row_on);
/* Free. */
void ks_planar_rank_free(ks_planar_rank *pr);

#endif
