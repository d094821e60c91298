/* IDA's error weights on the maximal engines (3-D and planar), one rule for
 * both: 1 / (rtol |y| + atol), with the multipliers' (λ, μ: unknowns from
 * off_lam on) times min(1, h / h_lam) for the step h about to be tried. Their
 * round-off in the Newton corrections grows as eps F / h (index 2), so at
 * small steps they are measured as impulses h λ (Hairer & Wanner's scaling of
 * index-2 variables) instead of stalling Newton. Before the first step (h = 0)
 * they hardly count: λ is then the consistent one. Measured: the flyball
 * governor at rtol 1e-11 failed at t = 0 (h0 = 1e-13, λ corrections 1e5 x their
 * tolerance) and runs with it; so do gen fourbars --n 40 at rtol 1e-11 from
 * t = 0 and Andrews' squeezer at rtol 1e-11 in planar mode; steps above h_lam
 * see the weights they had before. */
#ifndef KANESIM_ERROR_WEIGHTS_H
#define KANESIM_ERROR_WEIGHTS_H

#include <stdint.h>

#include "kanesim/sim.h"
#include "base/tuning.h"

/* h_lam: f (ks_tuning.h_lam, 1e-6 = 1e8 x the step floor) of the run, or of
 * the output time tout without an end time (f = 0: off). */
double ks_lam_step_scale(double f, const ks_sim_options *o, double tout);

/* IDA's smallest step at time t on the way to output time tout: 1e-14 of
 * max(|t|, min(|tout|, 1)). A step below it is a failure, not progress (a
 * crawl at h ~ 1e-19 looked like a hang), but it follows the time reached: a
 * floor of 1e-14 of the end time stopped the double pendulum run to t = 1e9 at
 * t = 53.94 with h = 1e-5 (issue 13, defect 4). */
double ks_min_step(double t, double tout);

/* λ's absolute tolerance per unit of force scale: rtol (t->atol_lam where
 * set) x lam_relax, the relaxation after Newton stalls. */
double ks_lam_atol_factor(const ks_tuning *t, double rtol, double lam_relax);
/* μ's (the GGL position multipliers') absolute tolerance per unit of length
 * scale: t->atol_mu (1e6). */
double ks_mu_atol_factor(const ks_tuning *t);

/* The weights w (n) of state y (n) for step h (0 before the first). */
void ks_error_weights(const double *y, double *w, int64_t n, int64_t off_lam, double rtol, const double *atol,
                      double h, double h_lam);

/* The attainable-accuracy floor's steps, in units of eps x an unknown's scale:
 * 1e3, 1e4, ... up to KS_FLOOR_K_MAX (2.2e-10 relative). */
#define KS_FLOOR_K_MAX 1e6

/* The next step after k (0: none yet), or 0 when k is the last. */
double ks_floor_next(double k);

/* The attainable-accuracy floor: w[i] = 1 / (1 / w[i] + floor[i]) for i < n. */
void ks_error_weights_floor(double *w, const double *floor, int64_t n);

#endif
