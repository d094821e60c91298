/* The CSV sink (kanesim/sink.h): the lines written (header, rows at %.17g,
 * parsed back bitwise), the error of a full device (/dev/full), a file cut
 * back to its last whole line when a write fails half-way (a file-size limit
 * of 1 KiB with SIGXFSZ ignored: the write fails with EFBIG), and an open
 * error naming the path and the reason.
 *
 *   test_sink DIR (a writable scratch folder) */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <sys/resource.h>

#include "kanesim/sink.h"
#include "testutil.h"

/* A simulation of the default rhombic linkage for its column names. */
static ks_sim *names_sim(ks_scene **sc, ks_model **m) {
  ks_error err = {0};
  ks_sim *s = NULL;
  ks_sim_options o;
  ks_sim_options_default(&o);
  if (ks_scene_load_string("{\"bodies\": [{\"name\": \"b\", \"mass\": 1, \"inertia\": [1, 1, 1]}],"
                           " \"joints\": [{\"name\": \"j\", \"type\": \"revolute\", \"parent\": \"ground\","
                           " \"child\": \"b\", \"child_frame\": {\"position\": [-1, 0, 0]}}]}",
                           "<sink>", sc, &err) ||
      ks_model_compile(*sc, m, &err) || ks_sim_create(*m, &o, &s, &err))
    CHECK(0, "set-up: %s", err.text);
  return s;
}

/* Header and rows written, read back. */
static void test_lines(const char *dir, ks_sim *s) {
  char path[1024];
  snprintf(path, sizeof path, "%s/sink.csv", dir);
  int n = ks_sim_ncolumns(s);
  ks_sink *k = NULL;
  ks_error err = {0};
  CHECK(ks_sink_open_csv(path, n, &k, &err) == 0, "%s", err.text);
  if (!k) return;
  CHECK(ks_sink_header(k, s, &err) == 0, "%s", err.text);
  double row[64], back[64];
  for (int r = 0; r < 3; r++) {
    for (int i = 0; i < n && i < 64; i++) row[i] = (r + 1) * (i - 1.5) / 3.0 + (i == 2 ? 1e-300 : 0);
    CHECK(ks_sink_row(k, row, &err) == 0, "%s", err.text);
  }
  CHECK(ks_sink_rows(k) == 3, "%ld rows", ks_sink_rows(k));
  CHECK(ks_sink_close(&k, &err) == 0 && k == NULL, "%s", err.text);
  FILE *f = fopen(path, "r");
  char line[4096];
  CHECK(f && fgets(line, sizeof line, f), "no header");
  if (!f) return;
  CHECK(!strncmp(line, "t,", 2), "header '%s'", line);
  int rows = 0;
  while (fgets(line, sizeof line, f)) {
    char *p = line;
    for (int i = 0; i < n && i < 64; i++) {
      back[i] = strtod(p, &p);
      if (*p == ',') p++;
      row[i] = (rows + 1) * (i - 1.5) / 3.0 + (i == 2 ? 1e-300 : 0);
      CHECK(back[i] == row[i], "row %d col %d: %.17g read back as %.17g", rows, i, row[i], back[i]);
    }
    CHECK(*p == '\n', "row %d: '%s' left", rows, p);
    rows++;
  }
  fclose(f);
  CHECK(rows == 3, "%d rows in the file", rows);
}

/* Write errors: /dev/full, a file-size limit half-way through a row, a bad path. */
static void test_errors(const char *dir, ks_sim *s) {
  int n = ks_sim_ncolumns(s);
  ks_sink *k = NULL;
  ks_error err = {0};
  CHECK(ks_sink_open_csv("/dev/full", n, &k, &err) == 0, "%s", err.text);
  if (k) {
    int rc = ks_sink_header(k, s, &err);
    CHECK(rc == KS_ERR_IO && !strcmp(err.text, "/dev/full: write failed: No space left on device"), "%d '%s'", rc,
          err.text);
    ks_sink_close(&k, NULL);
  }
  char path[1024];
  snprintf(path, sizeof path, "%s/sink-limit.csv", dir);
  signal(SIGXFSZ, SIG_IGN);
  struct rlimit old, lim = {1024, 1024};
  getrlimit(RLIMIT_FSIZE, &old);
  lim.rlim_max = old.rlim_max;
  if (lim.rlim_max != RLIM_INFINITY && lim.rlim_max < lim.rlim_cur) lim.rlim_cur = lim.rlim_max;
  CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0, "setrlimit");
  CHECK(ks_sink_open_csv(path, n, &k, &err) == 0, "%s", err.text);
  long ok = 0;
  int rc = 0;
  if (k) {
    rc = ks_sink_header(k, s, &err);
    double row[64];
    for (int i = 0; i < n && i < 64; i++) row[i] = -1.0 / 3.0;
    while (!rc && ok < 1000) {
      rc = ks_sink_row(k, row, &err);
      if (!rc) ok++;
    }
    ks_sink_close(&k, NULL);
  }
  setrlimit(RLIMIT_FSIZE, &old);
  CHECK(rc == KS_ERR_IO && strstr(err.text, "write failed: File too large"), "%d '%s'", rc, err.text);
  FILE *f = fopen(path, "r");
  char line[4096];
  long lines = 0, whole = 1;
  while (f && fgets(line, sizeof line, f)) {
    lines++;
    whole &= strchr(line, '\n') != NULL;
  }
  if (f) fclose(f);
  CHECK(whole && lines == ok + 1, "%ld lines (all whole: %ld) for %ld rows written", lines, whole, ok);
  printf("limit 1 KiB: %ld rows, then '%s'; the file holds %ld whole lines\n", ok, err.text, lines);
  rc = ks_sink_open_csv("/nonexistent-dir/x.csv", n, &k, &err);
  CHECK(rc == KS_ERR_IO && !strcmp(err.text, "cannot open '/nonexistent-dir/x.csv' for writing: No such file or directory"),
        "%d '%s'", rc, err.text);
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: test_sink DIR\n");
    return 2;
  }
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_sim *s = names_sim(&sc, &m);
  if (s) {
    test_lines(argv[1], s);
    test_errors(argv[1], s);
  }
  ks_sim_free(&s);
  ks_model_free(&m);
  ks_scene_free(&sc);
  return tu_result(argv[0]);
}
