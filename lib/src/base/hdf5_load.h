/* HDF5 opened at run time: the one dlopen of libhdf5 and its table of
 * functions, for the library's HDF5 sink (sim/sink_hdf5.c) and the CLI's
 * readers and writers (apps/view_h5.c, apps/sweep_h5.c: the CLI links the
 * static libkanesim.a, so it reaches this internal module). A process that
 * writes or reads no HDF5 never loads it nor the ~35 libraries it brings
 * (curl, TLS, Kerberos, ...), which cost every kanesim process 10-20 ms at
 * start when linked. Needs HDF5's headers (for the functions' types). */
#ifndef KANESIM_HDF5_LOAD_H
#define KANESIM_HDF5_LOAD_H

#include <hdf5.h>

/* The functions any user calls: the union of what the sink, the viewer and the sweep need. */
#define KS_HDF5_FUNCTIONS(X)                                                                                 \
  X(H5open) X(H5free_memory) X(H5Aclose) X(H5Acreate2) X(H5Aget_type) X(H5Aopen) X(H5Aread) X(H5Awrite)      \
  X(H5Dclose) X(H5Dcreate2) X(H5Dget_space) X(H5Dget_type) X(H5Dopen2) X(H5Dread) X(H5Dset_extent)          \
  X(H5Dwrite) X(H5Eclear2) X(H5Eset_auto2) X(H5Ewalk2) X(H5Fclose) X(H5Fcreate) X(H5Fflush) X(H5Fopen)       \
  X(H5Pclose) X(H5Pcreate) X(H5Pset_chunk) X(H5Pset_deflate) X(H5Pset_libver_bounds) X(H5Pset_shuffle)       \
  X(H5Sclose) X(H5Screate) X(H5Screate_simple) X(H5Sget_simple_extent_dims) X(H5Sget_simple_extent_ndims)    \
  X(H5Sselect_hyperslab) X(H5Tclose) X(H5Tcopy) X(H5Tget_class) X(H5Tget_size) X(H5Tis_variable_str)         \
  X(H5Tset_size) X(H5Tset_strpad)
#define KS_HDF5_FIELD(f) __typeof__(&f) f;

/* How loading went: 0, or < 0 (final for the process). */
typedef enum {
  KS_HDF5_LOADED = 0,
  KS_HDF5_NO_LIBRARY = -1, /* dlopen failed: detail is dlerror's text */
  KS_HDF5_NO_SYMBOL = -2,  /* the library lacks a symbol: detail is its name */
  KS_HDF5_NO_START = -3    /* H5open failed */
} ks_hdf5_status;

typedef struct {
  KS_HDF5_FUNCTIONS(KS_HDF5_FIELD)
  /* HDF5's predefined ids, read through these at each use (HDF5 sets them as its packages start):
   * H5T_IEEE_F64LE, H5T_C_S1, H5P_FILE_ACCESS, H5P_DATASET_CREATE */
  hid_t *f64le_p, *c_s1_p, *fapl_p, *dcpl_p;
  const char *soname;     /* the library dlopen'd (libhdf5_serial.so.103), for messages */
  ks_hdf5_status status;  /* what ks_hdf5_load returns */
  char detail[512];       /* dlerror's text or the missing symbol's name, "" when loaded */
} ks_hdf5_api;

/* Open HDF5 and take its functions and predefined ids, then start it with
 * HDF5's own error prints off (process-wide: HDF5 keeps one handler); done
 * once a process (thread-safe), later calls return what the first found.
 * *api: the table (not owned; on failure only soname, status and detail
 * hold). Returns api's status: 0, or < 0 (the caller words the message). */
int ks_hdf5_load(const ks_hdf5_api **api);

#endif
