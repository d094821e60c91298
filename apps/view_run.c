/* Reading a run file for the viewer: the format by the file's first bytes,
 * the column names, the lookup of a column by name. */
#include "view_run.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"

/* HDF5's file signature (the superblock at offset 0 of a file kanesim writes). */
static const unsigned char hdf5_signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};

/* Read path (HDF5 by its signature, CSV otherwise) into *run. */
int ks_view_run_read(const char *path, ks_view_run *run) {
  memset(run, 0, sizeof *run);
  run->path = path;
  FILE *f = fopen(path, "rb");
  if (!f) return ks_cli_error("%s: cannot open the run: %s", path, strerror(errno));
  unsigned char head[8] = {0};
  size_t got = fread(head, 1, sizeof head, f);
  int bad = ferror(f);
  fclose(f);
  if (bad) return ks_cli_error("%s: read failed: %s", path, strerror(errno ? errno : EIO));
  int rc = got == sizeof head && !memcmp(head, hdf5_signature, sizeof head) ? ks_view_run_read_hdf5(path, run)
                                                                            : ks_view_run_read_csv(path, run);
  for (long i = 1; !rc && i < run->nrow; i++)
    if (run->rows[i * run->ncol] < run->rows[(i - 1) * run->ncol])
      rc = ks_cli_error("%s: row %ld: t = %.17g comes after t = %.17g: not the rows of one run", path, i + 1,
                        run->rows[i * run->ncol], run->rows[(i - 1) * run->ncol]);
  if (rc) ks_view_run_free(run);
  return rc;
}

static const ks_view_run *sort_run; /* the run whose names compare_names sorts (qsort has no context) */

/* qsort comparison of two column indices by their names. */
static int compare_names(const void *a, const void *b) {
  int i = *(const int *)a, j = *(const int *)b;
  int c = strcmp(sort_run->names[i], sort_run->names[j]);
  return c ? c : (i > j) - (i < j);
}

/* Split the header line into the column names (view_run.h). */
int ks_view_run_set_names(ks_view_run *run, const char *header) {
  int n = 1;
  for (const char *p = header; *p; p++) n += *p == ',';
  run->names = calloc((size_t)n, sizeof *run->names);
  run->order = malloc((size_t)n * sizeof *run->order);
  if (!run->names || !run->order) return ks_cli_error("%s: out of memory for %d columns", run->path, n);
  run->ncol = n;
  const char *p = header;
  for (int i = 0; i < n; i++) {
    size_t len = strcspn(p, ",");
    while (len && (p[len - 1] == '\r' || p[len - 1] == ' ')) len--;
    run->names[i] = malloc(len + 1);
    if (!run->names[i]) return ks_cli_error("%s: out of memory for the column names", run->path);
    memcpy(run->names[i], p, len);
    run->names[i][len] = '\0';
    if (!len) return ks_cli_error("%s: column %d of the header has no name", run->path, i + 1);
    run->order[i] = i;
    p += strcspn(p, ",");
    if (*p) p++;
  }
  if (strcmp(run->names[0], "t"))
    return ks_cli_error("%s: the first column is '%s', not 't': not a kanesim run", run->path, run->names[0]);
  sort_run = run;
  qsort(run->order, (size_t)n, sizeof *run->order, compare_names);
  for (int i = 1; i < n; i++)
    if (!strcmp(run->names[run->order[i]], run->names[run->order[i - 1]]))
      return ks_cli_error("%s: column '%s' appears twice in the header", run->path, run->names[run->order[i]]);
  return 0;
}

/* Index of the column called name, -1 if none (binary search of order). */
int ks_view_run_column(const ks_view_run *run, const char *name) {
  int lo = 0, hi = run->ncol - 1;
  while (lo <= hi) {
    int mid = lo + (hi - lo) / 2, c = strcmp(run->names[run->order[mid]], name);
    if (!c) return run->order[mid];
    if (c < 0) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

/* Free what the readers allocated. */
void ks_view_run_free(ks_view_run *run) {
  if (run->names)
    for (int i = 0; i < run->ncol; i++) free(run->names[i]);
  free(run->names);
  free(run->order);
  free(run->rows);
  run->names = NULL, run->order = NULL, run->rows = NULL;
  run->ncol = 0, run->nrow = 0;
}
