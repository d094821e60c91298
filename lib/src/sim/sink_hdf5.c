/* The HDF5 sink (kanesim/sink.h): /data rows x columns float64, chunked by
 * rows, shuffle + deflate 1; rows gathered a chunk at a time and written
 * when the chunk is full, when KS_SINK_HDF5_FLUSH_S seconds have passed since
 * the last flush (then the file is flushed to disk too) and at close. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "sim/sink_internal.h"

#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <hdf5.h>

#include "kanesim/version.h"

/* HDF5, opened on first use through dlopen: a process that writes no HDF5
 * never loads it nor the ~35 libraries it brings (curl, TLS, Kerberos, ...),
 * which cost every kanesim process 10-20 ms at start when linked. */
#define KS_H5_FUNCTIONS(X)                                                                                   \
  X(H5open) X(H5Aclose) X(H5Acreate2) X(H5Awrite) X(H5Dclose) X(H5Dcreate2) X(H5Dget_space) X(H5Dset_extent) \
  X(H5Dwrite) X(H5Eclear2) X(H5Eset_auto2) X(H5Ewalk2) X(H5Fclose) X(H5Fcreate) X(H5Fflush) X(H5Pclose)      \
  X(H5Pcreate) X(H5Pset_chunk) X(H5Pset_deflate) X(H5Pset_libver_bounds) X(H5Pset_shuffle) X(H5Sclose)       \
  X(H5Screate) X(H5Screate_simple) X(H5Sselect_hyperslab) X(H5Tclose) X(H5Tcopy) X(H5Tset_size)              \
  X(H5Tset_strpad)
#define KS_H5_FIELD(f) __typeof__(&f) f;

typedef struct {
  KS_H5_FUNCTIONS(KS_H5_FIELD)
  hid_t *f64le_p, *c_s1_p, *fapl_p, *dcpl_p; /* HDF5's predefined ids (read at each use: set as HDF5 starts them) */
  char why[256];                                            /* why loading failed, "" when loaded */
} h5_api;

static h5_api H;

/* The ids as HDF5's macros give them (after H5open). The rows are written
 * from memory as IEEE little-endian doubles: this host's double (checked at
 * compile time), so no H5T_NATIVE_DOUBLE, whose id HDF5 sets only when its
 * type package starts (seen -1 after H5open in a process linking HDF5). */
#define KS_H5T_F64LE (*H.f64le_p)
#define KS_H5T_C_S1 (*H.c_s1_p)
#define KS_H5P_FILE_ACCESS (*H.fapl_p)
#define KS_H5P_DATASET_CREATE (*H.dcpl_p)
_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && sizeof(double) == 8,
               "the HDF5 sink writes memory as IEEE F64LE");
static pthread_once_t h5_once = PTHREAD_ONCE_INIT;

/* The address of symbol name in lib into *p; 0 or -1 (H.why says which). */
static int h5_symbol(void *lib, const char *name, void *p) {
  void *a = dlsym(lib, name);
  if (!a) snprintf(H.why, sizeof H.why, "%s has no symbol %s", KS_HDF5_SONAME, name);
  memcpy(p, &a, sizeof a);
  return a ? 0 : -1;
}

/* Open the library and take its functions and predefined ids (once a process). */
static void h5_load(void) {
  void *lib = dlopen(KS_HDF5_SONAME, RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    snprintf(H.why, sizeof H.why, "cannot load HDF5 (%s; Debian libhdf5-103-1): %s", KS_HDF5_SONAME, dlerror());
    return;
  }
  int bad = 0;
#define KS_H5_LOAD(f) bad = bad || h5_symbol(lib, #f, &H.f);
  KS_H5_FUNCTIONS(KS_H5_LOAD)
#undef KS_H5_LOAD
  bad = bad || h5_symbol(lib, "H5T_IEEE_F64LE_g", &H.f64le_p) || h5_symbol(lib, "H5T_C_S1_g", &H.c_s1_p) ||
        h5_symbol(lib, "H5P_CLS_FILE_ACCESS_ID_g", &H.fapl_p) || h5_symbol(lib, "H5P_CLS_DATASET_CREATE_ID_g", &H.dcpl_p);
  if (bad || H.H5open() < 0) {
    if (!bad) snprintf(H.why, sizeof H.why, "HDF5 (%s) did not start", KS_HDF5_SONAME);
    return;
  }
  /* our error lines, not HDF5's own prints on stderr (process-wide: HDF5 keeps one handler) */
  H.H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/* Bytes of one chunk (rows x columns x 8) aimed at: large enough for deflate, small for the cache. */
#define KS_HDF5_CHUNK_BYTES (1 << 20)

typedef struct {
  hid_t file, data;  /* -1: none */
  hsize_t chunk;     /* rows of a chunk */
  hsize_t written;   /* rows in the file */
  hsize_t held;      /* rows gathered in buf, not yet in the file */
  double *buf;       /* (chunk x ncol) */
  double last_flush; /* monotonic seconds of the last flush */
  char reason[256];  /* HDF5's innermost message of the last failure */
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
  int e = errno;
  h->reason[0] = 0;
  H.H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_message, h);
  H.H5Eclear2(H5E_DEFAULT);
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
static int put_string(hid_t obj, const char *name, const char *text) {
  if (!text) text = "";
  hid_t type = H.H5Tcopy(KS_H5T_C_S1), space = H.H5Screate(H5S_SCALAR), attr = -1;
  int rc = -1;
  if (type >= 0 && space >= 0 && H.H5Tset_size(type, strlen(text) + 1) >= 0 && H.H5Tset_strpad(type, H5T_STR_NULLTERM) >= 0 &&
      (attr = H.H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT)) >= 0 && H.H5Awrite(attr, type, text) >= 0)
    rc = 0;
  if (attr >= 0) H.H5Aclose(attr);
  if (space >= 0) H.H5Sclose(space);
  if (type >= 0) H.H5Tclose(type);
  return rc;
}

/* Create the file, the extendible dataset and the file attributes. */
int ks_sink_open_hdf5(const char *path, int ncol, const ks_sink_info *info, ks_sink **out, ks_error *err) {
  *out = NULL;
  pthread_once(&h5_once, h5_load);
  if (H.why[0]) return ks_error_set(err, KS_ERR_IO, "cannot create '%s': %s", path, H.why);
  ks_sink *k;
  int rc = ks_sink_new(&h5_ops, path, ncol, &k, err);
  if (rc) return rc;
  h5_sink *h = calloc(1, sizeof *h);
  k->data = h;
  if (!h) {
    ks_sink_delete(k);
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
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
  hid_t fapl = H.H5Pcreate(KS_H5P_FILE_ACCESS), dcpl = H.H5Pcreate(KS_H5P_DATASET_CREATE), space = -1;
  hsize_t dims[2] = {0, (hsize_t)ncol}, maxdims[2] = {H5S_UNLIMITED, (hsize_t)ncol}, chunk[2] = {h->chunk, (hsize_t)ncol};
  int ok = fapl >= 0 && dcpl >= 0 && H.H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18) >= 0 &&
           (h->file = H.H5Fcreate(path, 0x0002u /* H5F_ACC_TRUNC without its H5check() call */, H5P_DEFAULT, fapl)) >= 0;
  if (!ok) {
    take_reason(h);
    rc = ks_error_set(err, KS_ERR_IO, "cannot create '%s': %s", path, h->reason);
  } else {
    ok = (space = H.H5Screate_simple(2, dims, maxdims)) >= 0 && H.H5Pset_chunk(dcpl, 2, chunk) >= 0 &&
         H.H5Pset_shuffle(dcpl) >= 0 && H.H5Pset_deflate(dcpl, 1) >= 0 &&
         (h->data = H.H5Dcreate2(h->file, "data", KS_H5T_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT)) >= 0 &&
         put_string(h->file, "scene", info ? info->scene : NULL) == 0 &&
         put_string(h->file, "options", info ? info->options : NULL) == 0 &&
         put_string(h->file, "version", ks_version()) == 0;
    if (!ok) rc = write_failed(k, err);
  }
  if (space >= 0) H.H5Sclose(space);
  if (dcpl >= 0) H.H5Pclose(dcpl);
  if (fapl >= 0) H.H5Pclose(fapl);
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
  int rc = put_string(h->data, "columns", line) ? write_failed(k, err) : 0;
  free(line);
  return rc;
}

/* Append the held rows to /data. 0 or -1. */
static int write_held(h5_sink *h, int ncol) {
  if (h->held == 0) return 0;
  errno = 0;
  hsize_t dims[2] = {h->written + h->held, (hsize_t)ncol}, start[2] = {h->written, 0}, count[2] = {h->held, (hsize_t)ncol};
  if (H.H5Dset_extent(h->data, dims) < 0) return -1;
  hid_t file_space = H.H5Dget_space(h->data), mem = H.H5Screate_simple(2, count, NULL);
  int ok = file_space >= 0 && mem >= 0 && H.H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, NULL, count, NULL) >= 0 &&
           H.H5Dwrite(h->data, KS_H5T_F64LE, mem, file_space, H5P_DEFAULT, h->buf) >= 0;
  if (mem >= 0) H.H5Sclose(mem);
  if (file_space >= 0) H.H5Sclose(file_space);
  if (!ok) { /* no row of fill values left at the end: back to the rows written */
    hsize_t back[2] = {h->written, (hsize_t)ncol};
    H.H5Dset_extent(h->data, back);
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
    if (write_held(h, k->ncol) || H.H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) return write_failed(k, err);
    h->last_flush = t;
  }
  return 0;
}

/* Write what is held, close the dataset and the file. */
static int h5_close(ks_sink *k, ks_error *err) {
  h5_sink *h = k->data;
  int rc = 0;
  if (h) {
    errno = 0;
    if (h->data >= 0 && write_held(h, k->ncol)) rc = write_failed(k, err);
    if (h->data >= 0 && H.H5Dclose(h->data) < 0 && !rc) rc = write_failed(k, err);
    if (h->file >= 0 && H.H5Fclose(h->file) < 0 && !rc) rc = write_failed(k, err);
    free(h->buf);
    free(h);
  }
  k->data = NULL;
  return rc;
}

static const ks_sink_ops h5_ops = {h5_header, h5_row, h5_close};
