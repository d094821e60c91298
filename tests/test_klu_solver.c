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

#include "solver/klu_solver.h"
#include "solver/ordering.h"
#include "testnewton.h"

/* Two setups and solves (factor, then refactor at other values) of one
 * ordering with the index width that KS_KLU_INT32_LIMIT gives; x (2 x ny) the
 * solutions, c the counters. 0 or -1. */
static int run_width(tu_newton *t, const ks_ordering_choice *choice, int wide, double *x, ks_klu_counts *c) {
  if (wide) setenv("KS_KLU_INT32_LIMIT", "1", 1);
  else unsetenv("KS_KLU_INT32_LIMIT");
  int64_t ny = t->ny;
  SUNMatrix A = t->A;
  SUNLinearSolver LS = ks_klu_solver_new(t->ctx, ny, ks_ordering_configure_klu, (void *)choice);
  N_Vector b = N_VNew_Serial(ny, t->ctx), xv = N_VNew_Serial(ny, t->ctx);
  int rc = LS && b && xv ? 0 : -1;
  tu_rnd_seed(0x9E3779B97F4A7C15ULL); /* the same values for both widths */
  for (int round = 0; round < 2 && !rc; round++) {
    tu_newton_fill(t, round ? 3e4 : 50.0, round ? 1e-3 : 0.0);
    double *bb = N_VGetArrayPointer(b);
    for (int64_t i = 0; i < ny; i++) bb[i] = tu_rnd();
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
  tu_newton t;
  if (tu_newton_open(&t, label, json)) return;
  int64_t ny = t.ny;
  double *x32 = malloc(sizeof(double) * 2 * (size_t)ny), *x64 = malloc(sizeof(double) * 2 * (size_t)ny);
  /* pattern level: COLAMD, METIS (callback); body level: METIS, AMD, natural (given orders) */
  static const struct { int ordering, body; } cases[] = {
      {KS_ORDER_COLAMD, 0}, {KS_ORDER_METIS, 0}, {KS_ORDER_METIS, 1}, {KS_ORDER_AMD, 1}, {KS_ORDER_NATURAL, 1}};
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    ks_matrix_order o = {0};
    if (cases[k].body) CHECK(!ks_newton_order_init(&o, &t.e, cases[k].ordering), "%s: order", label);
    ks_ordering_choice choice = {cases[k].ordering, cases[k].body ? &o : NULL};
    ks_klu_counts c32 = {0}, c64 = {0};
    int ok = !run_width(&t, &choice, 0, x32, &c32) && !run_width(&t, &choice, 1, x64, &c64);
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
  tu_newton_close(&t);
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
    char *json = tu_generated(scenes[k].write, scenes[k].n);
    CHECK(json != NULL, "%s: scene", scenes[k].label);
    if (json) check_scene(scenes[k].label, json);
    free(json);
  }
  return tu_result("klu_solver widths");
}
