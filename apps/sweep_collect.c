/* The summary table of a sweep (sweep_collect.h). */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include "sweep_collect.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "sweep_case.h"
#include "sweep_h5.h"
#include "sweep_io.h"

/* Write one CSV field: as it is, or quoted (RFC 4180) when it holds a comma, quote or line break. */
static void csv_field(FILE *f, const char *s, int first) {
  if (!first) fputc(',', f);
  if (!strpbrk(s, ",\"\n\r")) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (const char *c = s; *c; c++) {
    if (*c == '"') fputc('"', f);
    fputc(*c, f);
  }
  fputc('"', f);
}

/* The table (a list of rows, each a list of strings; the header first) as CSV into f. */
static void write_csv(FILE *f, json_t *table) {
  size_t r, c;
  json_t *row, *cell;
  json_array_foreach(table, r, row) {
    json_array_foreach(row, c, cell) csv_field(f, json_string_value(cell), c == 0);
    fputc('\n', f);
  }
}

/* A number as its shortest exact text (sw_number_text) in buf. */
static const char *num(char *buf, size_t n, double x) { return sw_number_text(buf, n, x); }

/* The stat names over every result, in the order they first appear. */
static json_t *stat_names(json_t *results) {
  json_t *names = json_array(), *seen = json_object();
  size_t i;
  json_t *r;
  json_array_foreach(results, i, r) {
    const char *k;
    json_t *v;
    json_object_foreach(json_object_get(r, "stats"), k, v) {
      if (json_object_get(seen, k)) continue;
      json_object_set_new(seen, k, json_true());
      json_array_append_new(names, json_string(k));
    }
  }
  json_decref(seen);
  return names;
}

/* The value of key k for one case as text (from case.json; "" if absent). */
static char *case_value(json_t *c, const char *k) {
  json_t *v = json_object_get(json_object_get(c, "values"), k);
  return v ? sw_value_text(v) : strdup("");
}

/* Append text (NULL: "") to row. */
static void add(json_t *row, const char *text) { json_array_append_new(row, json_string(text ? text : "")); }

/* The table of the cases: a list of rows of strings, the header first (sweep_collect.h's columns). */
static json_t *build_table(const sw_spec *sp, json_t *cases, json_t *results) {
  json_t *stats = stat_names(results), *table = json_array(), *h = json_array();
  json_array_append_new(table, h);
  static const char *const fixed[] = {"case", "status", "error", "elapsed_s", "max_rss_mb", "step_s", "warnings"};
  for (int i = 0; i < 3; i++) add(h, fixed[i]);
  for (int j = 0; j < sp->nkey; j++) add(h, sp->keys[j].path);
  for (int i = 3; i < 7; i++) add(h, fixed[i]);
  size_t i;
  json_t *s;
  json_array_foreach(stats, i, s) {
    char name[300];
    snprintf(name, sizeof name, "stat.%s", json_string_value(s));
    add(h, name);
  }
  for (int o = 0; o < sp->noutput; o++) add(h, sp->outputs[o]);
  for (long k = 0; k < sp->ncase; k++) {
    json_t *c = json_array_get(cases, (size_t)k), *r = json_array_get(results, (size_t)k), *row = json_array();
    json_array_append_new(table, row);
    char b[64];
    snprintf(b, sizeof b, "%ld", k);
    add(row, b);
    const char *status = json_string_value(json_object_get(r, "status"));
    add(row, status ? status : "missing");
    add(row, json_string_value(json_object_get(r, "error")));
    for (int j = 0; j < sp->nkey; j++) {
      char *t = case_value(c, sp->keys[j].path);
      add(row, t);
      free(t);
    }
    json_t *st = json_object_get(r, "stats");
    int have = json_object_get(r, "elapsed_s") != NULL;
    add(row, have ? num(b, sizeof b, json_number_value(json_object_get(r, "elapsed_s"))) : "");
    add(row, have ? num(b, sizeof b, json_number_value(json_object_get(r, "max_rss_kb")) / 1024.0) : "");
    const char *wall = json_string_value(json_object_get(st, "wall_s"));
    const char *steps = json_string_value(json_object_get(st, "steps"));
    double nsteps = steps ? strtod(steps, NULL) : 0;
    add(row, wall && nsteps > 0 ? num(b, sizeof b, strtod(wall, NULL) / nsteps) : "");
    add(row, have ? num(b, sizeof b, json_number_value(json_object_get(r, "warnings"))) : "");
    json_array_foreach(stats, i, s) add(row, json_string_value(json_object_get(st, json_string_value(s))));
    for (int o = 0; o < sp->noutput; o++)
      add(row, json_string_value(json_object_get(json_object_get(r, "outputs"), sp->outputs[o])));
  }
  json_decref(stats);
  return table;
}

/* Collect the table (sweep_collect.h). */
int sw_collect(const sw_spec *sp, const char *output) {
  if (sw_cases_check(sp)) return 1;
  json_t *cases = json_array(), *results = json_array();
  long failed = 0, missing = 0, first_bad = -1;
  char first_err[1024] = "";
  for (long k = 0; k < sp->ncase; k++) {
    char d[PATH_MAX], p[PATH_MAX + 16], msg[PATH_MAX + 128];
    if (sw_case_dir(sp, k, d, sizeof d) || sw_path(p, sizeof p, "%s/case.json", d)) return 1;
    json_t *c = sw_read_json(p, msg, sizeof msg);
    if (!c) {
      json_decref(cases);
      json_decref(results);
      return ks_cli_error("sweep: %s", msg);
    }
    json_array_append_new(cases, c);
    if (sw_path(p, sizeof p, "%s/result.json", d)) return 1;
    json_t *r = sw_read_json(p, msg, sizeof msg);
    if (!r) {
      r = json_object();
      json_object_set_new(r, "status", json_string("missing"));
      json_object_set_new(r, "error", json_string(access(p, F_OK) ? "no result.json (not run yet, or still running)" : msg));
    }
    const char *st = json_string_value(json_object_get(r, "status"));
    if (!st || strcmp(st, "ok")) {
      if (st && !strcmp(st, "missing")) missing++;
      else failed++;
      if (first_bad < 0) {
        first_bad = k;
        snprintf(first_err, sizeof first_err, "%s", json_string_value(json_object_get(r, "error")) ? json_string_value(json_object_get(r, "error")) : "");
      }
    }
    json_array_append_new(results, r);
  }
  json_t *table = build_table(sp, cases, results);
  json_decref(cases);
  json_decref(results);
  char path[PATH_MAX];
  int rc = output ? sw_path(path, sizeof path, "%s", output) : sw_path(path, sizeof path, "%s/summary.csv", sp->dir);
  const char *ext = strrchr(path, '.');
  if (!rc && ext && (!strcmp(ext, ".h5") || !strcmp(ext, ".hdf5"))) {
    char msg[PATH_MAX + 512];
    if (sw_h5_write_table(path, table, sp->file, msg, sizeof msg)) rc = ks_cli_error("%s", msg);
  } else if (!rc) {
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (f) write_csv(f, table);
    if (!f || fclose(f)) {
      free(text);
      json_decref(table);
      return ks_cli_error("sweep: out of memory");
    }
    if (!strcmp(path, "-")) {
      if (fwrite(text, 1, len, stdout) != len || fflush(stdout)) rc = ks_cli_write_failed("stdout", errno);
      snprintf(path, sizeof path, "stdout");
    } else {
      rc = sw_write_file(path, text, len);
    }
    free(text);
  }
  json_decref(table);
  if (rc) return 1;
  if (failed || missing)
    return ks_cli_error("sweep: %ld of %ld cases failed, %ld have no result (case %0*ld: %s); the table: %s", failed,
                        sp->ncase, missing, sw_case_width(sp->ncase), first_bad, first_err, path);
  if (output && !strcmp(output, "-")) return 0;
  printf("%s: %ld cases\n", path, sp->ncase);
  return 0;
}
