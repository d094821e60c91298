/* HDF5 opened at run time (base/hdf5_load.c), the loader of the sink, the
 * viewer and the sweep:
 *   loaded   two threads load at once: both get 0 and the same table, every
 *            function taken, the predefined ids valid after H5open, no detail;
 *            a third call the same;
 *   missing  the soname found first in a folder on LD_LIBRARY_PATH (this
 *            program run again with it): a file that is no library gives
 *            KS_HDF5_NO_LIBRARY with dlerror's text naming the file; libc
 *            under that name (a library without H5open) KS_HDF5_NO_SYMBOL
 *            naming H5open; a second call in the process returns the same.
 *
 *   test_hdf5_load loaded | missing TMPDIR */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <pthread.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/hdf5_load.h"
#include "testutil.h"

/* A thread's load: its status and table. */
typedef struct {
  int status;
  const ks_hdf5_api *api;
} load_result;

/* pthread routine: ks_hdf5_load into *(load_result *)p. */
static void *load_thread(void *p) {
  load_result *r = p;
  r->status = ks_hdf5_load(&r->api);
  return NULL;
}

/* Two threads load at once, then this one. */
static void test_loaded(void) {
  load_result r[2] = {{0}};
  pthread_t t[2];
  for (int i = 0; i < 2; i++) CHECK(pthread_create(&t[i], NULL, load_thread, &r[i]) == 0, "thread %d", i);
  for (int i = 0; i < 2; i++) pthread_join(t[i], NULL);
  const ks_hdf5_api *h;
  int st = ks_hdf5_load(&h);
  CHECK(r[0].status == KS_HDF5_LOADED && r[1].status == KS_HDF5_LOADED && st == KS_HDF5_LOADED,
        "statuses %d %d %d (%s)", r[0].status, r[1].status, st, h->detail);
  CHECK(r[0].api == h && r[1].api == h, "one table a process");
  if (st) return;
  CHECK(h->detail[0] == 0 && h->soname && strstr(h->soname, ".so."), "soname '%s', detail '%s'", h->soname, h->detail);
#define KS_CHECK_TAKEN(f) CHECK(h->f != NULL, "%s not taken", #f);
  KS_HDF5_FUNCTIONS(KS_CHECK_TAKEN)
#undef KS_CHECK_TAKEN
  CHECK(*h->f64le_p >= 0 && *h->c_s1_p >= 0 && *h->fapl_p >= 0 && *h->dcpl_p >= 0, "predefined ids %lld %lld %lld %lld",
        (long long)*h->f64le_p, (long long)*h->c_s1_p, (long long)*h->fapl_p, (long long)*h->dcpl_p);
  CHECK(h->H5Tget_size(*h->f64le_p) == 8, "H5T_IEEE_F64LE of %zu bytes", h->H5Tget_size(*h->f64le_p));
}

/* In the child run with LD_LIBRARY_PATH: the status want and a detail containing text, twice. */
static int child(int want, const char *text) {
  for (int i = 0; i < 2; i++) {
    const ks_hdf5_api *h;
    int st = ks_hdf5_load(&h);
    CHECK(st == want && h->status == want && strstr(h->detail, text), "call %d: status %d (want %d), detail '%s' (want '%s')",
          i + 1, st, want, h->detail, text);
  }
  return tu_failures ? 1 : 0;
}

/* Run this program again as "child WANT TEXT" with LD_LIBRARY_PATH=dir; its exit code. */
static int run_child(const char *dir, int want, const char *text) {
  char w[16];
  snprintf(w, sizeof w, "%d", want);
  pid_t pid = fork();
  if (pid == 0) {
    setenv("LD_LIBRARY_PATH", dir, 1);
    execl("/proc/self/exe", "test_hdf5_load", "child", w, text, (char *)NULL);
    _exit(127);
  }
  int ws = 0;
  if (pid < 0 || waitpid(pid, &ws, 0) != pid) return -1;
  return WIFEXITED(ws) ? WEXITSTATUS(ws) : -1;
}

/* A file that is no library, and libc, each standing as the soname in a folder of tmp. */
static void test_missing(const char *tmp) {
  const ks_hdf5_api *h; /* (HDF5 loaded here; the children look for it in their folder) */
  CHECK(ks_hdf5_load(&h) == KS_HDF5_LOADED, "%s", h->detail);
  const char *soname = h->soname;
  char dir[4096], path[4096 + 64];
  snprintf(dir, sizeof dir, "%s/hdf5_load_nolib", tmp);
  mkdir(tmp, 0755);
  mkdir(dir, 0755);
  snprintf(path, sizeof path, "%s/%s", dir, soname);
  FILE *f = fopen(path, "w");
  CHECK(f != NULL, "cannot write %s", path);
  if (!f) return;
  fputs("not a library\n", f);
  fclose(f);
  CHECK(run_child(dir, KS_HDF5_NO_LIBRARY, path) == 0, "a file that is no library as %s", soname);

  Dl_info libc;
  CHECK(dladdr((void *)&printf, &libc) && libc.dli_fname, "where libc is");
  snprintf(dir, sizeof dir, "%s/hdf5_load_nosymbol", tmp);
  mkdir(dir, 0755);
  snprintf(path, sizeof path, "%s/%s", dir, soname);
  unlink(path);
  CHECK(symlink(libc.dli_fname, path) == 0, "symlink %s -> %s", path, libc.dli_fname);
  CHECK(run_child(dir, KS_HDF5_NO_SYMBOL, "H5open") == 0, "libc (%s) as %s", libc.dli_fname, soname);
}

int main(int argc, char **argv) {
  if (argc == 4 && !strcmp(argv[1], "child")) return child(atoi(argv[2]), argv[3]);
  if (argc == 2 && !strcmp(argv[1], "loaded")) test_loaded();
  else if (argc == 3 && !strcmp(argv[1], "missing")) test_missing(argv[2]);
  else {
    fprintf(stderr, "usage: test_hdf5_load loaded | missing TMPDIR\n");
    return 2;
  }
  printf("test_hdf5_load %s: %s\n", argv[1], tu_failures ? "FAILED" : "ok");
  return tu_failures ? 1 : 0;
}
