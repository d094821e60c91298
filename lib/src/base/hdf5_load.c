/* HDF5 opened at run time (base/hdf5_load.h): dlopen by the soname CMake
 * takes from the pkg-config library's real file (KS_HDF5_SONAME), once. */
#include "base/hdf5_load.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

static ks_hdf5_api H = {.soname = KS_HDF5_SONAME};
static pthread_once_t hdf5_once = PTHREAD_ONCE_INIT;

/* The address of symbol name in lib into *p; 0, or -1 with H's status and detail set. */
static int hdf5_symbol(void *lib, const char *name, void *p) {
  void *a = dlsym(lib, name);
  memcpy(p, &a, sizeof a);
  if (a) return 0;
  H.status = KS_HDF5_NO_SYMBOL;
  snprintf(H.detail, sizeof H.detail, "%s", name);
  return -1;
}

/* Open the library, take its functions and predefined ids, start it (pthread_once's routine). */
static void hdf5_load_once(void) {
  void *lib = dlopen(KS_HDF5_SONAME, RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    H.status = KS_HDF5_NO_LIBRARY;
    snprintf(H.detail, sizeof H.detail, "%s", dlerror());
    return;
  }
  int bad = 0;
#define KS_HDF5_TAKE(f) bad = bad || hdf5_symbol(lib, #f, &H.f);
  KS_HDF5_FUNCTIONS(KS_HDF5_TAKE)
#undef KS_HDF5_TAKE
  bad = bad || hdf5_symbol(lib, "H5T_IEEE_F64LE_g", &H.f64le_p) || hdf5_symbol(lib, "H5T_C_S1_g", &H.c_s1_p) ||
        hdf5_symbol(lib, "H5P_CLS_FILE_ACCESS_ID_g", &H.fapl_p) ||
        hdf5_symbol(lib, "H5P_CLS_DATASET_CREATE_ID_g", &H.dcpl_p);
  if (bad) return;
  if (H.H5open() < 0) {
    H.status = KS_HDF5_NO_START;
    return;
  }
  /* the callers' error lines, not HDF5's own prints on stderr */
  H.H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/* Load HDF5 once a process (base/hdf5_load.h). */
int ks_hdf5_load(const ks_hdf5_api **api) {
  pthread_once(&hdf5_once, hdf5_load_once);
  *api = &H;
  return H.status;
}
