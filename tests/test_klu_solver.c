/* ks_klu_solver (lib/src/klu_solver.c) on both of KLU's index widths: on real
 * Newton matrices of the 3-D maximal engine (a chain, a ladder with loops, a
 * rope of spherical joints), for every ordering (COLAMD on the pattern;
 * METIS, AMD and natural as given body orders; METIS on the pattern through
 * the callback), a factorisation and a refactorisation with other values on
 * the 32-bit path (the default) and on the 64-bit one (forced by
 * KS_KLU_INT32_LIMIT=1) give bitwise the same solutions and the same number of
 * entries in L + U: the same orderings and pivots, so the same arithmetic.
 * Backward errors are printed beside (not a bound: the orderings' own test is
 * test_ordering).
 *
 *   test_klu_solver widths */
#define _POSIX_C_SOURCE 200809L /* open_memstream, setenv */
#include "testutil.h"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "klu_solver.h"
#include "maximal.h"
#include "newton_analytic.h"
#include "newton_matrix.h"
#include "ordering.h"

static unsigned long long rng = 0x9E3779B97F4A7C15ULL;

/* Uniform in [-1, 1) (xorshift). */
static double rnd(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 4503599627370496.0 - 1.0;
}

/* A generator's scene as text (write(f, n) into memory). */
static char *generated(int (*write)(FILE *, long), long n) {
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

/* Newton-matrix values at the initial state, coordinates moved by up to scale,
 * speeds and multipliers random, for c_j = cj. */
static void fill_matrix(ks_newton_matrix *nm, ks_maximal *e, const ks_model *m, double cj, double scale,
                        SUNMatrix A) {
  int64_t ny = e->ny;
  double *y = calloc((size_t)ny, sizeof(double)), *yp = calloc((size_t)ny, sizeof(double));
  memcpy(y, m->q0, sizeof(double) * (size_t)m->nq);
  for (int64_t i = 0; i < m->nq; i++) y[i] += scale * rnd();
  for (int64_t i = e->off_v; i < ny; i++) y[i] = rnd();
  ks_newton_matrix_fill_analytic(nm, e, 0.0, cj, y, yp, SUNSparseMatrix_Data(A));
  free(y);
  free(yp);
}

/* Two setups and solves (factor, then refactor at other values) of one
 * ordering with the index width that KS_KLU_INT32_LIMIT gives; x (2 x ny) the
 * solutions, c the counters. 0 or -1. */
static int run_width(SUNContext ctx, ks_newton_matrix *nm, ks_maximal *e, const ks_model *m, SUNMatrix A,
                     const ks_ordering_choice *choice, int wide, double *x, ks_klu_counts *c) {
  if (wide) setenv("KS_KLU_INT32_LIMIT", "1", 1);
  else unsetenv("KS_KLU_INT32_LIMIT");
  int64_t ny = e->ny;
  SUNLinearSolver LS = ks_klu_solver_new(ctx, ny, ks_ordering_configure_klu, (void *)choice);
  N_Vector b = N_VNew_Serial(ny, ctx), xv = N_VNew_Serial(ny, ctx);
  int rc = LS && b && xv ? 0 : -1;
  rng = 0x9E3779B97F4A7C15ULL; /* the same values for both widths */
  for (int round = 0; round < 2 && !rc; round++) {
    fill_matrix(nm, e, m, round ? 3e4 : 50.0, round ? 1e-3 : 0.0, A);
    double *bb = N_VGetArrayPointer(b);
    for (int64_t i = 0; i < ny; i++) bb[i] = rnd();
    rc = SUNLinSolSetup(LS, A) || SUNLinSolSolve(LS, A, xv, b, 0.0) ? -1 : 0;
    if (!rc) memcpy(x + round * ny, N_VGetArrayPointer(xv), sizeof(double) * (size_t)ny);
  }
  if (LS) ks_klu_solver_counts(LS, c);
  unsetenv("KS_KLU_INT32_LIMIT");
  if (xv) N_VDestroy(xv);
  if (b) N_VDestroy(b);
  if (LS) SUNLinSolFree(LS);
  return rc;
}

/* Both widths for every ordering on one scene (JSON text). */
static void check_scene(const char *label, const char *json) {
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  int rc = ks_scene_load_string(json, label, &s, &err);
  if (!rc) rc = ks_model_compile(s, &m, &err);
  CHECK(!rc, "%s: %s", label, err.text);
  if (rc) {
    ks_scene_free(&s);
    return;
  }
  ks_maximal e;
  ks_newton_matrix nm;
  CHECK(!ks_maximal_init(&e, m) && !ks_newton_matrix_init(&nm, &e), "%s: engine", label);
  SUNContext ctx;
  SUNContext_Create(NULL, &ctx);
  int64_t ny = e.ny;
  SUNMatrix A = SUNSparseMatrix(ny, ny, nm.A.nnz, CSC_MAT, ctx);
  memcpy(SUNSparseMatrix_IndexPointers(A), nm.A.colptr, sizeof(int64_t) * (size_t)(ny + 1));
  memcpy(SUNSparseMatrix_IndexValues(A), nm.A.rowind, sizeof(int64_t) * (size_t)nm.A.nnz);
  double *x32 = malloc(sizeof(double) * 2 * (size_t)ny), *x64 = malloc(sizeof(double) * 2 * (size_t)ny);
  /* pattern level: COLAMD, METIS (callback); body level: METIS, AMD, natural (given orders) */
  static const struct { int ordering, body; } cases[] = {
      {KS_ORDER_COLAMD, 0}, {KS_ORDER_METIS, 0}, {KS_ORDER_METIS, 1}, {KS_ORDER_AMD, 1}, {KS_ORDER_NATURAL, 1}};
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    ks_matrix_order o = {0};
    if (cases[k].body) CHECK(!ks_newton_order_init(&o, &e, cases[k].ordering), "%s: order", label);
    ks_ordering_choice choice = {cases[k].ordering, cases[k].body ? &o : NULL};
    ks_klu_counts c32 = {0}, c64 = {0};
    int ok = !run_width(ctx, &nm, &e, m, A, &choice, 0, x32, &c32) &&
             !run_width(ctx, &nm, &e, m, A, &choice, 1, x64, &c64);
    const char *name = ks_ordering_name(cases[k].ordering);
    const char *level = cases[k].body ? "bodies" : "pattern";
    CHECK(ok, "%s %s (%s): setup/solve", label, name, level);
    if (ok) {
      int same = !memcmp(x32, x64, sizeof(double) * 2 * (size_t)ny);
      printf("%-12s %-7s (%-7s): n %lld, L + U %lld / %lld entries (32 / 64-bit), factors %ld + %ld, "
             "refactors %ld + %ld, solutions %s\n",
             label, name, level, (long long)ny, (long long)c32.lu_nnz, (long long)c64.lu_nnz, c32.factors,
             c64.factors, c32.refactors, c64.refactors, same ? "bitwise equal" : "DIFFER");
      CHECK(c32.index_bits == 32 && c64.index_bits == 64, "%s %s: index widths %d and %d", label, name,
            c32.index_bits, c64.index_bits);
      CHECK(same, "%s %s (%s): 32- and 64-bit solutions differ", label, name, level);
      CHECK(c32.lu_nnz == c64.lu_nnz && c32.factors == c64.factors && c32.refactors == c64.refactors,
            "%s %s: counts differ", label, name);
    }
    ks_matrix_order_free(&o);
  }
  free(x32);
  free(x64);
  SUNMatDestroy(A);
  SUNContext_Free(&ctx);
  ks_newton_matrix_free(&nm);
  ks_maximal_free(&e);
  ks_model_free(&m);
  ks_scene_free(&s);
}

int main(int argc, char **argv) {
  if (argc < 2 || strcmp(argv[1], "widths")) return 2;
  static const struct {
    const char *label;
    int (*write)(FILE *, long);
    long n;
  } scenes[] = {{"chain 30", ks_gen_chain_write, 30}, {"ladder 12", ks_gen_ladder_write, 12},
                {"rope 20", ks_gen_rope_write, 20}};
  for (size_t k = 0; k < sizeof scenes / sizeof scenes[0]; k++) {
    char *json = generated(scenes[k].write, scenes[k].n);
    CHECK(json != NULL, "%s: scene", scenes[k].label);
    if (json) check_scene(scenes[k].label, json);
    free(json);
  }
  return tu_result("klu_solver widths");
}
