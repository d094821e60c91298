/* What every integrator driver of an engine (engine.h) reports the same way,
 * written once for the IDA driver and the ARKODE driver: the wall clock of
 * their counters, the unknown most involved in a failure, and the error lines
 * (a failed step naming the time, the integrator's flag and message and that
 * unknown; max_steps; an interruption; a singular acceleration system). */
#ifndef KANESIM_DRIVER_REPORT_H
#define KANESIM_DRIVER_REPORT_H

#include <stdint.h>

#include "integrate/engine.h"

/* Monotonic wall clock in seconds. */
double ks_driver_wall_now(void);

/* The unknown i < n with the largest finite |le[i] w[i]| (a local-error
 * estimate times its error weight), -1 if none is above zero. */
int64_t ks_driver_most_weighted(const double *le, const double *w, int64_t n);

/* The failure line of a step at time t: "SOURCE: integration failed at t = T
 * (mode): FLAG (MESSAGE); most involved: WHO" with WHO the engine's describe of
 * unknown i (i < 0: none); KS_ERR_SOLVER. */
int ks_driver_failure(const ks_engine *e, double t, const char *flag, const char *msg, int64_t i, ks_error *err);

/* max_steps reached at time t; KS_ERR_SOLVER. */
int ks_driver_max_steps(const ks_engine *e, double t, long max_steps, ks_error *err);

/* Cancelled (ks_sim_options.cancel) at time t; KS_ERR_SOLVER. */
int ks_driver_interrupted(double t, ks_error *err);

/* The singular-acceleration-system error at time t; KS_ERR_SINGULAR. */
int ks_driver_singular(const ks_engine *e, double t, ks_error *err);

#endif
