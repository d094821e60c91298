/* Where output rows go: one interface (open, header, row, close) for every
 * output format, shared by the CLI and the C API. A CSV sink writes each line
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
