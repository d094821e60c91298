/* Joint loads of a planar scene in 3-D terms (CONTRACT.md: force F and moment
 * M, world axes, M about the child frame origin, as output.c's joint_load)
 * from the planar engine's in-plane multipliers, without the 3-D
 * acceleration-level system.
 *
 * The in-plane components of each joint's load (F·e1, F·e2, M·n) are those of
 * the planar λ: the same equations. The out-of-plane ones (F·n, M·e1, M·e2) are
 * zero when the scene is flat: no applied force or moment out of the plane
 * (gravity ⟂ n, n a principal axis of every body, joint axes along or across
 * n, force points and every constraint row acting at the body's own height),
 * and every 3-D row purely in-plane or purely out-of-plane. Then the
 * out-of-plane equations are homogeneous and decoupled: their unique solution
 * (tree), and their minimum-norm one (the redundant out-of-plane rows of a
 * planar loop), is zero. Scenes that are not flat keep the 3-D solve. */
#ifndef KANESIM_PLANAR_LOADS_H
#define KANESIM_PLANAR_LOADS_H

#include "engine/planar/planar_rows.h"

/* Whether planar model p is flat in the sense above (checked at the initial
 * state; rotations about n keep it so). 1 or 0; 0 also when out of memory. */
int ks_planar_loads_in_plane(const ks_pmodel *p);

/* Each joint's load, 6 values a joint (Fx, Fy, Fz, Mx, My, Mz) into out
 * (njoint x 6), from the multipliers lam (na) of the active rows act (na
 * indices into p->rows) at the planar coordinates q (np); xpos, xmat: the 3-D
 * body poses at the same state (ks_body_poses). */
void ks_planar_joint_loads(const ks_pmodel *p, const int *act, int na, const double *q, const double *lam,
                           const double *xpos, const double *xmat, double *out);

#endif
