/* The summary table of a sweep as an HDF5 file. */
#ifndef KANESIM_APPS_SWEEP_H5_H
#define KANESIM_APPS_SWEEP_H5_H

#include <jansson.h>
#include <stddef.h>

/* Write table (a list of rows, each a list of strings, the header first) to
 * path as HDF5, laid out as `kanesim run -o FILE.h5` writes its rows: the
 * columns whose every value is a number (or empty: NaN) in dataset /data
 * (rows x columns, float64) with attribute `columns` (their names joined by
 * commas), the others in /text (rows x columns, strings) with its
 * `columns`; file attribute `spec` (the spec's path). HDF5 is opened by
 * dlopen through the library's loader (base/hdf5_load.h), as its sink is.
 * Returns 0, or -1 with the one-line reason in msg ("PATH: ..."). */
int sw_h5_write_table(const char *path, json_t *table, const char *spec, char *msg, size_t msgsize);

#endif
