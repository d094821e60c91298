/* A joint's load on its child body from its rows' resultant: the output's
 * convention (world axes, moment about the child joint frame's origin, the
 * opposite of the load on the parent when the child is the ground). */
#ifndef KANESIM_JOINT_LOAD_H
#define KANESIM_JOINT_LOAD_H

#include "kanesim/model.h"

/* Joint j's load (F, M) from the resultant force f (world) and moment mw
 * (world, about the mass centre of the child, or of the parent when the child
 * is the ground; overwritten), at the body poses xpos (nbody x 3), xmat
 * (nbody x 9). */
void ks_joint_load_at_child(const ks_model *m, int j, const double *xpos, const double *xmat, const double f[3],
                            double mw[3], double F[3], double M[3]);

#endif
