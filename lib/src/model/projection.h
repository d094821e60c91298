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

/* The same keeping the joints with "hold": true in the model's scene at their
 * q0 / u0 (assembly only). Returns 0, KS_ERR_MEMORY, or KS_ERR_ASSEMBLY with
 * *bad_joint the held joint whose rates the closures and the other held
 * joints already fix (-1: Gauss-Newton did not converge). */
int ks_project_state_held(ks_maximal *e, double *q, double *v, int *bad_joint);

#endif
