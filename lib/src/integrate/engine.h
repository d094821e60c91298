/* The engine interface: what an engine (a formulation of the equations of
 * motion with its unknowns) gives the integrator drivers, as an ops table in
 * the SUNDIALS habit (NULL = not provided). The IDA driver (ida_driver.h)
 * owns tolerances, relaxation, the attainable-accuracy floor, restarts,
 * counters, failure lines and the advance loop; an engine owns its unknowns,
 * their equations and what they mean.
 *
 * The unknowns y (ny) of an index-2 engine: differential ones first (from 0
 * to off_alg), then the algebraic ones (multipliers, from off_alg to ny), of
 * which the nlam constraint loads λ are relaxed when Newton stalls. An
 * explicit integrator integrates the differential ones alone through rhs.
 * The simulation facade (sim/) reaches every engine through these ops only:
 * output frames, maximal state, statistics, destroy. */
#ifndef KANESIM_ENGINE_H
#define KANESIM_ENGINE_H

#include <stddef.h>
#include <stdint.h>

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include "kanesim/model.h"
#include "kanesim/sim.h"
#include "linalg/sparse.h"
#include "model/output_frame.h"

typedef struct {
  const char *name;      /* "maximal", "planar", "joint": which engine this is */
  const char *mode_note; /* appended to the time in failure lines, e.g. " (planar mode)"; "" for none */
  /* initial coordinates and speeds of the model into y (zeroed, ny) */
  void (*initial)(void *e, double *y);
  /* consistent multipliers and ẏ for the coordinates and speeds in y at time t; 0 or KS_ERR_SINGULAR */
  int (*consistent)(void *e, double t, double *y, double *yp);
  /* the residual F (ny) at (t, y, ẏ); 0, or > 0 when not finite (IDA retries smaller) */
  int (*residual)(void *e, double t, const double *y, const double *yp, double *F);
  /* the fixed Newton-matrix pattern (the driver moves its index arrays into IDA's
   * matrix); NULL: the engine's linear solver needs no matrix */
  ks_csc *(*pattern)(void *e);
  /* Newton-matrix values ∂F/∂y + cj ∂F/∂ẏ into val, in the pattern's order (r: F at y) */
  void (*newton)(void *e, double t, double cj, const double *y, const double *yp, const double *r,
                 double *val);
  /* the linear solver of the Newton iteration (ida: IDA's memory); NULL on failure */
  SUNLinearSolver (*linsol)(void *e, SUNContext ctx, void *ida);
  /* absolute tolerances of the algebraic unknowns (a: ny - off_alg values) at y,
   * the loads' at rtol x lam_relax x the force scale */
  void (*alg_tolerances)(void *e, const double *y, double rtol, double lam_relax, double *a);
  /* IDA's error weights w (ny) at y for step h over the driver's absolute
   * tolerances atol (ny); NULL: the driver's (error_weights.h) */
  void (*weights)(void *e, const double *y, const double *atol, double h, double *w);
  /* the attainable-accuracy floor (ny, zero where none) at y, k = steps x eps times
   * each unknown's scale; NULL: no floor */
  void (*floor)(void *e, const double *y, double k, double *f);
  /* a stall (IDA's flag) the engine answers itself: 1 when it changed its own
   * settings and IDA should restart from its last state, 0 for the driver's
   * policy; NULL: always the driver's */
  int (*stall)(void *e, int flag);
  /* every restart of IDA (after a switch or a stall): drop what the engine keeps of the old one; NULL: none */
  void (*restart)(void *e);
  /* project the coordinates and speeds of y onto the enforced constraints; 0 or
   * nonzero when it cannot; NULL: restarts do not project */
  int (*project)(void *e, double *y);
  /* the loop blocks' rank monitor after a step at y: rows switched (> 0: restart) */
  int (*rank_update)(void *e, const double *y);
  /* after an accepted step at y: constraint violations into st (maxima), other tracking; NULL: none */
  void (*after_step)(void *e, const double *y, ks_sim_stats *st);
  /* the body or joint of unknown i, as text */
  void (*describe)(const void *e, int64_t i, char *buf, size_t n);
  /* the engine's own statistics into st (after the driver's counters) */
  void (*stats)(const void *e, ks_sim_stats *st);
  /* explicit integrators: the derivative ydot (off_alg) of the differential
   * unknowns at (t, y); 0, > 0 recoverable (not finite), < 0 failed; NULL: the
   * engine is a DAE only */
  int (*rhs)(void *e, double t, const double *y, double *ydot);
  /* the output quantities at the state y (time t) into f (output_frame.h); 0
   * or an error in err (a singular system there) */
  int (*frame)(void *e, double t, const double *y, ks_output_frame *f, ks_error *err);
  /* the state y in maximal coordinates, *q (nq) and *v (nv) as ks_model lays
   * them out; valid until the engine's next call */
  void (*maximal_state)(void *e, const double *y, const double **q, const double **v);
  /* free the engine's data (after its integrator) */
  void (*destroy)(void *e);
} ks_engine_ops;

/* An engine: its ops, its data and its unknowns' layout. */
typedef struct {
  const ks_engine_ops *ops;
  void *data;
  const ks_model *m;
  int64_t ny, off_alg; /* unknowns; the first algebraic one */
  int64_t nlam;        /* constraint loads among the algebraic unknowns (their tolerance relaxes) */
  int monitored;       /* 1: rank_update runs after every step (the model has loop blocks to watch) */
  int newton_test;     /* 1: Newton converges by our test (newton_convergence.h), 0: by IDA's own */
  int restart_last_step; /* 1: a restart starts at the last step size (IDA's own first step would be ~1e-16) */
} ks_engine;

#endif
