/* The sink object behind kanesim/sink.h: one ops table per output format
 * (sink_csv.c, sink_hdf5.c), the generic calls in sink.c. */
#ifndef KANESIM_SINK_INTERNAL_H
#define KANESIM_SINK_INTERNAL_H

#include "kanesim/sink.h"

typedef struct {
  /* the column names of s; 0 or KS_ERR_IO / KS_ERR_MEMORY in err */
  int (*header)(ks_sink *k, const ks_sim *s, ks_error *err);
  /* one row of k->ncol values; 0 or KS_ERR_IO in err */
  int (*row)(ks_sink *k, const double *row, ks_error *err);
  /* flush and close the format's file and free its data (k->data); 0 or KS_ERR_IO in err */
  int (*close)(ks_sink *k, ks_error *err);
} ks_sink_ops;

struct ks_sink {
  const ks_sink_ops *ops;
  void *data;  /* the format's own state */
  char *name;  /* for messages: the file name, or "stdout" */
  int ncol;
  long rows;   /* rows written */
};

/* A sink of ops for ncol values a row named name (copied), data NULL. Returns
 * 0 or KS_ERR_MEMORY (in err). */
int ks_sink_new(const ks_sink_ops *ops, const char *name, int ncol, ks_sink **out, ks_error *err);

/* Free a sink whose format data is already gone. */
void ks_sink_delete(ks_sink *k);

#endif
