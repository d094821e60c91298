/* Small helpers shared by the dynamics tests: a CHECK macro that counts
 * failures, and a run of a scene through the public API (load, compile,
 * simulate, read output columns by name). Header-only, static functions. */
#ifndef KANESIM_TESTUTIL_H
#define KANESIM_TESTUTIL_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"

/* Helpers are static; not every test uses every one. */
#define TU_FN static __attribute__((unused))

static int tu_failures = 0;

/* Record a failure (with a printf-style explanation) when cond is false. */
#define CHECK(cond, ...)                                                  \
  do {                                                                    \
    if (!(cond)) {                                                        \
      tu_failures++;                                                      \
      fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);     \
      fprintf(stderr, __VA_ARGS__);                                       \
      fputc('\n', stderr);                                                \
    }                                                                     \
  } while (0)

/* A scene being simulated. */
typedef struct {
  ks_scene *scene;
  ks_model *model;
  ks_sim *sim;
  double *row; /* the current output row */
  int ncol;
} tu_run;

/* Load a scene (JSON text, or a file when is_path), compile, create the simulation
 * and compute the row at t = 0. Returns 0, or prints why and returns -1. */
TU_FN int tu_open(tu_run *r, const char *text_or_path, int is_path, const ks_sim_options *o) {
  ks_error err = {0};
  memset(r, 0, sizeof *r);
  int rc = is_path ? ks_scene_load_file(text_or_path, &r->scene, &err)
                   : ks_scene_load_string(text_or_path, "<test>", &r->scene, &err);
  if (!rc) rc = ks_model_compile(r->scene, &r->model, &err);
  if (!rc) rc = ks_sim_create(r->model, o, &r->sim, &err);
  if (rc) {
    fprintf(stderr, "tu_open: %s\n", err.text);
    tu_failures++;
    return -1;
  }
  r->ncol = ks_sim_ncolumns(r->sim);
  r->row = calloc((size_t)r->ncol, sizeof(double));
  if (ks_sim_output_row(r->sim, r->row, &err)) {
    fprintf(stderr, "tu_open: %s\n", err.text);
    tu_failures++;
    return -1;
  }
  return 0;
}

/* Column index of name; a missing column is a test failure (returns 0, the time). */
TU_FN int tu_col(const tu_run *r, const char *name) {
  for (int i = 0; i < r->ncol; i++)
    if (!strcmp(ks_sim_column_name(r->sim, i), name)) return i;
  fprintf(stderr, "FAIL: no output column '%s'\n", name);
  tu_failures++;
  return 0;
}

/* Value of a column in the current row. */
TU_FN double tu_get(const tu_run *r, const char *name) { return r->row[tu_col(r, name)]; }

/* Advance to t and compute the row there. Returns 0 or -1 (after printing). */
TU_FN int tu_advance(tu_run *r, double t) {
  ks_error err = {0};
  if (ks_sim_advance(r->sim, t, &err) || ks_sim_output_row(r->sim, r->row, &err)) {
    fprintf(stderr, "tu_advance: %s\n", err.text);
    tu_failures++;
    return -1;
  }
  return 0;
}

/* Free everything. */
TU_FN void tu_close(tu_run *r) {
  ks_sim_free(&r->sim);
  ks_model_free(&r->model);
  ks_scene_free(&r->scene);
  free(r->row);
  memset(r, 0, sizeof *r);
}

/* Options with the given tolerances (reactions on). */
TU_FN ks_sim_options tu_options(double rtol, double atol) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = rtol;
  o.atol = atol;
  o.reactions = 1;
  o.formulation = KS_FORMULATION_MAXIMAL; /* these tests are of the maximal path unless they say */
  return o;
}

/* malloc'd printf (aborts when out of memory). */
TU_FN __attribute__((format(printf, 1, 2))) char *tu_strf(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  char *s = malloc((size_t)n + 1);
  if (!s) abort();
  va_start(ap, fmt);
  vsnprintf(s, (size_t)n + 1, fmt, ap);
  va_end(ap);
  return s;
}

/* A whole file, NUL-terminated (caller frees); NULL when it cannot be opened
 * or memory runs out; empty when it cannot be read whole. */
TU_FN char *tu_slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *buf = malloc((size_t)n + 1);
  if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) n = 0;
  if (buf) buf[n] = 0;
  fclose(f);
  return buf;
}

/* A compiled model of a scene (JSON text, or a file when is_path). Returns 0,
 * or prints why, counts a failure and returns -1 (*sc, *m NULL then). */
TU_FN int tu_model_open(const char *text_or_path, int is_path, ks_scene **sc, ks_model **m) {
  ks_error err = {0};
  *sc = NULL;
  *m = NULL;
  int rc = is_path ? ks_scene_load_file(text_or_path, sc, &err) : ks_scene_load_string(text_or_path, "<test>", sc, &err);
  if (!rc) rc = ks_model_compile(*sc, m, &err);
  if (rc) {
    fprintf(stderr, "tu_model_open: %s\n", err.text);
    tu_failures++;
    ks_model_free(m);
    ks_scene_free(sc);
    return -1;
  }
  return 0;
}

/* Solve the n x n system A x = b in place by Gaussian elimination with partial pivoting
 * (A row-major, destroyed). Returns 0, or -1 if singular. */
TU_FN int tu_gauss_solve(double *A, double *b, int n) {
  for (int k = 0; k < n; k++) {
    int p = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
    if (A[p * n + k] == 0) return -1;
    if (p != k) {
      for (int j = 0; j < n; j++) {
        double t = A[k * n + j];
        A[k * n + j] = A[p * n + j];
        A[p * n + j] = t;
      }
      double t = b[k];
      b[k] = b[p];
      b[p] = t;
    }
    for (int i = k + 1; i < n; i++) {
      double f = A[i * n + k] / A[k * n + k];
      for (int j = k; j < n; j++) A[i * n + j] -= f * A[k * n + j];
      b[i] -= f * b[k];
    }
  }
  for (int k = n - 1; k >= 0; k--) {
    for (int j = k + 1; j < n; j++) b[k] -= A[k * n + j] * b[j];
    b[k] /= A[k * n + k];
  }
  return 0;
}

/* The backward error of z for the dense n x n system K z = b (row-major K):
 * ‖K z − b‖∞ / (‖K‖∞ ‖z‖∞ + ‖b‖∞). */
TU_FN double tu_backward_error(const double *K, const double *z, const double *b, int n) {
  double r = 0, nk = 0, nz = 0, nb = 0;
  for (int i = 0; i < n; i++) {
    double s = -b[i], row = 0;
    for (int k = 0; k < n; k++) {
      s += K[i * n + k] * z[k];
      row += fabs(K[i * n + k]);
    }
    r = fmax(r, fabs(s));
    nk = fmax(nk, row);
    nz = fmax(nz, fabs(z[i]));
    nb = fmax(nb, fabs(b[i]));
  }
  return r / (nk * nz + nb);
}

/* The text of a scene generator (kanesim gen KIND: chain, tree (a depth, b
 * branching), ladder, fourbars, rope, ropeladder; a = n otherwise), malloc'd; NULL on failure. */
TU_FN char *tu_gen_text(const char *kind, long a, long b) {
  FILE *f = tmpfile();
  if (!f) return NULL;
  int rc = !strcmp(kind, "chain")      ? ks_gen_chain_write(f, a)
           : !strcmp(kind, "tree")     ? ks_gen_tree_write(f, a, b)
           : !strcmp(kind, "ladder")   ? ks_gen_ladder_write(f, a)
           : !strcmp(kind, "fourbars") ? ks_gen_fourbars_write(f, a)
           : !strcmp(kind, "rope")     ? ks_gen_rope_write(f, a)
           : !strcmp(kind, "ropeladder") ? ks_gen_ropeladder_write(f, a)
                                       : -1;
  long n = rc ? -1 : ftell(f);
  char *buf = n >= 0 ? malloc((size_t)n + 1) : NULL;
  rewind(f);
  if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
    free(buf);
    buf = NULL;
  }
  if (buf) buf[n] = 0;
  fclose(f);
  return buf;
}

#ifdef KANESIM_PLANAR_ROWS_H
/* With engine/planar/planar_rows.h included first: a compiled planar scene
 * and its planar model (ks_pmodel), for the planar module tests. */
typedef struct {
  ks_scene *sc;
  ks_model *m;
  ks_pmodel p;
  char name[64]; /* the file's name, for messages */
} tu_planar;

/* Open the planar scene file at path. Returns 0, or prints why, counts a
 * failure and returns -1 (tu_planar_close frees what was made). */
TU_FN int tu_planar_open(tu_planar *s, const char *path) {
  memset(s, 0, sizeof *s);
  const char *base = strrchr(path, '/');
  snprintf(s->name, sizeof s->name, "%s", base ? base + 1 : path);
  if (tu_model_open(path, 1, &s->sc, &s->m)) return -1;
  ks_plane pl;
  char why[256];
  if (!ks_planar_detect(s->m, &pl, why, sizeof why)) {
    fprintf(stderr, "FAIL: %s is not planar: %s\n", s->name, why);
    tu_failures++;
    return -1;
  }
  if (ks_pmodel_init(&s->p, s->m, &pl)) {
    fprintf(stderr, "FAIL: %s: ks_pmodel_init\n", s->name);
    tu_failures++;
    return -1;
  }
  return 0;
}

/* Free a tu_planar (also after a failed open). */
TU_FN void tu_planar_close(tu_planar *s) {
  ks_pmodel_free(&s->p);
  ks_model_free(&s->m);
  ks_scene_free(&s->sc);
}
#endif

/* Exit status of a test program. */
TU_FN int tu_result(const char *name) {
  if (tu_failures) fprintf(stderr, "%s: %d failure(s)\n", name, tu_failures);
  else printf("%s: ok\n", name);
  return tu_failures ? 1 : 0;
}

#endif
