/* The summary table of a sweep as HDF5 (sweep_h5.h): HDF5 opened by dlopen on
 * first use through the library's loader (base/hdf5_load.h), so that a sweep
 * writing CSV never loads it. */
#include "sweep_h5.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/hdf5_load.h"

/* HDF5 loaded (base/hdf5_load.h), its table into *h; 0, or -1 with why not in msg. */
static int h5_load(const ks_hdf5_api **h, const char *path, char *msg, size_t n) {
  int st = ks_hdf5_load(h);
  const char *so = (*h)->soname;
  if (st == KS_HDF5_NO_LIBRARY)
    snprintf(msg, n, "%s: cannot load HDF5 (%s; Debian libhdf5-103-1): %s", path, so, (*h)->detail);
  else if (st == KS_HDF5_NO_SYMBOL)
    snprintf(msg, n, "%s: HDF5 (%s) has no symbol %s", path, so, (*h)->detail);
  else if (st)
    snprintf(msg, n, "%s: HDF5 (%s) did not start", path, so);
  return st ? -1 : 0;
}

/* 1 if every data value of column c is a number or empty. */
static int numeric_column(json_t *table, size_t c) {
  for (size_t r = 1; r < json_array_size(table); r++) {
    const char *s = json_string_value(json_array_get(json_array_get(table, r), c));
    if (!s || !*s) continue;
    char *end;
    strtod(s, &end);
    if (*end) return 0;
  }
  return 1;
}

/* Attribute name = text (a fixed-length string) on obj; 0 or -1. */
static int put_attr(const ks_hdf5_api *h, hid_t obj, const char *name, const char *text) {
  hid_t type = h->H5Tcopy(*h->c_s1_p), space = h->H5Screate(H5S_SCALAR), attr = -1;
  int ok = type >= 0 && space >= 0 && h->H5Tset_size(type, strlen(text) + 1) >= 0 &&
           (attr = h->H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT)) >= 0 &&
           h->H5Awrite(attr, type, text) >= 0;
  if (attr >= 0) h->H5Aclose(attr);
  if (space >= 0) h->H5Sclose(space);
  if (type >= 0) h->H5Tclose(type);
  return ok ? 0 : -1;
}

/* The names of the columns with numeric == want, joined by commas (malloc'd); *n their count. */
static char *column_names(json_t *table, const int *numeric, int want, size_t *n) {
  json_t *h = json_array_get(table, 0);
  size_t len = 1;
  for (size_t c = 0; c < json_array_size(h); c++) len += strlen(json_string_value(json_array_get(h, c))) + 1;
  char *s = calloc(len, 1);
  *n = 0;
  for (size_t c = 0; s && c < json_array_size(h); c++) {
    if (numeric[c] != want) continue;
    if ((*n)++) strcat(s, ",");
    strcat(s, json_string_value(json_array_get(h, c)));
  }
  return s;
}

/* One dataset name (rows x the columns with numeric == want) in file f; 0 or -1. */
static int put_dataset(const ks_hdf5_api *h, hid_t f, const char *name, json_t *table, const int *numeric, int want) {
  size_t nc = 0, nr = json_array_size(table) - 1, ncol = json_array_size(json_array_get(table, 0));
  char *names = column_names(table, numeric, want, &nc);
  if (!names) return -1;
  if (!nc) {
    free(names);
    return 0;
  }
  double *num = want ? calloc(nr * nc + 1, sizeof *num) : NULL;
  const char **txt = want ? NULL : calloc(nr * nc + 1, sizeof *txt);
  int ok = want ? num != NULL : txt != NULL;
  for (size_t r = 0; ok && r < nr; r++)
    for (size_t c = 0, k = 0; c < ncol; c++) {
      if (numeric[c] != want) continue;
      const char *s = json_string_value(json_array_get(json_array_get(table, r + 1), c));
      if (want) num[r * nc + k++] = s && *s ? strtod(s, NULL) : NAN;
      else txt[r * nc + k++] = s ? s : "";
    }
  hsize_t dims[2] = {nr, nc};
  hid_t type = -1, space = -1, set = -1;
  if (ok && !want) {
    type = h->H5Tcopy(*h->c_s1_p);
    ok = type >= 0 && h->H5Tset_size(type, H5T_VARIABLE) >= 0;
  }
  hid_t t = want ? *h->f64le_p : type;
  ok = ok && (space = h->H5Screate_simple(2, dims, NULL)) >= 0 &&
       (set = h->H5Dcreate2(f, name, t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) >= 0 &&
       (nr == 0 || h->H5Dwrite(set, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, want ? (const void *)num : (const void *)txt) >= 0) &&
       put_attr(h, set, "columns", names) == 0;
  if (set >= 0) h->H5Dclose(set);
  if (space >= 0) h->H5Sclose(space);
  if (type >= 0) h->H5Tclose(type);
  free(num);
  free(txt);
  free(names);
  return ok ? 0 : -1;
}

/* Write the table as HDF5 (sweep_h5.h). */
int sw_h5_write_table(const char *path, json_t *table, const char *spec, char *msg, size_t msgsize) {
  const ks_hdf5_api *h;
  if (h5_load(&h, path, msg, msgsize)) return -1;
  size_t ncol = json_array_size(json_array_get(table, 0));
  int *numeric = calloc(ncol + 1, sizeof *numeric);
  if (!numeric) {
    snprintf(msg, msgsize, "%s: out of memory", path);
    return -1;
  }
  for (size_t c = 0; c < ncol; c++) numeric[c] = numeric_column(table, c);
  hid_t f = h->H5Fcreate(path, 0x0002u /* H5F_ACC_TRUNC, whose macro calls H5open */, H5P_DEFAULT, H5P_DEFAULT);
  int ok = f >= 0 && put_dataset(h, f, "data", table, numeric, 1) == 0 &&
           put_dataset(h, f, "text", table, numeric, 0) == 0 && put_attr(h, f, "spec", spec) == 0;
  if (f >= 0 && h->H5Fclose(f) < 0) ok = 0;
  free(numeric);
  if (!ok) {
    snprintf(msg, msgsize, f < 0 ? "%s: cannot create the HDF5 file" : "%s: write failed (HDF5)", path);
    return -1;
  }
  return 0;
}
