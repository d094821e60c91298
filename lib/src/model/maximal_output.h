/* Output quantities from a maximal-coordinate state (q, v): the joint
 * coordinates, rates and accelerations and the body positions of an output
 * frame (output_frame.h), the accelerations and constraint loads from the 3-D
 * acceleration-level system (ks_maximal_accelerations, never from an
 * integrator's algebraic variables), and the minimum-norm split of the loads
 * over the dependent rows of small loop blocks. The 3-D engine's frames, the
 * planar engine's where a scene is not flat, and the joint path's loads where
 * a scene has dependent rows all come from here. */
#ifndef KANESIM_MAXIMAL_OUTPUT_H
#define KANESIM_MAXIMAL_OUTPUT_H

#include "kanesim/status.h"
#include "model/maximal.h"
#include "model/output_frame.h"

typedef struct {
  ks_maximal *kin;   /* the model's maximal equations (the caller's) */
  double *qprev;     /* (njoint x 7) last joint coordinates, for continuous angles */
  double *vdot;      /* (nv) accelerations of the last solve */
  double *lambda;    /* (nrow_active) multipliers of the last solve */
  double *lam_full;  /* (nrow) multipliers by row, zero on dropped rows */
} ks_maximal_output;

/* Workspaces over kin (kept); qprev starts at the scene's q0. Returns 0 or KS_ERR_MEMORY. */
int ks_maximal_output_init(ks_maximal_output *o, ks_maximal *kin);

/* Free the workspaces. */
void ks_maximal_output_free(ks_maximal_output *o);

/* The joint and body quantities of f at time t from (q, v) and the
 * accelerations vdot (nv); joint angles continue from the last frame's. */
void ks_maximal_output_motion(ks_maximal_output *o, double t, const double *q, const double *v,
                              const double *vdot, ks_output_frame *f);

/* The whole frame at (t, q, v) from the acceleration-level system, loads when
 * f->load is set. Returns 0, KS_ERR_SINGULAR or KS_ERR_MEMORY (in err). */
int ks_maximal_output_frame(ks_maximal_output *o, double t, const double *q, const double *v,
                            ks_output_frame *f, ks_error *err);

/* Only the joint loads (njoint x 6) at (t, q, v) with the minimum-norm split;
 * 1 (load untouched) when the system is singular there, 0, or KS_ERR_MEMORY (in err). */
int ks_maximal_output_loads(ks_maximal_output *o, double t, const double *q, const double *v, double *load,
                            ks_error *err);

/* The error of a singular acceleration-level system at time t, in err. */
int ks_maximal_output_singular(const ks_model *m, double t, ks_error *err);

#endif
