/* What an output row holds, as quantities rather than columns: the engines
 * fill a frame at the output state (joint coordinates, rates and
 * accelerations, body positions, joint loads), and sim/output.c alone turns it
 * into the row's columns (their names and order: CONTRACT.md). */
#ifndef KANESIM_OUTPUT_FRAME_H
#define KANESIM_OUTPUT_FRAME_H

#include "kanesim/model.h"

/* Which optional column groups a row has. */
typedef struct {
  int loads;  /* each joint's Fx Fy Fz Mx My Mz */
  int poses;  /* each body's qw qx qy qz after its z */
  int energy; /* T, V last */
} ks_output_columns;

typedef struct {
  double t;
  double *joint_q; /* (njoint x 7) joint coordinates (joint_nq of each used) */
  double *joint_u; /* (njoint x 6) joint rates (joint_nu of each) */
  double *joint_a; /* (njoint x 6) joint accelerations */
  double *body_x;  /* (nbody x 3) mass-centre positions, world */
  double *load;    /* (njoint x 6) force and moment of each joint on its child (world; about the
                      child frame origin), or NULL when loads are not asked */
  double *body_q;  /* (nbody x 4) orientation [w x y z] body -> world, or NULL when poses are not asked */
  double energy[2];/* kinetic, potential (when energy is asked) */
} ks_output_frame;

/* Allocate the arrays of model m for the columns c (load, body_q only when
 * asked). Returns 0 or KS_ERR_MEMORY. */
int ks_output_frame_init(ks_output_frame *f, const ks_model *m, const ks_output_columns *c);

/* Free the arrays. */
void ks_output_frame_free(ks_output_frame *f);

#endif
