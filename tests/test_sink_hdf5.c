/* The HDF5 sink (sim/sink_hdf5.c, kanesim/sink.h) read back through the
 * HDF5 library:
 *   rows    a run of the rhombic linkage with reactions (101 rows) through
 *           ks_sink_open("x.h5"): /data is rows x columns float64 equal to the
 *           rows given, bit for bit; its attribute `columns` is the CSV
 *           header line; the file attributes scene, options, version; the
 *           dataset chunked with shuffle and deflate; ks_sink_open("x.csv")
 *           still gives CSV;
 *   killed  a child writes 5 rows, waits past the flush interval, writes a
 *           sixth (the flush), a seventh, and is killed by SIGKILL: the file
 *           opens and holds at least the first six rows, exactly;
 *   limit   a child with a 64 KiB file-size limit (SIGXFSZ ignored) writing
 *           wide rows gets KS_ERR_IO "NAME: write failed: ..." (no crash); a
 *           file in a missing folder: "cannot create";
 *   size    gen chain --n 300, 1 s: the HDF5 file is at least 3x smaller than
 *           the CSV of the same rows.
 *
 *   test_sink_hdf5 SCENE_DIR TMPDIR */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>

#include "kanesim/sink.h"
#include "kanesim/version.h"
#include "testutil.h"

/* The rows of /data in path (malloc'd rows x ncol), or NULL. */
static double *read_data(const char *path, hsize_t *rows, hsize_t *ncol) {
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return NULL;
  hid_t d = H5Dopen2(f, "data", H5P_DEFAULT), sp = d >= 0 ? H5Dget_space(d) : -1;
  double *x = NULL;
  hsize_t dims[2] = {0, 0};
  if (sp >= 0 && H5Sget_simple_extent_dims(sp, dims, NULL) == 2) {
    x = malloc(sizeof(double) * (size_t)(dims[0] * dims[1] + 1));
    if (x && dims[0] > 0 && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x) < 0) {
      free(x);
      x = NULL;
    }
  }
  *rows = dims[0], *ncol = dims[1];
  if (sp >= 0) H5Sclose(sp);
  if (d >= 0) H5Dclose(d);
  H5Fclose(f);
  return x;
}

/* The string attribute name of object path in file (malloc'd), or NULL. */
static char *read_attr(const char *file, const char *obj, const char *name) {
  hid_t f = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return NULL;
  hid_t a = H5Aopen_by_name(f, obj, name, H5P_DEFAULT, H5P_DEFAULT), t = a >= 0 ? H5Aget_type(a) : -1;
  char *s = NULL;
  if (t >= 0) {
    size_t n = H5Tget_size(t);
    s = calloc(n + 1, 1);
    if (s && H5Aread(a, t, s) < 0) {
      free(s);
      s = NULL;
    }
    H5Tclose(t);
  }
  if (a >= 0) H5Aclose(a);
  H5Fclose(f);
  return s;
}

/* A run of the scene text (or path) into sinks k[0..nk-1]; the rows given kept in *rows (malloc'd). */
static int run_into(const char *src, int is_path, int reactions, double t_end, ks_sink **k, int nk, double **rows,
                    int *nrow, int *ncol) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.reactions = reactions;
  o.t_stop = t_end;
  tu_run r;
  if (tu_open(&r, src, is_path, &o)) return -1;
  int n = ks_sim_ncolumns(r.sim), m = (int)lround(t_end / 0.01) + 1;
  *rows = malloc(sizeof(double) * (size_t)n * (size_t)m);
  ks_error err = {0};
  int rc = 0;
  for (int i = 0; i < nk && !rc; i++) rc = ks_sink_header(k[i], r.sim, &err);
  for (int j = 0; j < m && !rc; j++) {
    if (j > 0) rc = ks_sim_advance(r.sim, j == m - 1 ? t_end : 0.01 * j, &err);
    if (!rc) rc = ks_sim_output_row(r.sim, *rows + (size_t)j * n, &err);
    for (int i = 0; i < nk && !rc; i++) rc = ks_sink_row(k[i], *rows + (size_t)j * n, &err);
  }
  CHECK(!rc, "run: %s", err.text);
  *nrow = m, *ncol = n;
  tu_close(&r);
  return rc;
}

static void case_rows(const char *dir, const char *tmp) {
  char *scene = tu_strf("%s/rhombic_linkage.json", dir), *h5 = tu_strf("%s/sink_rows.h5", tmp),
       *csv = tu_strf("%s/sink_rows.csv", tmp);
  ks_sink *k[2] = {NULL, NULL};
  ks_error err = {0};
  ks_sink_info info = {scene, "--reactions"};
  /* the number of columns, from a first simulation */
  int ncol = 46;
  CHECK(!ks_sink_open(h5, ncol, &info, &k[0], &err) && !ks_sink_open(csv, ncol, &info, &k[1], &err), "open: %s",
        err.text);
  double *rows = NULL;
  int nrow = 0, n = 0;
  if (k[0] && k[1] && !run_into(scene, 1, 1, 1.0, k, 2, &rows, &nrow, &n)) {
    CHECK(n == ncol, "%d columns, expected %d", n, ncol);
    CHECK(ks_sink_rows(k[0]) == nrow && !strcmp(ks_sink_name(k[0]), h5), "rows %ld, name %s", ks_sink_rows(k[0]),
          ks_sink_name(k[0]));
  }
  CHECK(!ks_sink_close(&k[0], &err) && !ks_sink_close(&k[1], &err), "close: %s", err.text);
  hsize_t r = 0, c = 0;
  double *x = read_data(h5, &r, &c);
  CHECK(x && r == (hsize_t)nrow && c == (hsize_t)ncol, "/data is %llu x %llu, expected %d x %d",
        (unsigned long long)r, (unsigned long long)c, nrow, ncol);
  if (x && rows && r == (hsize_t)nrow && c == (hsize_t)ncol)
    CHECK(!memcmp(x, rows, sizeof(double) * (size_t)nrow * (size_t)ncol), "/data differs from the rows given");
  char *text = tu_slurp(csv), *cols = read_attr(h5, "data", "columns");
  char *nl = text ? strchr(text, '\n') : NULL;
  if (nl) *nl = 0;
  CHECK(text && cols && !strcmp(text, cols) && !strncmp(cols, "t,pin1.q,", 9), "columns attribute '%.40s...' against the CSV header '%.40s...'",
        cols ? cols : "(none)", text ? text : "(none)");
  char *a1 = read_attr(h5, "/", "scene"), *a2 = read_attr(h5, "/", "options"), *a3 = read_attr(h5, "/", "version");
  CHECK(a1 && !strcmp(a1, scene) && a2 && !strcmp(a2, "--reactions") && a3 && !strcmp(a3, ks_version()),
        "file attributes '%s' '%s' '%s'", a1 ? a1 : "-", a2 ? a2 : "-", a3 ? a3 : "-");
  hid_t f = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT), d = H5Dopen2(f, "data", H5P_DEFAULT), p = H5Dget_create_plist(d);
  unsigned flags;
  size_t nelm = 0;
  unsigned cd[8];
  int nf = H5Pget_nfilters(p), has_shuffle = 0, has_deflate = 0;
  for (int i = 0; i < nf; i++) {
    nelm = 8;
    H5Z_filter_t id = H5Pget_filter2(p, (unsigned)i, &flags, &nelm, cd, 0, NULL, NULL);
    has_shuffle |= id == H5Z_FILTER_SHUFFLE;
    has_deflate |= id == H5Z_FILTER_DEFLATE && nelm >= 1 && cd[0] == 1;
  }
  CHECK(H5Pget_layout(p) == H5D_CHUNKED && has_shuffle && has_deflate, "layout %d, shuffle %d, deflate 1 %d",
        (int)H5Pget_layout(p), has_shuffle, has_deflate);
  H5Pclose(p), H5Dclose(d), H5Fclose(f);
  char *head = tu_slurp(csv);
  CHECK(head && !strncmp(head, "t,pin1.q,", 9), "the .csv sink did not write CSV");
  free(head); free(a1); free(a2); free(a3); free(cols); free(text); free(x); free(rows);
  free(scene); free(h5); free(csv);
}

static void case_killed(const char *tmp) {
  char *h5 = tu_strf("%s/sink_killed.h5", tmp);
  const int ncol = 5;
  pid_t pid = fork();
  if (pid == 0) {
    ks_sink *k;
    ks_error err = {0};
    if (ks_sink_open_hdf5(h5, ncol, NULL, &k, &err)) _exit(2);
    double row[5];
    for (int j = 0; j < 7; j++) {
      if (j == 5) { /* past the flush interval: the next row flushes */
        struct timespec pause = {(time_t)KS_SINK_HDF5_FLUSH_S, 200000000L};
        nanosleep(&pause, NULL);
      }
      for (int c = 0; c < ncol; c++) row[c] = 10.0 * j + c + 0.125;
      if (ks_sink_row(k, row, &err)) _exit(3);
    }
    raise(SIGKILL);
    _exit(4);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL, "child status %d", st);
  hsize_t r = 0, c = 0;
  double *x = read_data(h5, &r, &c);
  printf("killed: %llu rows readable after SIGKILL\n", (unsigned long long)r);
  CHECK(x && r >= 6 && r <= 7 && c == (hsize_t)ncol, "after SIGKILL: %s, %llu x %llu", x ? "read" : "unreadable",
        (unsigned long long)r, (unsigned long long)c);
  int exact = x != NULL;
  for (hsize_t j = 0; x && j < r; j++)
    for (int k = 0; k < ncol; k++) exact &= x[j * (hsize_t)ncol + (hsize_t)k] == 10.0 * (double)j + k + 0.125;
  CHECK(exact, "rows read after SIGKILL differ");
  free(x);
  free(h5);
}

static void case_limit(const char *tmp) {
  char *h5 = tu_strf("%s/sink_limit.h5", tmp), *bad = tu_strf("%s/no/such/folder/x.h5", tmp);
  ks_sink *k = NULL;
  ks_error err = {0};
  int rc = ks_sink_open_hdf5(bad, 3, NULL, &k, &err);
  CHECK(rc == KS_ERR_IO && strstr(err.text, "cannot create") && strstr(err.text, bad) && !k, "missing folder: %d '%s'",
        rc, err.text);
  int fds[2];
  if (pipe(fds)) return;
  pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim = {64 << 10, 64 << 10};
    setrlimit(RLIMIT_FSIZE, &lim);
    const int ncol = 4000;
    double *row = malloc(sizeof(double) * ncol);
    ks_error e = {0};
    int r = ks_sink_open_hdf5(h5, ncol, NULL, &k, &e);
    for (int j = 0; !r && j < 200; j++) {
      for (int c = 0; c < ncol; c++) row[c] = (double)rand() / RAND_MAX; /* incompressible */
      r = ks_sink_row(k, row, &e);
    }
    int r2 = ks_sink_close(&k, r ? NULL : &e);
    if (!r) r = r2;
    if (write(fds[1], &r, sizeof r) < 0 || write(fds[1], e.text, sizeof e.text) < 0) _exit(5);
    _exit(0);
  }
  close(fds[1]);
  int r = 0;
  char text[KS_ERROR_TEXT] = "";
  ssize_t got = read(fds[0], &r, sizeof r);
  if (got == (ssize_t)sizeof r) got = read(fds[0], text, sizeof text);
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  printf("limit: %d '%s'\n", r, text);
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0, "child crashed: status %d", st);
  CHECK(r == KS_ERR_IO && strstr(text, "write failed"), "file-size limit: %d '%s'", r, text);
  free(h5);
  free(bad);
}

static void case_size(const char *tmp) {
  char *h5 = tu_strf("%s/sink_size.h5", tmp), *csv = tu_strf("%s/sink_size.csv", tmp), *text = tu_gen_text("chain", 300, 0);
  ks_sink *k[2] = {NULL, NULL};
  ks_error err = {0};
  ks_scene *sc;
  ks_model *m;
  int ncol = 0;
  if (text && !tu_model_open(text, 0, &sc, &m)) {
    ncol = 1 + 3 * m->njoint + 3 * m->nbody;
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  CHECK(!ks_sink_open(h5, ncol, NULL, &k[0], &err) && !ks_sink_open(csv, ncol, NULL, &k[1], &err), "open: %s", err.text);
  double *rows = NULL;
  int nrow = 0, n = 0;
  if (k[0] && k[1]) run_into(text, 0, 0, 1.0, k, 2, &rows, &nrow, &n);
  ks_sink_close(&k[0], NULL);
  ks_sink_close(&k[1], NULL);
  struct stat a, b;
  int ok = stat(h5, &a) == 0 && stat(csv, &b) == 0;
  printf("size: chain 300, %d rows x %d columns: CSV %lld bytes, HDF5 %lld bytes (%.2fx)\n", nrow, n,
         ok ? (long long)b.st_size : 0LL, ok ? (long long)a.st_size : 0LL, ok ? (double)b.st_size / (double)a.st_size : 0.0);
  CHECK(ok && 3 * a.st_size <= b.st_size, "HDF5 not 3x smaller than CSV");
  free(rows); free(text); free(h5); free(csv);
}

int main(int argc, char **argv) {
  if (argc < 3) return 2;
  case_rows(argv[1], argv[2]);
  case_killed(argv[2]);
  case_limit(argv[2]);
  case_size(argv[2]);
  return tu_result("sink_hdf5");
}
