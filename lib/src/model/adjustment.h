/* What the assembly changed: the largest change of a joint coordinate and of
 * a joint rate against the scene's q0 / u0, in the joint's units. */
#ifndef KANESIM_ADJUSTMENT_H
#define KANESIM_ADJUSTMENT_H

#include "kanesim/model.h"

/* Fill m->assembly_q, m->assembly_u, m->max_adjustment and m->adjust_joint
 * from the assembled m->q0, m->v0. */
void ks_adjustment_measure(ks_model *m);

#endif
