/* The 3-D maximal engine: every body in maximal coordinates (mass-centre
 * position and quaternion; v in world axes, ω in body axes), Kane's equations
 * with undetermined multipliers for every joint row as the GGL index-2 DAE,
 * its analytic (or coloured finite-difference) Newton matrix for KLU, and the
 * loop blocks' rank monitor, behind the engine interface (engine.h); its
 * output frames from the 3-D acceleration-level system (maximal_output.h). */
#ifndef KANESIM_MAXIMAL_ENGINE_H
#define KANESIM_MAXIMAL_ENGINE_H

#include "integrate/engine.h"
#include "kanesim/sim.h"
#include "model/maximal.h"
#include "model/maximal_output.h"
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
  ks_maximal_output out;      /* output frames; its qprev (continuous joint angles) is followed at every step */
  ks_tuning tune;             /* experiment knobs (tuning.h), read at create */
} ks_maximal_engine;

/* Create the engine of model m over eng (initialised by the caller, kept) as
 * *out (ops and data, engine.h; its integrator is the caller's, created
 * after it and freed before it). Returns 0 or an error (in err). */
int ks_maximal_engine_create(const ks_model *m, ks_maximal *eng, const ks_sim_options *o, ks_engine *out,
                             ks_error *err);

/* The split solver (two threads, parallel.h) of the 3-D Newton matrix of e
 * with pattern A; NULL when there is no plan or memory runs out. */
SUNLinearSolver ks_maximal_split_solver(SUNContext ctx, const ks_maximal *e, const ks_csc *A, int threads);


#endif
