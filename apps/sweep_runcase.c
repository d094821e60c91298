/* Running one case of a sweep (sweep_case.h, sw_case_run): `kanesim run`
 * and `kanesim check` as child processes of this same program, their stats,
 * error line, time and peak memory, and the chosen outputs, into result.json. */
#define _POSIX_C_SOURCE 200809L /* getline */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "sweep_case.h"
#include "sweep_io.h"

/* Most run options a case passes. */
#define MAX_ARGS 256

/* Strip a trailing newline. */
static void chomp(char *s) {
  size_t n = strlen(s);
  while (n && (s[n - 1] == '\n' || s[n - 1] == '\r')) s[--n] = '\0';
}

/* Call fn(line, ctx) for each line of the file path, its newline stripped (nothing if it cannot be read). */
static void each_line(const char *path, void (*fn)(char *line, void *ctx), void *ctx) {
  FILE *f = fopen(path, "r");
  if (!f) return;
  char *line = NULL;
  size_t cap = 0;
  while (getline(&line, &cap, f) >= 0) {
    chomp(line);
    fn(line, ctx);
  }
  free(line);
  fclose(f);
}

/* What a child's stderr gave: the stats, the first error line, the warnings. */
typedef struct {
  json_t *stats;
  char *err;
  size_t errsize;
  long warnings;
} stderr_info;

/* One stderr line: stat.NAME=VALUE into stats, the first "error: " line
 * (without the prefix) into err, a "warning: " line counted. */
static void stderr_line(char *line, void *ctx) {
  stderr_info *in = ctx;
  char *eq = strchr(line, '=');
  if (!strncmp(line, "stat.", 5) && eq) {
    *eq = '\0';
    json_object_set_new(in->stats, line + 5, json_string(eq + 1));
  } else if (!strncmp(line, "error: ", 7) && !*in->err) {
    snprintf(in->err, in->errsize, "%s", line + 7);
  } else if (!strncmp(line, "warning: ", 9)) {
    in->warnings++;
  }
}

/* What the check report gives: the outputs asked for (want) and where they go (out). */
typedef struct {
  json_t *want, *out;
} check_info;

/* One line of the check report: KEY=VALUE into out as "check.KEY" when an output asks for it. */
static void check_line(char *line, void *ctx) {
  check_info *in = ctx;
  char *eq = strchr(line, '=');
  if (!eq) return;
  *eq = '\0';
  char key[256];
  snprintf(key, sizeof key, "check.%s", line);
  size_t i;
  json_t *w;
  json_array_foreach(in->want, i, w) if (!strcmp(json_string_value(w), key) && !json_object_get(in->out, key))
      json_object_set_new(in->out, key, json_string(eq + 1));
}

/* One column output: its kind (0 last, 1 min, 2 max, 3 absmax) and column name. */
static const char *column_output(const char *o, int *kind) {
  static const char *const pre[] = {"last:", "min:", "max:", "absmax:"};
  for (int i = 0; i < 4; i++)
    if (!strncmp(o, pre[i], strlen(pre[i]))) {
      *kind = i;
      return o + strlen(pre[i]);
    }
  *kind = 0;
  return o;
}

/* The column outputs of want from the CSV csv into out; 0, or 1 with why in err. */
static int read_columns(const char *csv, json_t *want, json_t *out, char *err, size_t errsize) {
  size_t nw = json_array_size(want), i;
  int *col = calloc(nw + 1, sizeof *col), *kind = calloc(nw + 1, sizeof *kind);
  double *acc = calloc(nw + 1, sizeof *acc);
  int rc = 1, ncol_out = 0;
  FILE *f = NULL;
  char *line = NULL;
  size_t cap = 0;
  if (!col || !kind || !acc) {
    snprintf(err, errsize, "out of memory reading %s", csv);
    goto done;
  }
  for (i = 0; i < nw; i++) {
    col[i] = -2; /* not a column output */
    const char *o = json_string_value(json_array_get(want, i));
    if (strncmp(o, "check.", 6)) col[i] = -1, ncol_out++;
  }
  if (!ncol_out) {
    rc = 0;
    goto done;
  }
  f = fopen(csv, "r");
  if (!f || getline(&line, &cap, f) < 0) {
    snprintf(err, errsize, "%s: no header to read the outputs from", csv);
    goto done;
  }
  chomp(line);
  int c = 0;
  for (char *tok = line, *next; tok; tok = next, c++) {
    next = strchr(tok, ',');
    if (next) *next++ = '\0';
    for (i = 0; i < nw; i++) {
      if (col[i] != -1) continue;
      int k;
      if (!strcmp(column_output(json_string_value(json_array_get(want, i)), &k), tok)) col[i] = c, kind[i] = k;
    }
  }
  for (i = 0; i < nw; i++)
    if (col[i] == -1) {
      int k;
      snprintf(err, errsize, "output '%s': no column '%s' in %s", json_string_value(json_array_get(want, i)),
               column_output(json_string_value(json_array_get(want, i)), &k), csv);
      goto done;
    }
  long rows = 0;
  while (getline(&line, &cap, f) >= 0) {
    c = 0;
    for (char *tok = line, *next; tok; tok = next, c++) {
      next = strchr(tok, ',');
      if (next) *next++ = '\0';
      for (i = 0; i < nw; i++) {
        if (col[i] != c) continue;
        double x = strtod(tok, NULL);
        if (kind[i] == 0 || rows == 0) acc[i] = kind[i] == 3 ? fabs(x) : x;
        else if (kind[i] == 1) acc[i] = fmin(acc[i], x);
        else if (kind[i] == 2) acc[i] = fmax(acc[i], x);
        else acc[i] = fmax(acc[i], fabs(x));
      }
    }
    rows++;
  }
  if (!rows) {
    snprintf(err, errsize, "%s: no rows to read the outputs from", csv);
    goto done;
  }
  for (i = 0; i < nw; i++) {
    if (col[i] < 0) continue;
    char t[40];
    json_object_set_new(out, json_string_value(json_array_get(want, i)), json_string(sw_number_text(t, sizeof t, acc[i])));
  }
  rc = 0;
done:
  if (f) fclose(f);
  free(line);
  free(col);
  free(kind);
  free(acc);
  return rc;
}

/* 1 if an output of the case needs `kanesim check`. */
static int needs_check(json_t *want) {
  size_t i;
  json_t *w;
  json_array_foreach(want, i, w) if (!strncmp(json_string_value(w), "check.", 6)) return 1;
  return 0;
}

/* `kanesim check SCENE` into casedir/check.txt (stderr check.err), its KEY=value lines
 * asked for by want into out as check.KEY; 0, or 1 with why in err. */
static int run_check(char *exe, char *scene, const char *casedir, double timeout, json_t *want, json_t *out,
                     char *err, size_t errsize) {
  char *av[] = {exe, "check", scene, NULL};
  char co[PATH_MAX], ce[PATH_MAX];
  int status = -1, start_errno = 0, timed_out = 0;
  if (sw_path(co, sizeof co, "%s/check.txt", casedir) || sw_path(ce, sizeof ce, "%s/check.err", casedir)) {
    snprintf(err, errsize, "check: a path too long");
    return 1;
  }
  if (sw_spawn_wait(av, co, ce, timeout, &status, &start_errno, &timed_out, NULL)) {
    snprintf(err, errsize, "cannot run %s check: %s", exe, strerror(start_errno));
    return 1;
  }
  if (status != 0 || timed_out) {
    json_t *none = json_object();
    stderr_info si = {none, err, errsize, 0};
    each_line(ce, stderr_line, &si);
    json_decref(none);
    if (!*err) snprintf(err, errsize, timed_out ? "check: timed out" : "check: exit status %d", status);
    return 1;
  }
  check_info ci = {want, out};
  each_line(co, check_line, &ci);
  return 0;
}

/* Run one case (sweep_case.h). */
int sw_case_run(const char *casedir) {
  char p[PATH_MAX], msg[PATH_MAX + 256], exe[PATH_MAX], scene[PATH_MAX + 64], out[PATH_MAX], errf[PATH_MAX];
  if (sw_path(p, sizeof p, "%s/case.json", casedir) || sw_self_exe(exe, sizeof exe)) return 2;
  json_t *c = sw_read_json(p, msg, sizeof msg);
  if (!c) return ks_cli_error("sweep: %s", msg) + 1;
  const char *sc = json_string_value(json_object_get(c, "scene"));
  json_t *args = json_object_get(c, "args"), *want = json_object_get(c, "outputs");
  if (!sc || !json_is_array(args) || !json_is_array(want) || json_array_size(args) > MAX_ARGS) {
    json_decref(c);
    return ks_cli_error("sweep: %s: not a case written by kanesim sweep", p) + 1;
  }
  double timeout = json_number_value(json_object_get(c, "timeout"));
  if (sc[0] == '/' || !strncmp(sc, "gen:", 4))
    snprintf(scene, sizeof scene, "%s", sc);
  else if (sw_path(scene, sizeof scene, "%s/%s", casedir, sc)) return 2;
  json_t *res = json_object(), *stats = json_object(), *outputs = json_object();
  char err[8192] = "";
  long warnings = 0;
  int status = -1, start_errno = 0, timed_out = 0;
  struct rusage ru;
  memset(&ru, 0, sizeof ru);
  char *av[MAX_ARGS + 16];
  int n = 0;
  av[n++] = exe;
  av[n++] = "run";
  av[n++] = scene;
  size_t i;
  json_t *a;
  json_array_foreach(args, i, a) av[n++] = (char *)json_string_value(a);
  if (sw_path(out, sizeof out, "%s/out.csv", casedir) || sw_path(errf, sizeof errf, "%s/run.err", casedir)) return 2;
  av[n++] = "--stats";
  av[n++] = "--no-progress";
  av[n++] = "-o";
  av[n++] = out;
  av[n] = NULL;
  double t0 = sw_now_s();
  int spawn_failed = sw_spawn_wait(av, "/dev/null", errf, timeout, &status, &start_errno, &timed_out, &ru);
  double elapsed = sw_now_s() - t0;
  if (spawn_failed)
    snprintf(err, sizeof err, "cannot run %s: %s", exe, strerror(start_errno));
  else {
    stderr_info si = {stats, err, sizeof err, 0};
    each_line(errf, stderr_line, &si);
    warnings = si.warnings;
  }
  if (!spawn_failed && timed_out)
    snprintf(err, sizeof err, "timed out after %g s (the spec's timeout)", timeout);
  else if (!spawn_failed && status != 0 && !*err)
    snprintf(err, sizeof err, status > 128 ? "killed by signal %d" : "exit status %d", status > 128 ? status - 128 : status);
  int ok = !spawn_failed && status == 0 && !timed_out;
  if (ok && read_columns(out, want, outputs, err, sizeof err)) ok = 0;
  if (ok && needs_check(want) && run_check(exe, scene, casedir, timeout, want, outputs, err, sizeof err)) ok = 0;
  json_object_set_new(res, "case", json_incref(json_object_get(c, "case")));
  json_object_set_new(res, "status", json_string(ok ? "ok" : "failed"));
  json_object_set_new(res, "exit", json_integer(status));
  json_object_set_new(res, "error", json_string(ok ? "" : err));
  json_object_set_new(res, "elapsed_s", json_real(elapsed));
  json_object_set_new(res, "max_rss_kb", json_integer((json_int_t)ru.ru_maxrss));
  json_object_set_new(res, "warnings", json_integer(warnings));
  json_object_set_new(res, "stats", stats);
  json_object_set_new(res, "outputs", outputs);
  int rc = sw_path(p, sizeof p, "%s/result.json", casedir) || sw_write_json(p, res) ? 2 : ok ? 0 : 1;
  if (rc == 1) ks_cli_error("sweep: case %s failed: %s", strrchr(casedir, '/') ? strrchr(casedir, '/') + 1 : casedir, err);
  json_decref(res);
  json_decref(c);
  return rc;
}
