/* Rank changes of the loop blocks while the mechanism moves. A block that
 * passes through a singular configuration (an N-four-bar with every bar
 * horizontal) loses rank for an instant; its constraint rows become dependent
 * and the Newton matrix singular. After each step the monitor runs the
 * rank-revealing PUTD (ordered: closure rows last) of every loop block at the
 * current configuration and switches off the rows that have become nearly
 * dependent (remaining norm below tau_off of their own), and switches them
 * back on once they are clearly independent again (above tau_on > tau_off);
 * a switched row keeps its state for the next hold_steps checks (the planar
 * monitor's policy, planar_rank.h: one hysteresis for both).
 * Blocks too large for the dense kernel get the same ordered decision from the
 * sparse Cholesky factor of their rows' Gram matrix (rank_gram.h). */
#ifndef KANESIM_RANK_MONITOR_H
#define KANESIM_RANK_MONITOR_H

#include "model/maximal.h"
#include "linalg/rank_gram.h"
#include "base/tuning.h"

typedef struct {
  int nblock;
  int *blk_adr;      /* (nblock + 1) CSR of the active rows (a) of each block */
  int *blk_rows;     /* active-row indices */
  int *blk_ncol;     /* (nblock) local speed columns */
  int *col_body;     /* (nbody) scratch: local column of each body, -1 */
  double *A, *work;  /* dense block and PUTD workspace, sized for the largest block */
  int *iwork;
  int *dep_on, *dep_off; /* (nrow_active) scratch */
  double tau_off, tau_on;
  int *hold;         /* (nrow_active) checks left before a switched row may switch again */
  int hold_steps;    /* checks a switched row keeps its state (ks_tuning's rank_hold) */
  long checks, switches;
  int unmonitored;   /* blocks not monitored: chains of loops, whose Gram factor is dense */
  ks_rank_gram *gram;/* (nblock) sparse check of the blocks too large for the dense kernel
                        (gram[k].n == 0 for a dense block) */
  double *rowvec;    /* (12 x rows of the largest sparse block) normalised rows */
  int *gram_dep;     /* (rows of the largest sparse block) */
} ks_rank_monitor;

/* Workspaces for the model's loop blocks (nothing when there are none). */
int ks_rank_monitor_init(ks_rank_monitor *rm, const ks_model *m, const ks_tuning *tu);
/* Re-decide e->row_on at q; returns the number of rows switched. */
int ks_rank_monitor_update(ks_rank_monitor *rm, ks_maximal *e, const double *q);
/* Free. */
void ks_rank_monitor_free(ks_rank_monitor *rm);

#endif
