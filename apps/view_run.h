/* A run file read back for the viewer: the column names and the rows of a
 * CSV or HDF5 output of `kanesim run` (README: dataset /data, attribute
 * columns), whole, in memory. */
#ifndef KANESIM_APPS_VIEW_RUN_H
#define KANESIM_APPS_VIEW_RUN_H

typedef struct {
  const char *path; /* the file, for messages (not owned) */
  int ncol;         /* columns */
  char **names;     /* (ncol) column names */
  long nrow;        /* rows */
  double *rows;     /* (nrow x ncol) row-major */
  int *order;       /* (ncol) column indices sorted by name, for ks_view_run_column */
} ks_view_run;

/* Read path (HDF5 by its signature, CSV otherwise) into *run. Returns 0, or 1
 * after one error line naming the file (and the line of a bad CSV row). */
int ks_view_run_read(const char *path, ks_view_run *run);

/* The CSV reader behind ks_view_run_read. */
int ks_view_run_read_csv(const char *path, ks_view_run *run);

/* The HDF5 reader behind ks_view_run_read (HDF5 opened by dlopen). */
int ks_view_run_read_hdf5(const char *path, ks_view_run *run);

/* Split header (one line, comma-separated, no newline) into run->names and
 * run->ncol. Returns 0, or 1 after an error line naming run->path. */
int ks_view_run_set_names(ks_view_run *run, const char *header);

/* Index of the column called name, -1 if none. */
int ks_view_run_column(const ks_view_run *run, const char *name);

/* Free what ks_view_run_read allocated (the struct itself is the caller's). */
void ks_view_run_free(ks_view_run *run);

#endif
