/* `kanesim sweep SPEC --collect`: one summary table of a sweep's cases. */
#ifndef KANESIM_APPS_SWEEP_COLLECT_H
#define KANESIM_APPS_SWEEP_COLLECT_H

#include "sweep_spec.h"

/* Write the table of every case to output (NULL: DIR/summary.csv; "-":
 * stdout; FILE.h5 / FILE.hdf5: HDF5, sweep_h5.h): CSV, one row per case in
 * case order, columns case, status (ok,
 * failed, missing), error, the varied keys, elapsed_s, max_rss_mb, step_s
 * (stat.wall_s / stat.steps), warnings, every stat.NAME, then the outputs.
 * Returns 0 when every case ran, 1 after one error line (a failed or missing
 * case, with the table written; or the table could not be). */
int sw_collect(const sw_spec *sp, const char *output);

#endif
