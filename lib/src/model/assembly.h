/* Consistent initial state: forward kinematics over the spanning tree from
 * the joints' q0/u0, rank decisions of the loop blocks, Gauss-Newton assembly
 * of the loop closures with minimum-norm steps, and velocity projection. */
#ifndef KANESIM_ASSEMBLY_H
#define KANESIM_ASSEMBLY_H

#include "kanesim/model.h"

/* Fill m->q0, m->v0, joint lengths, spring rest lengths, row_active,
 * block_rank, nrow_active, ndof and the adjustment report. */
int ks_assemble_initial_state(ks_model *m, ks_error *err);

/* Decide the active rows from the loop-block ranks at configuration q. */
int ks_rank_decide(ks_model *m, const double *q, ks_error *err);

#endif
