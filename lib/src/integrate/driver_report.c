/* Reports shared by the integrator drivers (driver_report.h). */
#include "integrate/driver_report.h"

#include <math.h>
#include <time.h>

/* Monotonic wall clock in seconds. */
double ks_driver_wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* The largest weighted local error. */
int64_t ks_driver_most_weighted(const double *le, const double *w, int64_t n) {
  int64_t best = -1;
  double worst = 0;
  for (int64_t i = 0; i < n; i++) {
    double v = fabs(le[i] * w[i]);
    if (isfinite(v) && v > worst) { worst = v; best = i; }
  }
  return best;
}

/* The failure line. */
int ks_driver_failure(const ks_engine *e, double t, const char *flag, const char *msg, int64_t i, ks_error *err) {
  char who[256] = "";
  if (i >= 0) e->ops->describe(e->data, i, who, sizeof who);
  return ks_error_set(err, KS_ERR_SOLVER, "%s: integration failed at t = %.9g%s: %s (%s)%s%s", e->m->scene->source, t,
                      e->ops->mode_note, flag ? flag : "?", msg, who[0] ? "; most involved: " : "", who);
}

/* max_steps reached. */
int ks_driver_max_steps(const ks_engine *e, double t, long max_steps, ks_error *err) {
  return ks_error_set(err, KS_ERR_SOLVER, "%s: integration stopped at t = %.9g: max_steps (%ld) reached",
                      e->m->scene->source, t, max_steps);
}

/* Cancelled. */
int ks_driver_interrupted(double t, ks_error *err) {
  return ks_error_set(err, KS_ERR_SOLVER, "interrupted at t = %.9g", t);
}

/* Singular acceleration system. */
int ks_driver_singular(const ks_engine *e, double t, ks_error *err) {
  return ks_error_set(err, KS_ERR_SINGULAR, "%s: singular acceleration system at t = %.9g%s (dependent constraints left?)",
                      e->m->scene->source, t, e->ops->mode_note);
}
