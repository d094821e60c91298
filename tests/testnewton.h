/* The 3-D maximal engine's Newton matrix of a scene, for the linear-solver
 * tests (test_klu_solver, test_split_solver): a generator's scene as text,
 * the model, engine and Newton-matrix pattern in a SUNMatrix, and values at
 * a random state. Header-only, static functions; random numbers from
 * testrand.h. */
#ifndef KANESIM_TESTNEWTON_H
#define KANESIM_TESTNEWTON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "model/maximal.h"
#include "engine/maximal/newton_analytic.h"
#include "engine/maximal/newton_matrix.h"
#include "testrand.h"
#include "testutil.h"

/* A scene's Newton-matrix set-up. */
typedef struct {
  ks_scene *s;
  ks_model *m;
  ks_maximal e;
  ks_newton_matrix nm;
  SUNContext ctx;
  SUNMatrix A; /* the pattern of nm, values from tu_newton_fill */
  int64_t ny;
} tu_newton;

/* A generator's scene as text (write(f, n) into memory; caller frees), or NULL. */
static __attribute__((unused)) char *tu_generated(int (*write)(FILE *, long), long n) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return NULL;
  int rc = write(f, n);
  fclose(f);
  if (rc) {
    free(text);
    return NULL;
  }
  return text;
}

/* Load json (label in messages), compile, build the engine and the Newton
 * pattern into t->A. 0, or -1 after a recorded failure (t then holds nothing). */
static __attribute__((unused)) int tu_newton_open(tu_newton *t, const char *label, const char *json) {
  memset(t, 0, sizeof *t);
  ks_error err = {0};
  int rc = ks_scene_load_string(json, label, &t->s, &err);
  if (!rc) rc = ks_model_compile(t->s, &t->m, &err);
  CHECK(!rc, "%s: %s", label, err.text);
  if (rc) {
    ks_scene_free(&t->s);
    return -1;
  }
  CHECK(!ks_maximal_init(&t->e, t->m) && !ks_newton_matrix_init(&t->nm, &t->e), "%s: engine", label);
  SUNContext_Create(NULL, &t->ctx);
  int64_t ny = t->ny = t->e.ny;
  t->A = SUNSparseMatrix(ny, ny, t->nm.A.nnz, CSC_MAT, t->ctx);
  memcpy(SUNSparseMatrix_IndexPointers(t->A), t->nm.A.colptr, sizeof(int64_t) * (size_t)(ny + 1));
  memcpy(SUNSparseMatrix_IndexValues(t->A), t->nm.A.rowind, sizeof(int64_t) * (size_t)t->nm.A.nnz);
  return 0;
}

/* Newton-matrix values into t->A at the initial state, coordinates moved by up
 * to scale, speeds and multipliers random (tu_rnd), for c_j = cj. */
static __attribute__((unused)) void tu_newton_fill(tu_newton *t, double cj, double scale) {
  int64_t ny = t->ny;
  double *y = calloc((size_t)ny, sizeof(double)), *yp = calloc((size_t)ny, sizeof(double));
  memcpy(y, t->m->q0, sizeof(double) * (size_t)t->m->nq);
  for (int64_t i = 0; i < t->m->nq; i++) y[i] += scale * tu_rnd();
  for (int64_t i = t->e.off_v; i < ny; i++) y[i] = tu_rnd();
  ks_newton_matrix_fill_analytic(&t->nm, &t->e, 0.0, cj, y, yp, SUNSparseMatrix_Data(t->A));
  free(y);
  free(yp);
}

/* Free what tu_newton_open built. */
static __attribute__((unused)) void tu_newton_close(tu_newton *t) {
  if (t->A) SUNMatDestroy(t->A);
  if (t->ctx) SUNContext_Free(&t->ctx);
  ks_newton_matrix_free(&t->nm);
  ks_maximal_free(&t->e);
  ks_model_free(&t->m);
  ks_scene_free(&t->s);
}

#endif
