/* The IDA driver of the GGL engines (engine.h): one integrator loop for every
 * engine that gives a residual and a Newton matrix in a fixed pattern (the
 * 3-D maximal and the planar engines). It owns IDA and its vectors, the
 * tolerances (λ at rtol x the force scale, μ at 1e6 x the length scale), the
 * multipliers' relaxation and the attainable-accuracy floor when Newton
 * stalls, restarts after rank switches, the step floor, counters across
 * restarts, and the failure lines (time, IDA's flag and message, the unknown
 * most involved, KLU's out-of-memory diagnosis). */
#ifndef KANESIM_IDA_DRIVER_H
#define KANESIM_IDA_DRIVER_H

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include "integrate/engine.h"
#include "kanesim/sim.h"
#include "integrate/newton_convergence.h"
#include "base/tuning.h"

typedef struct ks_ida_driver {
  ks_engine eng;
  ks_sim_options opt;
  ks_tuning tune;        /* experiment knobs (tuning.h), read at create */
  SUNContext ctx;
  void *ida;
  N_Vector yy, yp, yout, work; /* IDA's state, its derivative, the state at the output time, scratch */
  SUNMatrix J;
  int64_t nnz;           /* entries of the Newton-matrix pattern */
  SUNLinearSolver LS;
  ks_newton_convergence newton; /* IDA's Newton iteration with our convergence test */
  double t;              /* time of the state in yout */
  double t_ida;          /* IDA's internal time */
  double *atol;          /* (ny) absolute tolerances of the error weights */
  double h_lam;          /* steps below it scale the multipliers' weights by h / h_lam (error_weights.h) */
  double lam_relax;      /* factor on the multipliers' atol, raised when Newton stalls */
  double floor_k;        /* attainable-accuracy floor in eps x scale (0: none; raised after lam_relax) */
  N_Vector floor;        /* (ny) the floor added to every 1 / weight, or NULL */
  int rank_pending;      /* the last step passed the output time: its rank check waits for the next step */
  long base[7];          /* IDA counters accumulated before the last IDAReInit */
  ks_sim_stats st;       /* relaxations, violations, wall time */
  char ida_msg[KS_ERROR_TEXT]; /* IDA's last error message */
} ks_ida_driver;

/* Create the driver of engine eng (copied) at the model's consistent initial
 * state (t = 0). Returns 0 or an error (set in err). */
int ks_ida_driver_create(const ks_engine *eng, const ks_sim_options *o, ks_ida_driver **out, ks_error *err);

/* Integrate to tout (> current time) and put the state there (yout). */
int ks_ida_driver_advance(ks_ida_driver *d, double tout, ks_error *err);

/* Statistics so far: IDA's counters across restarts, the driver's and the engine's. */
void ks_ida_driver_stats(const ks_ida_driver *d, ks_sim_stats *st);

/* Median wall seconds of reps (1..64) residual and Newton-matrix evaluations
 * at IDA's current state, into the driver's work vector and matrix (-1 for an
 * engine without a Newton matrix). */
void ks_ida_driver_time_evaluations(ks_ida_driver *d, int reps, double *residual_s, double *newton_s);

/* Free and set to NULL. */
void ks_ida_driver_free(ks_ida_driver **d);

#endif
