/* The HDF5 sink (kanesim/sink.h): /data rows x columns float64, chunked by
 * rows, shuffle + deflate 1; rows gathered a chunk at a time and written
 * when the chunk is full, when KS_SINK_HDF5_FLUSH_S seconds have passed since
 * the last flush (then the file is flushed to disk too) and at close. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "sim/sink_internal.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "base/hdf5_load.h"
#include "kanesim/version.h"

/* The ids as HDF5's macros give them (after H5open), read through the
 * loaded table (base/hdf5_load.h) at each use. The rows are written from
 * memory as IEEE little-endian doubles: this host's double (checked at
 * compile time), so no H5T_NATIVE_DOUBLE, whose id HDF5 sets only when its
 * type package starts (seen -1 after H5open in a process linking HDF5). */
#define KS_H5T_F64LE (*H->f64le_p)
#define KS_H5T_C_S1 (*H->c_s1_p)
#define KS_H5P_FILE_ACCESS (*H->fapl_p)
#define KS_H5P_DATASET_CREATE (*H->dcpl_p)
_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && sizeof(double) == 8,
               "the HDF5 sink writes memory as IEEE F64LE");

/* Bytes of one chunk (rows x columns x 8) aimed at: large enough for deflate, small for the cache. */
#define KS_HDF5_CHUNK_BYTES (1 << 20)

typedef struct {
  const ks_hdf5_api *api; /* HDF5's functions (base/hdf5_load.h) */
  hid_t file, data;       /* -1: none */
  hsize_t chunk;          /* rows of a chunk */
  hsize_t written;        /* rows in the file */
  hsize_t held;           /* rows gathered in buf, not yet in the file */
  double *buf;            /* (chunk x ncol) */
  double last_flush;      /* monotonic seconds of the last flush */
  char reason[256];       /* HDF5's innermost message of the last failure */
} h5_sink;

static const ks_sink_ops h5_ops;

/* Monotonic seconds. */
static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* H5Ewalk's visitor: keep the first (innermost) non-empty description. */
static herr_t keep_message(unsigned n, const H5E_error2_t *e, void *data) {
  h5_sink *h = data;
  (void)n;
  if (!h->reason[0] && e->desc && e->desc[0]) snprintf(h->reason, sizeof h->reason, "%s", e->desc);
  return 0;
}

/* Why the last HDF5 call failed into h->reason: the system's reason when
 * there is one (a full disk, a file-size limit), else HDF5's innermost
 * message; HDF5's error stack is cleared. */
static void take_reason(h5_sink *h) {
  const ks_hdf5_api *H = h->api;
  int e = errno;
  h->reason[0] = 0;
  H->H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_message, h);
  H->H5Eclear2(H5E_DEFAULT);
  if (e) snprintf(h->reason, sizeof h->reason, "%s", strerror(e));
  else if (!h->reason[0]) snprintf(h->reason, sizeof h->reason, "HDF5 error");
}

/* The failure line of a write. */
static int write_failed(ks_sink *k, ks_error *err) {
  h5_sink *h = k->data;
  take_reason(h);
  return ks_error_set(err, KS_ERR_IO, "%s: write failed: %s", k->name, h->reason);
}

/* A string attribute name = text (NULL: empty) on object obj. 0 or -1. */
static int put_string(const ks_hdf5_api *H, hid_t obj, const char *name, const char *text) {
  if (!text) text = "";
  hid_t type = H->H5Tcopy(KS_H5T_C_S1), space = H->H5Screate(H5S_SCALAR), attr = -1;
  int rc = -1;
  if (type >= 0 && space >= 0 && H->H5Tset_size(type, strlen(text) + 1) >= 0 && H->H5Tset_strpad(type, H5T_STR_NULLTERM) >= 0 &&
      (attr = H->H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT)) >= 0 && H->H5Awrite(attr, type, text) >= 0)
    rc = 0;
  if (attr >= 0) H->H5Aclose(attr);
  if (space >= 0) H->H5Sclose(space);
  if (type >= 0) H->H5Tclose(type);
  return rc;
}

/* Create the file, the extendible dataset and the file attributes. */
int ks_sink_open_hdf5(const char *path, int ncol, const ks_sink_info *info, ks_sink **out, ks_error *err) {
  *out = NULL;
  const ks_hdf5_api *H; /* HDF5 loaded (base/hdf5_load.h), or why not */
  int st = ks_hdf5_load(&H);
  if (st == KS_HDF5_NO_LIBRARY)
    return ks_error_set(err, KS_ERR_IO, "cannot create '%s': cannot load HDF5 (%s; Debian libhdf5-103-1): %s", path,
                        H->soname, H->detail);
  if (st == KS_HDF5_NO_SYMBOL)
    return ks_error_set(err, KS_ERR_IO, "cannot create '%s': %s has no symbol %s", path, H->soname, H->detail);
  if (st) return ks_error_set(err, KS_ERR_IO, "cannot create '%s': HDF5 (%s) did not start", path, H->soname);
  ks_sink *k;
  int rc = ks_sink_new(&h5_ops, path, ncol, &k, err);
  if (rc) return rc;
  h5_sink *h = calloc(1, sizeof *h);
  k->data = h;
  if (!h) {
    ks_sink_delete(k);
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
  h->api = H;
  h->file = h->data = -1;
  errno = 0;
  size_t row_bytes = 8 * (size_t)(ncol > 0 ? ncol : 1);
  h->chunk = row_bytes >= KS_HDF5_CHUNK_BYTES ? 1 : KS_HDF5_CHUNK_BYTES / row_bytes;
  if (h->chunk > 4096) h->chunk = 4096;
  h->buf = malloc(row_bytes * (size_t)h->chunk);
  if (!h->buf) {
    ks_sink_close(&k, NULL);
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
  /* file format 1.8: attributes above 64 KB (a wide run's column names) stored densely, and no
   * open-for-write flag in the superblock (1.10's), so a file left by SIGKILL opens as it was at the last flush */
  hid_t fapl = H->H5Pcreate(KS_H5P_FILE_ACCESS), dcpl = H->H5Pcreate(KS_H5P_DATASET_CREATE), space = -1;
  hsize_t dims[2] = {0, (hsize_t)ncol}, maxdims[2] = {H5S_UNLIMITED, (hsize_t)ncol}, chunk[2] = {h->chunk, (hsize_t)ncol};
  int ok = fapl >= 0 && dcpl >= 0 && H->H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18) >= 0 &&
           (h->file = H->H5Fcreate(path, 0x0002u /* H5F_ACC_TRUNC without its H5check() call */, H5P_DEFAULT, fapl)) >= 0;
  if (!ok) {
    take_reason(h);
    rc = ks_error_set(err, KS_ERR_IO, "cannot create '%s': %s", path, h->reason);
  } else {
    ok = (space = H->H5Screate_simple(2, dims, maxdims)) >= 0 && H->H5Pset_chunk(dcpl, 2, chunk) >= 0 &&
         H->H5Pset_shuffle(dcpl) >= 0 && H->H5Pset_deflate(dcpl, 1) >= 0 &&
         (h->data = H->H5Dcreate2(h->file, "data", KS_H5T_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT)) >= 0 &&
         put_string(H, h->file, "scene", info ? info->scene : NULL) == 0 &&
         put_string(H, h->file, "options", info ? info->options : NULL) == 0 &&
         put_string(H, h->file, "version", ks_version()) == 0;
    if (!ok) rc = write_failed(k, err);
  }
  if (space >= 0) H->H5Sclose(space);
  if (dcpl >= 0) H->H5Pclose(dcpl);
  if (fapl >= 0) H->H5Pclose(fapl);
  if (rc) {
    ks_sink_close(&k, NULL);
    return rc;
  }
  h->last_flush = now_s();
  *out = k;
  return 0;
}

/* The column names as the attribute `columns` of /data: the CSV header line. */
static int h5_header(ks_sink *k, const ks_sim *s, ks_error *err) {
  h5_sink *h = k->data;
  size_t need = 1;
  for (int i = 0; i < k->ncol; i++) need += strlen(ks_sim_column_name(s, i)) + 1;
  char *line = malloc(need);
  if (!line) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  size_t len = 0;
  for (int i = 0; i < k->ncol; i++) {
    const char *name = ks_sim_column_name(s, i);
    size_t n = strlen(name);
    if (i) line[len++] = ',';
    memcpy(line + len, name, n);
    len += n;
  }
  line[len] = 0;
  int rc = put_string(h->api, h->data, "columns", line) ? write_failed(k, err) : 0;
  free(line);
  return rc;
}

/* Append the held rows to /data. 0 or -1. */
static int write_held(h5_sink *h, int ncol) {
  const ks_hdf5_api *H = h->api;
  if (h->held == 0) return 0;
  errno = 0;
  hsize_t dims[2] = {h->written + h->held, (hsize_t)ncol}, start[2] = {h->written, 0}, count[2] = {h->held, (hsize_t)ncol};
  if (H->H5Dset_extent(h->data, dims) < 0) return -1;
  hid_t file_space = H->H5Dget_space(h->data), mem = H->H5Screate_simple(2, count, NULL);
  int ok = file_space >= 0 && mem >= 0 && H->H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, NULL, count, NULL) >= 0 &&
           H->H5Dwrite(h->data, KS_H5T_F64LE, mem, file_space, H5P_DEFAULT, h->buf) >= 0;
  if (mem >= 0) H->H5Sclose(mem);
  if (file_space >= 0) H->H5Sclose(file_space);
  if (!ok) { /* no row of fill values left at the end: back to the rows written */
    hsize_t back[2] = {h->written, (hsize_t)ncol};
    H->H5Dset_extent(h->data, back);
    return -1;
  }
  h->written += h->held;
  h->held = 0;
  return 0;
}

/* One row: gathered; written with its chunk, or at the flush interval (then flushed to disk). */
static int h5_row(ks_sink *k, const double *row, ks_error *err) {
  h5_sink *h = k->data;
  if (h->held == h->chunk && write_held(h, k->ncol)) return write_failed(k, err);
  memcpy(h->buf + (size_t)h->held * (size_t)k->ncol, row, sizeof(double) * (size_t)k->ncol);
  h->held++;
  double t = now_s();
  if (t - h->last_flush >= KS_SINK_HDF5_FLUSH_S) {
    errno = 0;
    if (write_held(h, k->ncol) || h->api->H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) return write_failed(k, err);
    h->last_flush = t;
  }
  return 0;
}

/* Write what is held, close the dataset and the file. */
static int h5_close(ks_sink *k, ks_error *err) {
  h5_sink *h = k->data;
  int rc = 0;
  if (h) {
    const ks_hdf5_api *H = h->api;
    errno = 0;
    if (h->data >= 0 && write_held(h, k->ncol)) rc = write_failed(k, err);
    if (h->data >= 0 && H->H5Dclose(h->data) < 0 && !rc) rc = write_failed(k, err);
    if (h->file >= 0 && H->H5Fclose(h->file) < 0 && !rc) rc = write_failed(k, err);
    free(h->buf);
    free(h);
  }
  k->data = NULL;
  return rc;
}

static const ks_sink_ops h5_ops = {h5_header, h5_row, h5_close};
