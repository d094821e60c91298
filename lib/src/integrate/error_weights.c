/* IDA's error weights on the maximal engines (error_weights.h). */
#include "integrate/error_weights.h"

#include <math.h>
#include <stdlib.h>

/* The step below which the multipliers' weights scale with h. */
double ks_lam_step_scale(double f, const ks_sim_options *o, double tout) {
  return f * (o->t_stop > 0 ? o->t_stop : fabs(tout));
}

/* λ's factor. */
double ks_lam_atol_factor(const ks_tuning *t, double rtol, double lam_relax) {
  return (isnan(t->atol_lam) ? rtol : t->atol_lam) * lam_relax;
}

/* μ's factor. */
double ks_mu_atol_factor(const ks_tuning *t) { return t->atol_mu; }

/* The smallest step. */
double ks_min_step(double t, double tout) {
  return 1e-14 * fmax(fabs(t), fmin(fabs(tout), 1.0));
}

/* The weights. */
void ks_error_weights(const double *y, double *w, int64_t n, int64_t off_lam, double rtol, const double *atol,
                      double h, double h_lam) {
  double scale = h_lam > 0 ? fmin(1.0, fmax(fabs(h), 1e-300) / h_lam) : 1.0;
  for (int64_t i = 0; i < off_lam; i++) w[i] = 1.0 / (rtol * fabs(y[i]) + atol[i]);
  for (int64_t i = off_lam; i < n; i++) w[i] = scale / (rtol * fabs(y[i]) + atol[i]);
}

/* The floor's next step. */
double ks_floor_next(double k) {
  if (k >= KS_FLOOR_K_MAX) return 0;
  return k > 0 ? 10 * k : 1e3;
}

/* The attainable-accuracy floor. */
void ks_error_weights_floor(double *w, const double *floor, int64_t n) {
  for (int64_t i = 0; i < n; i++) w[i] = 1.0 / (1.0 / w[i] + floor[i]);
}
