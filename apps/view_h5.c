/* The HDF5 run reader of the viewer: dataset /data (rows x columns, read as
 * float64) and its attribute `columns` (the CSV header line), as the HDF5
 * sink writes them (README). HDF5 is opened by dlopen through the library's
 * loader (base/hdf5_load.h), so that the CLI does not load it unless a command
 * needs it. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/hdf5_load.h"
#include "commands.h"
#include "view_run.h"

/* HDF5 loaded (base/hdf5_load.h), its table into *h; 0, or 1 after an error line naming path. */
static int h5_reader_load(const ks_hdf5_api **h, const char *path) {
  int st = ks_hdf5_load(h);
  const char *so = (*h)->soname;
  if (st == KS_HDF5_NO_LIBRARY)
    return ks_cli_error("%s: cannot load HDF5 to read it (%s; Debian libhdf5-103-1): %s", path, so, (*h)->detail);
  if (st == KS_HDF5_NO_SYMBOL) return ks_cli_error("%s: cannot read HDF5: %s has no symbol %s", path, so, (*h)->detail);
  if (st) return ks_cli_error("%s: cannot read HDF5: %s did not start", path, so);
  return 0;
}

/* The string attribute name of obj, fixed-length or variable (h5py's), as a malloc'd text; NULL if absent. */
static char *read_string_attribute(const ks_hdf5_api *h, hid_t obj, const char *name) {
  hid_t attr = h->H5Aopen(obj, name, H5P_DEFAULT);
  if (attr < 0) return NULL;
  hid_t type = h->H5Aget_type(attr);
  char *text = NULL;
  if (type >= 0 && h->H5Tget_class(type) == H5T_STRING) {
    if (h->H5Tis_variable_str(type) > 0) {
      hid_t mem = h->H5Tcopy(*h->c_s1_p);
      char *v = NULL;
      if (mem >= 0 && h->H5Tset_size(mem, H5T_VARIABLE) >= 0 && h->H5Aread(attr, mem, &v) >= 0 && v) {
        text = strdup(v);
        h->H5free_memory(v);
      }
      if (mem >= 0) h->H5Tclose(mem);
    } else {
      size_t size = h->H5Tget_size(type);
      text = size ? calloc(size + 1, 1) : NULL;
      if (text && h->H5Aread(attr, type, text) < 0) {
        free(text);
        text = NULL;
      }
    }
  }
  if (type >= 0) h->H5Tclose(type);
  h->H5Aclose(attr);
  return text;
}

/* Read /data of the open file into run; 0, or 1 after an error line. */
static int read_data(const ks_hdf5_api *h, hid_t file, ks_view_run *run) {
  const char *path = run->path;
  hid_t data = h->H5Dopen2(file, "/data", H5P_DEFAULT);
  if (data < 0) return ks_cli_error("%s: no dataset /data: not a kanesim run", path);
  int rc = 0;
  char *header = read_string_attribute(h, data, "columns");
  hid_t space = h->H5Dget_space(data), type = h->H5Dget_type(data);
  hsize_t dims[2] = {0, 0};
  if (!header)
    rc = ks_cli_error("%s: /data has no string attribute 'columns' (the column names): not a kanesim run", path);
  else if (space < 0 || h->H5Sget_simple_extent_ndims(space) != 2 || h->H5Sget_simple_extent_dims(space, dims, NULL) < 0)
    rc = ks_cli_error("%s: /data is not a 2-D dataset (rows x columns)", path);
  else if (type < 0 || (h->H5Tget_class(type) != H5T_FLOAT && h->H5Tget_class(type) != H5T_INTEGER))
    rc = ks_cli_error("%s: /data does not hold numbers", path);
  else
    rc = ks_view_run_set_names(run, header);
  if (!rc && dims[1] != (hsize_t)run->ncol)
    rc = ks_cli_error("%s: /data has %llu columns, its attribute 'columns' names %d", path,
                      (unsigned long long)dims[1], run->ncol);
  if (!rc && dims[0] == 0) rc = ks_cli_error("%s: /data has no rows", path);
  if (!rc && dims[0] > ((size_t)-1) / 8 / dims[1] / 2)
    rc = ks_cli_error("%s: /data is too large to read (%llu rows)", path, (unsigned long long)dims[0]);
  if (!rc) {
    run->rows = malloc((size_t)dims[0] * (size_t)dims[1] * sizeof *run->rows);
    if (!run->rows) rc = ks_cli_error("%s: out of memory for %llu rows", path, (unsigned long long)dims[0]);
    else if (h->H5Dread(data, *h->f64le_p, H5S_ALL, H5S_ALL, H5P_DEFAULT, run->rows) < 0)
      rc = ks_cli_error("%s: reading /data failed (a damaged file?)", path);
    else
      run->nrow = (long)dims[0];
  }
  for (long i = 0; !rc && i < run->nrow * run->ncol; i++)
    if (!isfinite(run->rows[i]))
      rc = ks_cli_error("%s: /data row %ld, column %ld (%s): not a finite number", path, i / run->ncol,
                        i % run->ncol + 1, run->names[i % run->ncol]);
  free(header);
  if (type >= 0) h->H5Tclose(type);
  if (space >= 0) h->H5Sclose(space);
  h->H5Dclose(data);
  return rc;
}

/* Read an HDF5 run (view_run.h). */
int ks_view_run_read_hdf5(const char *path, ks_view_run *run) {
  _Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && sizeof(double) == 8,
                 "the rows are read into memory as IEEE F64LE");
  const ks_hdf5_api *h;
  if (h5_reader_load(&h, path)) return 1;
  hid_t file = h->H5Fopen(path, 0x0000u /* H5F_ACC_RDONLY without its H5check() call */, H5P_DEFAULT);
  if (file < 0) return ks_cli_error("%s: cannot open as HDF5 (a damaged or unfinished file?)", path);
  int rc = read_data(h, file, run);
  if (h->H5Fclose(file) < 0 && !rc) rc = ks_cli_error("%s: closing the HDF5 file failed", path);
  return rc;
}
