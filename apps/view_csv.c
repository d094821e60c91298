/* The CSV run reader of the viewer: the header, then rows of ncol finite
 * numbers. A last line without its newline that does not parse (a run
 * killed while writing it) is dropped with a warning. */
#define _POSIX_C_SOURCE 200809L /* getline */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_opts.h"
#include "commands.h"
#include "view_run.h"

/* Parse one row of line into row[0..ncol-1]: 0; -1 with *col the bad value's column (ncol: too many
 * values); -2 with *col the number of values when there are too few. */
static int parse_row(const char *line, int ncol, double *row, int *col) {
  const char *p = line;
  for (int i = 0; i < ncol; i++) {
    char *end = NULL;
    errno = 0;
    row[i] = strtod(p, &end);
    if (end == p || errno == ERANGE || !isfinite(row[i]) || (*end != ',' && *end != '\n' && *end != '\r' && *end)) {
      *col = i;
      return -1;
    }
    p = end;
    if (i + 1 < ncol) {
      if (*p != ',') {
        *col = i + 1;
        return *p == '\r' || *p == '\n' || !*p ? -2 : -1;
      }
      p++;
    }
  }
  while (*p == '\r' || *p == '\n') p++;
  if (*p) {
    *col = ncol;
    return -1;
  }
  return 0;
}

/* Read a CSV run (view_run.h). */
int ks_view_run_read_csv(const char *path, ks_view_run *run) {
  FILE *f = fopen(path, "r");
  if (!f) return ks_cli_error("%s: cannot open the run: %s", path, strerror(errno));
  char *line = NULL;
  size_t cap = 0;
  ssize_t len = getline(&line, &cap, f);
  int rc = 0;
  if (len <= 0) {
    rc = ferror(f) ? ks_cli_error("%s: read failed: %s", path, strerror(errno ? errno : EIO))
                   : ks_cli_error("%s: empty file: not a kanesim run (CSV or HDF5)", path);
  } else {
    if (line[len - 1] == '\n') line[--len] = '\0';
    rc = ks_view_run_set_names(run, line);
  }
  long rowcap = 0, lineno = 1;
  while (!rc && (len = getline(&line, &cap, f)) > 0) {
    lineno++;
    if (run->nrow == rowcap) {
      long n = rowcap ? rowcap * 2 : 256;
      double *r = (size_t)n < ((size_t)-1) / 8 / (size_t)run->ncol
                      ? realloc(run->rows, (size_t)n * (size_t)run->ncol * sizeof *r)
                      : NULL;
      if (!r) {
        rc = ks_cli_error("%s:%ld: out of memory for %ld rows of %d columns", path, lineno, n, run->ncol);
        break;
      }
      run->rows = r, rowcap = n;
    }
    int col = 0, bad = parse_row(line, run->ncol, run->rows + (size_t)run->nrow * (size_t)run->ncol, &col);
    if (!bad) {
      run->nrow++;
      continue;
    }
    int cut = line[len - 1] != '\n' && getc(f) == EOF; /* the last line, without its newline */
    if (cut) {
      ks_cli_warning("%s:%ld: the last line is cut (a row of a run that was killed), ignored", path, lineno);
      break;
    }
    rc = bad == -2        ? ks_cli_error("%s:%ld: %d values, the header has %d columns", path, lineno, col, run->ncol)
         : col < run->ncol ? ks_cli_error("%s:%ld: column %d (%s): not a finite number", path, lineno, col + 1,
                                        run->names[col])
                         : ks_cli_error("%s:%ld: more than the header's %d values", path, lineno, run->ncol);
  }
  if (!rc && ferror(f)) rc = ks_cli_error("%s: read failed: %s", path, strerror(errno ? errno : EIO));
  if (!rc && run->nrow == 0) rc = ks_cli_error("%s: no rows below the header", path);
  free(line);
  fclose(f);
  return rc;
}
