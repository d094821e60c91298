/* The IDA Newton matrix ∂F/∂y + c_j ∂F/∂ẏ of the maximal GGL residual, every
 * block analytic: second derivatives of the three row primitives (through the
 * rotation of the normalised quaternion), the kinematic map and its
 * multiplier terms, gyroscopic terms, springs with damping and joint torques.
 * No residual evaluations; ks_newton_matrix_fill (coloured differences) stays
 * as the fallback and the tests' oracle. */
#ifndef KANESIM_NEWTON_ANALYTIC_H
#define KANESIM_NEWTON_ANALYTIC_H

#include "model/maximal.h"
#include "engine/maximal/newton_matrix.h"

/* Values of the Newton matrix at (t, y, yp) into val (nm->A.nnz): every entry
 * of the pattern nm->A is written (entries with no term get 0).
 *   nm      pattern from ks_newton_matrix_init (its ftmp is used as scratch)
 *   e       engine of the same model (its pose and row workspaces are overwritten)
 *   y, yp   (e->ny) inputs, not modified; F is linear in yp, so yp does not enter
 *   cj      IDA's c_j */
void ks_newton_matrix_fill_analytic(ks_newton_matrix *nm, ks_maximal *e, double t, double cj,
                                    const double *y, const double *yp, double *val);

#endif
