/* The sink interface (kanesim/sink.h): the calls every format shares. */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include "sim/sink_internal.h"

#include <stdlib.h>
#include <string.h>

/* A new sink. */
int ks_sink_new(const ks_sink_ops *ops, const char *name, int ncol, ks_sink **out, ks_error *err) {
  ks_sink *k = calloc(1, sizeof *k);
  if (k) k->name = strdup(name);
  if (!k || !k->name) {
    free(k);
    *out = NULL;
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
  k->ops = ops;
  k->ncol = ncol;
  *out = k;
  return 0;
}

/* Free the sink itself. */
void ks_sink_delete(ks_sink *k) {
  if (!k) return;
  free(k->name);
  free(k);
}

/* 1 when path ends in .h5 or .hdf5. */
static int hdf5_name(const char *path) {
  size_t n = strlen(path);
  return (n > 3 && !strcmp(path + n - 3, ".h5")) || (n > 5 && !strcmp(path + n - 5, ".hdf5"));
}

/* A sink by the file name. */
int ks_sink_open(const char *path, int ncol, const ks_sink_info *info, ks_sink **out, ks_error *err) {
  return hdf5_name(path) ? ks_sink_open_hdf5(path, ncol, info, out, err) : ks_sink_open_csv(path, ncol, out, err);
}

/* The column names. */
int ks_sink_header(ks_sink *k, const ks_sim *s, ks_error *err) { return k->ops->header(k, s, err); }

/* One row. */
int ks_sink_row(ks_sink *k, const double *row, ks_error *err) {
  int rc = k->ops->row(k, row, err);
  if (!rc) k->rows++;
  return rc;
}

/* Rows written. */
long ks_sink_rows(const ks_sink *k) { return k->rows; }

/* Name. */
const char *ks_sink_name(const ks_sink *k) { return k->name; }

/* Close and free. */
int ks_sink_close(ks_sink **pk, ks_error *err) {
  if (!pk || !*pk) return 0;
  ks_sink *k = *pk;
  int rc = k->ops->close(k, err);
  ks_sink_delete(k);
  *pk = NULL;
  return rc;
}
