/* The explicit driver of an engine that gives a right-hand side (engine.h
 * rhs; the joint-coordinate engine): SUNDIALS ARKODE's ERKStep on the
 * differential unknowns alone (the first off_alg entries of the engine's y),
 * no Newton iteration, no matrix. It owns ERKStep and its vectors, the
 * tolerances (rtol and atol of ks_sim_options on every coordinate and speed,
 * as the IDA driver gives them), the Butcher table, the projection after each
 * accepted step (the engine's project op: constraint rows, quaternion norms),
 * output at output times by ERKStep's dense output (projected too), max_steps,
 * counters (steps, right-hand sides as res_evals, error-test failures, wall
 * time) and the failure lines in the IDA driver's format (driver_report.h). */
#ifndef KANESIM_ERK_DRIVER_H
#define KANESIM_ERK_DRIVER_H

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "integrate/engine.h"
#include "kanesim/sim.h"

/* The Butcher table of a run at relative tolerance rtol when none is given
 * (ARKODE_DORMAND_PRINCE_7_4_5 at every rtol: the work-precision measurement
 * in erk_driver.c). */
int ks_erk_default_table(double rtol);

/* The id of Merson's 4(5) table (not one of ARKODE's). */
#define KS_ERK_MERSON (-2)

/* Largest step on the negative real axis where the table's stability function
 * stays <= 1 in modulus (|R(-x)| <= 1 for x in [0, the value]), from its
 * coefficients: DP5 3.306, Verner 6(5) 4.064, Fehlberg 8(7) 5.007. */
double ks_erk_real_stability(int table);

typedef struct ks_erk_driver {
  ks_engine eng;
  ks_sim_options opt;
  int table;            /* the ARKODE_ERKTableID in use */
  SUNContext ctx;
  void *ark;            /* ERKStep's memory */
  N_Vector y;           /* (off_alg) ERKStep's state */
  N_Vector ydky;        /* (off_alg) the dense output at an output time */
  N_Vector yout;        /* (ny) the engine's state at the output time (algebraic unknowns zero) */
  N_Vector work;        /* (off_alg) scratch (error weights, local errors) */
  double t;             /* time of the state in yout */
  double t_ark;         /* ERKStep's internal time */
  double h_stab;        /* > 0: the stability bound given to ERKStep (ERKStepSetStabilityFn) */
  ks_sim_stats st;      /* wall time; violations come from the engine */
  int project_failed;   /* the engine's projection failed in the last step */
  char msg[KS_ERROR_TEXT]; /* ARKODE's last error message */
} ks_erk_driver;

/* Create the driver of engine eng (copied; its ops must give rhs) at the
 * model's consistent initial state (t = 0); table -1: KS_ERK_TABLE of the
 * environment (tuning.h) when set, else ks_erk_default_table; KS_ERK_MERSON: Merson 4(5);
 * h_stab > 0: the explicit stability bound on the step. Returns 0 or an error. */
int ks_erk_driver_create(const ks_engine *eng, const ks_sim_options *o, int table, double h_stab, ks_erk_driver **out,
                         ks_error *err);

/* Integrate to tout (> current time) and put the state there (yout). */
int ks_erk_driver_advance(ks_erk_driver *d, double tout, ks_error *err);

/* Statistics so far: ERKStep's counters, the driver's and the engine's. */
void ks_erk_driver_stats(const ks_erk_driver *d, ks_sim_stats *st);

/* Free and set to NULL. */
void ks_erk_driver_free(ks_erk_driver **d);

#endif
