/* The 3-D maximal engine: every body in maximal coordinates (mass-centre
 * position and quaternion; v in world axes, ω in body axes), Kane's equations
 * with undetermined multipliers for every joint row as the GGL index-2 DAE,
 * its analytic (or coloured finite-difference) Newton matrix for KLU, and the
 * loop blocks' rank monitor; integrated by the IDA driver (ida_driver.h)
 * through the engine interface (engine.h). */
#ifndef KANESIM_MAXIMAL_ENGINE_H
#define KANESIM_MAXIMAL_ENGINE_H

#include "integrate/ida_driver.h"
#include "kanesim/sim.h"
#include "model/maximal.h"
#include "engine/maximal/newton_matrix.h"
#include "solver/ordering.h"
#include "engine/maximal/rank_monitor.h"

typedef struct {
  const ks_model *m;
  ks_sim_options opt;
  ks_maximal *eng;            /* the model's maximal equations (owned by the caller) */
  ks_newton_matrix nm;        /* Newton-matrix pattern, colouring, values */
  ks_rank_monitor rm;         /* loop blocks' rank re-decisions after every step */
  ks_matrix_order order;      /* the Newton matrix's order for KLU (outlives the first setup) */
  ks_ordering_choice choice;
  double *qprev;              /* (njoint x 7) last joint coordinates, followed at every step (caller's) */
  ks_tuning tune;         /* experiment knobs (tuning.h), read at create */
  ks_ida_driver *drv;         /* the integrator */
} ks_maximal_engine;

/* Create the engine of model m over eng (initialised by the caller, kept) and
 * its integrator at the consistent initial state; qprev (njoint x 7) is the
 * caller's record of continuous joint angles, followed at every step. */
int ks_maximal_engine_create(const ks_model *m, ks_maximal *eng, const ks_sim_options *o, double *qprev,
                             ks_maximal_engine **out, ks_error *err);

/* The split solver (two threads, parallel.h) of the 3-D Newton matrix of e
 * with pattern A; NULL when there is no plan or memory runs out. */
SUNLinearSolver ks_maximal_split_solver(SUNContext ctx, const ks_maximal *e, const ks_csc *A, int threads);

/* Free and set to NULL (eng is the caller's). */
void ks_maximal_engine_free(ks_maximal_engine **me);

#endif
