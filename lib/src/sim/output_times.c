/* The output times of a run: rows every dt from 0, then t_end (sim.h). */
#include <limits.h>
#include <math.h>

#include "kanesim/sim.h"

/* Rows k dt while below t_end, then t_end; a k dt within 1e-12 of t_end
 * (relative) is t_end itself, within 1e-3 dt beyond 10^9 rows (else the
 * margin would add rows after t_end); counted in double. */
int ks_output_count(double t_end, double dt, long *nrows, ks_error *err) {
  if (!(dt > 0) || !(t_end >= 0) || !isfinite(t_end))
    return ks_error_set(err, KS_ERR_ARGUMENT, "output times: t_end %g and dt_out %g must be >= 0 and > 0", t_end, dt);
  double r = t_end / dt;
  double n = r < 1e9 ? floor(r * (1 + 1e-12)) : floor(r + 1e-3);
  const double max_rows = fmin(0x1p53, (double)(LONG_MAX / 2));
  if (!(n < max_rows))
    return ks_error_set(err, KS_ERR_ARGUMENT, "t_end %g / dt_out %g gives %.3g output rows, more than %.0f", t_end,
                        dt, n, max_rows);
  if (n * dt < t_end * (1 - 1e-12)) n++;
  *nrows = (long)n + 1;
  return 0;
}

/* Time of output row k of nrows. */
double ks_output_time(long k, long nrows, double t_end, double dt) { return k == nrows - 1 ? t_end : k * dt; }
