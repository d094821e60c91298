/* Projection of a state onto the enforced constraints: Gauss-Newton on the
 * positions with minimum-norm steps (metric: identity on translations, the
 * length scale squared on rotations), then the minimum-change velocity
 * projection. Used when loop-block rows are switched back on. */
#ifndef KANESIM_PROJECTION_H
#define KANESIM_PROJECTION_H

#include "model/maximal.h"

/* Project q (nq) and v (nv) in place onto the rows with e->row_on set.
 * Returns 0, or KS_ERR_ASSEMBLY when Gauss-Newton does not converge. */
int ks_project_state(ks_maximal *e, double *q, double *v);

#endif
