/* Constraint rows of each joint type in maximal coordinates: which
 * primitives a type uses, and their values φ and velocity Jacobian rows. */
#ifndef KANESIM_JOINT_ROWS_H
#define KANESIM_JOINT_ROWS_H

#include "kanesim/model.h"

/* The rows of a joint type: for k < ks_joint_type_ncon(type), kind[k],
 * axis pair ax[k][2] and load-component label comp[k]. */
void ks_joint_row_layout(int type, int *kind, int (*ax)[2], int *comp);

/* Value and velocity Jacobian of row r. xpos/xmat are all body poses.
 * Jp, Jc (6 each): coefficients of the parent's and the child's speeds
 * (v world, omega BODY axes); zero for the ground, omega part zero for particles. */
void ks_row_eval(const ks_model *m, int r, const double *xpos, const double *xmat, double *phi,
                 double Jp[6], double Jc[6]);

#endif
