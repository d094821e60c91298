/* Where output rows go: one interface (open, header, row, close) for every
 * output format (CSV, HDF5), shared by the CLI and the C API. A CSV sink writes each line
 * (the header, then each row) in one write(2) as soon as it is given, so the
 * file always holds whole lines; after a failed write a regular file is cut
 * back to its last whole line, and the failure is an error. */
#ifndef KANESIM_SINK_H
#define KANESIM_SINK_H

#include "kanesim/export.h"
#include "kanesim/sim.h"
#include "kanesim/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_sink ks_sink;

/* A CSV sink on path ("-": standard output) for rows of ncol values. Returns
 * 0, or KS_ERR_IO ("cannot open 'PATH' for writing: REASON") / KS_ERR_MEMORY. */
KANESIM_API int ks_sink_open_csv(const char *path, int ncol, ks_sink **out, ks_error *err);

/* What an HDF5 file records about its run (file attributes; NULL: empty). */
typedef struct {
  const char *scene;   /* the scene's source (a path, or how it was made) */
  const char *options; /* the run's options as the command line gave them */
} ks_sink_info;

/* An HDF5 sink on path for rows of ncol values: dataset /data (rows x ncol
 * float64, chunked by rows, shuffle + deflate level 1), its attribute
 * `columns` (the CSV header line), file attributes `scene`, `options` and
 * `version` (info may be NULL). Rows are appended as they come and the file
 * is flushed to disk at least every KS_SINK_HDF5_FLUSH_S seconds of wall time
 * and at close, so a run stopped by SIGINT / SIGTERM (which close the sink)
 * leaves every row; after SIGKILL the rows up to the last flush are on disk
 * (the file is in HDF5 1.8 format: no open-for-write flag stays behind).
 * Returns 0, or KS_ERR_IO ("cannot create 'PATH': ...") / KS_ERR_MEMORY. */
#define KS_SINK_HDF5_FLUSH_S 1.0
KANESIM_API int ks_sink_open_hdf5(const char *path, int ncol, const ks_sink_info *info, ks_sink **out,
                                  ks_error *err);

/* A sink by the name: HDF5 for a path ending in .h5 or .hdf5, CSV otherwise
 * ("-": standard output). */
KANESIM_API int ks_sink_open(const char *path, int ncol, const ks_sink_info *info, ks_sink **out, ks_error *err);

/* Write the column names of s (ks_sim_column_name). Returns 0 or KS_ERR_IO
 * ("NAME: write failed: REASON"). */
KANESIM_API int ks_sink_header(ks_sink *k, const ks_sim *s, ks_error *err);

/* Write one row of the sink's ncol values with full precision (%.17g).
 * Returns 0 or KS_ERR_IO ("NAME: write failed: REASON"). */
KANESIM_API int ks_sink_row(ks_sink *k, const double *row, ks_error *err);

/* Rows written so far. */
KANESIM_API long ks_sink_rows(const ks_sink *k);

/* The sink's name in messages: the path, or "stdout". */
KANESIM_API const char *ks_sink_name(const ks_sink *k);

/* Close (a failure to close is KS_ERR_IO), free and set *k to NULL. */
KANESIM_API int ks_sink_close(ks_sink **k, ks_error *err);

#ifdef __cplusplus
}
#endif

#endif
