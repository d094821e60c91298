/* The engine interface: what an engine (a formulation of the equations of
 * motion with its unknowns) gives the integrator drivers, as an ops table in
 * the SUNDIALS habit (NULL = not provided). The IDA driver (ida_driver.h)
 * owns tolerances, relaxation, the attainable-accuracy floor, restarts,
 * counters, failure lines and the advance loop; an engine owns its unknowns,
 * their equations and what they mean.
 *
 * The unknowns y (ny) of an index-2 GGL engine: differential ones first
 * (coordinates from 0, speeds from off_v), then the algebraic multipliers
 * (λ from off_lam, μ from off_mu to ny). */
#ifndef KANESIM_ENGINE_H
#define KANESIM_ENGINE_H

#include <stddef.h>
#include <stdint.h>

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include "kanesim/model.h"
#include "kanesim/sim.h"
#include "sparse.h"

typedef struct {
  const char *mode_note; /* appended to the time in failure lines, e.g. " (planar mode)"; "" for none */
  /* initial coordinates and speeds of the model into y (zeroed, ny) */
  void (*initial)(void *e, double *y);
  /* consistent λ (μ = 0) and ẏ for the q, v in y at time t; 0 or KS_ERR_SINGULAR */
  int (*consistent)(void *e, double t, double *y, double *yp);
  /* the residual F (ny) at (t, y, ẏ); 0, or > 0 when not finite (IDA retries smaller) */
  int (*residual)(void *e, double t, const double *y, const double *yp, double *F);
  /* Newton-matrix values ∂F/∂y + cj ∂F/∂ẏ into val, in the pattern's order (r: F at y) */
  void (*newton)(void *e, double t, double cj, const double *y, const double *yp, const double *r,
                 double *val);
  /* the fixed Newton-matrix pattern (the driver moves its index arrays into IDA's matrix) */
  ks_csc *(*pattern)(void *e);
  /* the linear solver for that matrix (KLU, or the split solver on two threads); NULL on failure */
  SUNLinearSolver (*linsol)(void *e, SUNContext ctx);
  /* absolute tolerances of the multipliers λ (a: off_mu - off_lam values) at y, fl x the force scale */
  void (*lam_tolerances)(void *e, const double *y, double fl, double *a);
  /* the attainable-accuracy floor (ny, zero where none) at y, k = steps x eps times each unknown's scale */
  void (*floor)(void *e, const double *y, double k, double *f);
  /* project the q, v of y onto the enforced constraints; 0 or nonzero when it cannot */
  int (*project)(void *e, double *y);
  /* the loop blocks' rank monitor after a step at y: rows switched (> 0: restart) */
  int (*rank_update)(void *e, const double *y);
  /* after an accepted step at y: constraint violations into st (maxima), other tracking */
  void (*after_step)(void *e, const double *y, ks_sim_stats *st);
  /* the body or joint of unknown i, as text */
  void (*describe)(const void *e, int64_t i, char *buf, size_t n);
  /* the engine's own statistics into st (after the driver's counters) */
  void (*stats)(const void *e, ks_sim_stats *st);
} ks_engine_ops;

/* An engine: its ops, its data and its unknowns' layout. */
typedef struct {
  const ks_engine_ops *ops;
  void *data;
  const ks_model *m;
  int64_t ny, off_v, off_lam, off_mu;
  int monitored; /* 1: rank_update runs after every step (the model has loop blocks to watch) */
} ks_engine;

#endif
