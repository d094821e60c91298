/* The split solver (lib/src/split_solver.c, split_plan.c) on real Newton
 * matrices of the 3-D maximal engine: chains, a rope of spherical joints, a
 * ladder (loops), a chain with a spring across the cut (a second separator body).
 * For each: the plan halves the unknowns with a small separator; setup and
 * solve on one and on two threads give bitwise the same solution; the
 * backward error |A x - b| / (|A| |x| + |b|) (infinity norms) is at
 * round-off level, as KLU's own on the whole matrix (printed beside); a
 * second setup with other values (a refactorisation) solves as well.
 *
 * Bound: 1e-14 (about 100 ε). A backward-stable sparse LU gives a few ε
 * times the pivot growth; KLU's own on these matrices measure 2e-20 .. 4e-17
 * (printed), the split solver's 1e-20 .. 3e-17; the Schur complement adds
 * the coupling products (tails of 20 - 80 terms) and the dense LU of S
 * (ns <= 90), each backward stable. A wrong block, sign or permutation gives
 * O(1e-3 .. 1).
 *
 * Case sim: whole runs of a 3-D chain of 40 rods and a planar chain of 120
 * (planar mode), 0.2 s, with one and two threads (the split solver forced on
 * by KS_SPLIT=1 at these sizes; vectors serial or OpenMP by KS_OMP_VECTORS,
 * parallel.h). With serial vectors nothing is reduced across threads and the
 * output rows are bitwise equal. With OpenMP vectors (dot products and norms
 * summed per thread) the joint coordinates and speeds differ by no more
 * than 10 x the run's own integration error (against a run at rtol / 100):
 * the rounding differs, IDA's error estimates and steps then differ a
 * little, and each run is only as good as its tolerance -- "within the
 * integration tolerance" of the issue; measured values are printed. A wrong
 * solve fails Newton or is off by far more.
 *
 *   test_split_solver solve|sim */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include "testutil.h"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "solver/klu_solver.h"
#include "engine/maximal/maximal_engine.h"
#include "solver/ordering.h"
#include "solver/parallel.h"
#include "solver/split_solver.h"
#include "testnewton.h"

/* Backward error of x for A x = b (CSC A), infinity norms. */
static double backward_error(SUNMatrix A, const double *x, const double *b) {
  int64_t n = SUNSparseMatrix_Columns(A), *cp = SUNSparseMatrix_IndexPointers(A),
          *ri = SUNSparseMatrix_IndexValues(A);
  const double *v = SUNSparseMatrix_Data(A);
  double *r = calloc((size_t)n, sizeof(double)), *rowsum = calloc((size_t)n, sizeof(double));
  double nx = 0, nb = 0, na = 0, nr = 0;
  for (int64_t j = 0; j < n; j++) {
    nx = fmax(nx, fabs(x[j]));
    nb = fmax(nb, fabs(b[j]));
    for (int64_t e = cp[j]; e < cp[j + 1]; e++) {
      r[ri[e]] += v[e] * x[j];
      rowsum[ri[e]] += fabs(v[e]);
    }
  }
  for (int64_t i = 0; i < n; i++) {
    nr = fmax(nr, fabs(r[i] - b[i]));
    na = fmax(na, rowsum[i]);
  }
  free(r);
  free(rowsum);
  return nr / (na * nx + nb);
}

/* Everything above on one scene (JSON text). */
static void check_scene(const char *label, const char *json, int max_separator_bodies) {
  tu_newton t;
  if (tu_newton_open(&t, label, json)) return;
  SUNContext ctx = t.ctx;
  SUNMatrix A = t.A;
  int64_t ny = t.ny;
  SUNLinearSolver split[2] = {ks_maximal_split_solver(ctx, &t.e, &t.nm.A, 1), ks_maximal_split_solver(ctx, &t.e, &t.nm.A, 2)};
  SUNLinearSolver klu = ks_klu_solver_new(ctx, ny, NULL, NULL);
  CHECK(split[0] && split[1] && klu, "%s: solvers", label);
  N_Vector b = N_VNew_Serial(ny, ctx), x[3] = {N_VNew_Serial(ny, ctx), N_VNew_Serial(ny, ctx), N_VNew_Serial(ny, ctx)};
  for (int round = 0; round < 2 && split[0] && split[1] && klu; round++) {
    tu_newton_fill(&t, round ? 3e4 : 50.0, round ? 1e-3 : 0.0);
    double *bb = N_VGetArrayPointer(b);
    for (int64_t i = 0; i < ny; i++) bb[i] = tu_rnd();
    int ok = 1;
    for (int k = 0; k < 2; k++) ok &= !SUNLinSolSetup(split[k], A) && !SUNLinSolSolve(split[k], A, x[k], b, 0.0);
    ok &= !SUNLinSolSetup(klu, A) && !SUNLinSolSolve(klu, A, x[2], b, 0.0);
    CHECK(ok, "%s round %d: setup/solve failed", label, round);
    if (!ok) break;
    double e1 = backward_error(A, N_VGetArrayPointer(x[0]), bb);
    double ek = backward_error(A, N_VGetArrayPointer(x[2]), bb);
    int same = !memcmp(N_VGetArrayPointer(x[0]), N_VGetArrayPointer(x[1]), sizeof(double) * (size_t)ny);
    int64_t ns, n0, n1;
    ks_split_solver_sizes(split[0], &ns, &n0, &n1);
    printf("%-22s round %d: n %lld = %lld + %lld + separator %lld; backward error split %.2e, KLU %.2e; "
           "threads 1 vs 2 bitwise %s\n",
           label, round, (long long)ny, (long long)n0, (long long)n1, (long long)ns, e1, ek, same ? "equal" : "DIFFER");
    CHECK(e1 < 1e-14, "%s round %d: backward error %.3g", label, round, e1);
    CHECK(same, "%s round %d: one and two threads differ", label, round);
    /* a separator body brings its 14 unknowns and the rows of its joints (10 per
     * revolute, up to 3 joints per body here): at most 44 per separator body */
    CHECK(n0 >= ny / 4 && n1 >= ny / 4 && ns <= 44 * max_separator_bodies,
          "%s: halves %lld, %lld, separator %lld (at most %d bodies expected)", label, (long long)n0,
          (long long)n1, (long long)ns, max_separator_bodies);
  }
  if (split[0]) {
    ks_klu_counts c;
    ks_klu_solver_counts(split[0], &c);
    CHECK(c.analyses == 1 && c.factors + c.refactors == 2 && c.solves == 2,
          "%s: counts analyses %ld factors %ld refactors %ld solves %ld", label, c.analyses, c.factors,
          c.refactors, c.solves);
  }
  for (int k = 0; k < 3; k++) N_VDestroy(x[k]);
  N_VDestroy(b);
  for (int k = 0; k < 2; k++)
    if (split[k]) SUNLinSolFree(split[k]);
  if (klu) SUNLinSolFree(klu);
  tu_newton_close(&t);
}

/* A chain of n rods with a spring from rod a to rod b (text). */
static char *chain_with_spring(long n, int a, int b) {
  char *base = tu_generated(ks_gen_chain_write, n);
  const char *empty = "\"forces\": []";
  char *at = base ? strstr(base, empty) : NULL;
  if (!at) {
    free(base);
    return NULL;
  }
  size_t head = (size_t)(at - base), len = strlen(base);
  char *text = malloc(len + 512);
  memcpy(text, base, head);
  int k = snprintf(text + head, 512,
                   "\"forces\": [{\"type\": \"spring\", \"body1\": \"rod%d\", \"body2\": \"rod%d\", "
                   "\"stiffness\": 50, \"damping\": 0.5, \"rest_length\": 2}]",
                   a, b);
  strcpy(text + head + k, at + strlen(empty));
  free(base);
  return text;
}

/* 1 when column name ends in ".q" or ".u" (joint coordinates and speeds). */
static int is_state_column(const char *name) {
  size_t n = strlen(name);
  return n > 2 && name[n - 2] == '.' && (name[n - 1] == 'q' || name[n - 1] == 'u');
}

/* Runs of one scene: 1 thread; 2 threads with the split solver only (serial
 * vectors); 2 threads with OpenMP vectors too; 1 thread at rtol / 100 (the
 * reference). The first two must agree bitwise, the third within the
 * integration error. */
static void compare_threads(const char *label, const char *json, int no_planar, double t_end, double rtol) {
  tu_run r[4];
  int ok = 1;
  for (int k = 0; k < 4 && ok; k++) {
    double rt = k == 3 ? rtol / 100 : rtol;
    ks_sim_options o = tu_options(rt, rt / 100);
    o.threads = k == 1 || k == 2 ? 2 : 1;
    o.no_planar = no_planar;
    o.t_stop = t_end;
    setenv("KS_OMP_VECTORS", k == 2 ? "1" : "0", 1);
    ok = !tu_open(&r[k], json, 0, &o) && !tu_advance(&r[k], t_end);
  }
  unsetenv("KS_OMP_VECTORS");
  CHECK(ok, "%s: runs", label);
  if (!ok) return;
  ks_sim_stats st[3];
  for (int k = 0; k < 3; k++) ks_sim_get_stats(r[k].sim, &st[k]);
  int bitwise = r[0].ncol == r[1].ncol && !memcmp(r[0].row, r[1].row, sizeof(double) * (size_t)r[0].ncol);
  double dmax = 0, emax = 0;
  int at = 0;
  for (int i = 1; i < r[0].ncol; i++) {
    if (!is_state_column(ks_sim_column_name(r[0].sim, i))) continue;
    double d = fabs(r[0].row[i] - r[2].row[i]), e = fabs(r[0].row[i] - r[3].row[i]);
    if (d > dmax || d != d) dmax = d, at = i;
    if (e > emax) emax = e;
  }
  printf("%-18s t = %g, rtol %g: steps %ld / %ld / %ld (1 thread / 2 split / 2 split + OpenMP vectors); "
         "1 vs 2 split: %s; joint coordinates and speeds, 1 vs 2 with OpenMP vectors: %.2e (in %s), "
         "integration error (against rtol / 100): %.2e\n",
         label, t_end, rtol, st[0].steps, st[1].steps, st[2].steps, bitwise ? "bitwise equal" : "DIFFER", dmax,
         ks_sim_column_name(r[0].sim, at), emax);
  CHECK(bitwise, "%s: 1 thread and 2 threads (split solver, serial vectors) differ", label);
  CHECK(dmax <= 10 * emax + 1e-12, "%s: threads 1 and 2 differ by %.3g in %s (integration error %.3g)", label,
        dmax, ks_sim_column_name(r[0].sim, at), emax);
  for (int k = 0; k < 4; k++) tu_close(&r[k]);
}

int main(int argc, char **argv) {
  tu_rnd_seed(0x2545F4914F6CDD1DULL); /* the sequence these tests were written with */
  if (argc >= 2 && !strcmp(argv[1], "sim")) {
    setenv("KS_SPLIT", "1", 1);
    char *chain = tu_generated(ks_gen_chain_write, 40), *planar = tu_generated(ks_gen_chain_write, 120);
    for (int k = 0; k < 2; k++) {
      double rtol = k ? 1e-8 : 1e-5;
      if (chain) compare_threads("3-D chain 40", chain, 1, 0.2, rtol);
      if (planar) compare_threads("planar chain 120", planar, 0, 0.2, rtol);
    }
    free(chain);
    free(planar);
    return tu_result("split_solver sim");
  }
  if (argc < 2 || strcmp(argv[1], "solve")) return 2;
  static const struct {
    const char *label;
    int (*write)(FILE *, long);
    long n;
    int separator_bodies; /* at most: one per joint the bisection cuts */
  } cases[] = {{"chain 8", ks_gen_chain_write, 8, 1},     {"chain 200", ks_gen_chain_write, 200, 1},
               {"rope 150", ks_gen_rope_write, 150, 1},   {"ladder 40", ks_gen_ladder_write, 40, 2},
               {"fourbars 30", ks_gen_fourbars_write, 30, 2}};
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    char *text = tu_generated(cases[k].write, cases[k].n);
    CHECK(text != NULL, "%s: generator", cases[k].label);
    if (text) check_scene(cases[k].label, text, cases[k].separator_bodies);
    free(text);
  }
  char *spring = chain_with_spring(60, 20, 40);
  CHECK(spring != NULL, "spring scene");
  if (spring) check_scene("chain 60 + spring", spring, 2);
  free(spring);
  return tu_failures ? 1 : 0;
}
