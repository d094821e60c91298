/* The reduced formulation (the joint engine with its loop closures eliminated
 * at their lowest common ancestor, engine/joint/joint_elim.c) against the
 * joint path's dense closure solves and known answers.
 *
 *   test_reduced CASE SCENE_DIR
 *
 * paths    every scene in SCENE_DIR with loop closures the joint path takes, and
 *          gen ladder 6, fourbars 6, ropeladder 3, over [0, 1] s (or the scene's
 *          t_end if shorter) at rtol 1e-8, atol 1e-10, both integrators (bdf,
 *          erk): every output column (q, u, accelerations, positions, loads)
 *          of --formulation reduced within 100 rtol (1 + |x|) of --formulation
 *          joint (the bound; the two differ only in how the same
 *          linear systems are solved: measured 1e-13 .. 1e-7), with 10x / 100x
 *          more on two scenes that amplify round-off (sensitivity says why).
 * rhombic  the rhombic linkage on the reduced path at rtol 1e-10, atol 1e-12:
 *          θ against eq. (83) within 1e-8 every 0.01 s over [0, 1] s, and its
 *          three dependent out-of-plane rows named by check as on every path.
 * fourbars gen fourbars --n 40 over 20 s at rtol 1e-8 (through its singular
 *          flat configurations): stat.max_position_violation and
 *          max_velocity_violation <= 1e-8 (the bound). */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/scene.h"
#include "kanesim/exact.h"
#include "kanesim/sim.h"
#include "testsim.h"

/* The factor on the bound for two scenes whose error growth amplifies
 * round-off: Andrews' squeezer and the slider-crank near its dead centres.
 * There a step accepted on one path is rejected on the other from a
 * difference in the last bits (2228 against 2238 steps on the slider-crank,
 * 1072 against 1041 on the squeezer) and the trajectories then differ at the
 * integration error's level: measured up to 5.3e-6 in rates and 8.7e-6 in
 * accelerations scaled (a change in the order of a few floating-point
 * operations in joint_elim moves them by that much), so 10x on coordinates,
 * rates and positions and 100x on accelerations and loads; 1 elsewhere. */
static double sensitivity(const char *name, int group) {
  int sensitive = strstr(name, "slider_crank") || strstr(name, "andrews");
  return !sensitive ? 1 : group == 0 || group == 1 || group == 3 ? 10 : 100;
}

/* Both formulations of one scene side by side; returns the largest scaled difference (−1: not compared). */
static double compare_paths(const char *label, const char *text_or_path, int is_path, int integrator) {
  ks_sim_options o = tu_options(1e-8, 1e-10);
  o.integrator = integrator;
  tu_run a, b;
  o.formulation = KS_FORMULATION_JOINT;
  if (tu_open(&a, text_or_path, is_path, &o)) return -1;
  if (a.model->nclosure_row == 0 || !a.model->joint_path) {
    tu_close(&a);
    return -1;
  }
  o.formulation = KS_FORMULATION_REDUCED;
  if (tu_open(&b, text_or_path, is_path, &o)) {
    tu_close(&a);
    return -1;
  }
  double t_end = fmin(1.0, a.model->scene->t_end > 0 ? a.model->scene->t_end : 1.0), worst[6] = {0};
  int nout = 20, wcol[6] = {0};
  for (int k = 0; k <= nout; k++) {
    if (k > 0 && (tu_advance(&a, t_end * k / nout) || tu_advance(&b, t_end * k / nout))) break;
    for (int c = 1; c < a.ncol; c++) {
      int g = tu_column_group(ks_sim_column_name(a.sim, c));
      double d = fabs(a.row[c] - b.row[c]) / (1 + fabs(a.row[c]));
      if (d > worst[g]) {
        worst[g] = d;
        wcol[g] = c;
      }
    }
  }
  ks_sim_stats sa, sb;
  ks_sim_get_stats(a.sim, &sa);
  ks_sim_get_stats(b.sim, &sb);
  printf("%s (%s): %d closure rows, steps %ld / %ld, reduced against joint:", label,
         integrator == KS_INTEGRATOR_ERK ? "erk" : "bdf", a.model->nclosure_row, sa.steps, sb.steps);
  for (int g = 0; g < 6; g++) printf(" %s %.1e", tu_group_name[g], worst[g]);
  printf("\n");
  CHECK(sb.formulation == KS_FORMULATION_REDUCED, "%s: formulation %d", label, sb.formulation);
  for (int g = 0; g < 6; g++) {
    double tol = 100 * 1e-8 * sensitivity(label, g);
    CHECK(worst[g] <= tol, "%s: reduced against joint %.2e in %s (tolerance %.0e)", label, worst[g],
          ks_sim_column_name(a.sim, wcol[g]), tol);
  }
  double wmax = 0;
  for (int g = 0; g < 6; g++) wmax = fmax(wmax, worst[g]);
  tu_close(&a);
  tu_close(&b);
  return wmax;
}

/* Every loop scene of dir and three generators, both integrators. */
static void case_paths(const char *dir) {
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  int n = 0;
  for (struct dirent *e; d && (e = readdir(d));) {
    size_t len = strlen(e->d_name);
    if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
    char *path = tu_strf("%s/%s", dir, e->d_name);
    if (compare_paths(e->d_name, path, 1, KS_INTEGRATOR_BDF) >= 0) {
      n++;
      compare_paths(e->d_name, path, 1, KS_INTEGRATOR_ERK);
    }
    free(path);
  }
  if (d) closedir(d);
  CHECK(n >= 5, "only %d loop scenes in %s", n, dir);
  struct { const char *kind; long n; } gens[] = {{"ladder", 6}, {"fourbars", 6}, {"ropeladder", 3}};
  for (size_t i = 0; i < sizeof gens / sizeof gens[0]; i++) {
    char *text = tu_gen_text(gens[i].kind, gens[i].n, 0), *label = tu_strf("gen %s %ld", gens[i].kind, gens[i].n);
    CHECK(text && compare_paths(label, text, 0, KS_INTEGRATOR_BDF) >= 0, "%s: not compared", label);
    if (text) compare_paths(label, text, 0, KS_INTEGRATOR_ERK);
    free(text);
    free(label);
  }
}

/* The rhombic linkage on the reduced path against eq. (83). */
static void case_rhombic(const char *dir) {
  char *path = tu_strf("%s/rhombic_linkage.json", dir);
  tu_run r;
  ks_sim_options o = tu_options(1e-10, 1e-12);
  o.formulation = KS_FORMULATION_REDUCED;
  int rc = tu_open(&r, path, 1, &o);
  free(path);
  if (rc) return;
  const double ell = 0.5, g = 9.81, theta0 = 0.3490658503988659, omega = sqrt(6 * g / (5 * ell));
  double worst = 0;
  for (int k = 0; k <= 100; k++) {
    if (k > 0 && tu_advance(&r, k * 0.01)) break;
    double e[3];
    ks_exact_pendulum(theta0, omega, k * 0.01, e, e + 1, e + 2);
    worst = fmax(worst, fabs(tu_get(&r, "pin1.q") - e[0]));
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("rhombic reduced, rtol 1e-10: max |theta - eq. (83)| %.2e, %ld steps, closure |phi| %.2e, |J u| %.2e\n",
         worst, st.steps, st.max_position_violation, st.max_velocity_violation);
  CHECK(st.formulation == KS_FORMULATION_REDUCED, "ran on %d", st.formulation);
  CHECK(worst <= 1e-8, "theta against eq. (83): %.2e", worst);
  CHECK(st.max_position_violation < 1e-12 && st.max_velocity_violation < 1e-11, "violations %.2e %.2e",
        st.max_position_violation, st.max_velocity_violation);
  CHECK(r.model->nrow - r.model->nrow_active == 3, "dependent rows %d", r.model->nrow - r.model->nrow_active);
  tu_close(&r);
}

/* gen fourbars --n 40 over 20 s through its flat configurations: closure
 * violations and the spread of the crank angles (all equal in exact motion). */
static void case_fourbars(void) {
  char *text = tu_gen_text("fourbars", 40, 0);
  tu_run r;
  ks_sim_options o = tu_options(1e-8, 1e-10);
  o.formulation = KS_FORMULATION_REDUCED;
  o.reactions = 0;
  if (!text || tu_open(&r, text, 0, &o)) {
    free(text);
    return;
  }
  int col[41];
  for (int k = 0; k <= 40; k++) {
    char name[32];
    snprintf(name, sizeof name, "ground%d.q", k);
    col[k] = tu_col(&r, name);
  }
  double spread = 0;
  for (int k = 0; k <= 2000; k++) {
    if (k > 0 && tu_advance(&r, k * 0.01)) break;
    double lo = 1e300, hi = -1e300;
    for (int c = 0; c <= 40; c++) {
      lo = fmin(lo, r.row[col[c]]);
      hi = fmax(hi, r.row[col[c]]);
    }
    spread = fmax(spread, hi - lo);
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("fourbars 40 reduced, 20 s at rtol 1e-8: t %.3g, %ld steps, crank spread %.2e rad, closure |phi| %.2e, "
         "|J u| %.2e\n", ks_sim_time(r.sim), st.steps, spread, st.max_position_violation, st.max_velocity_violation);
  CHECK(ks_sim_time(r.sim) >= 20 - 1e-9, "stopped at t = %.6g", ks_sim_time(r.sim));
  CHECK(st.max_position_violation <= 1e-8 && st.max_velocity_violation <= 1e-8, "violations %.2e %.2e",
        st.max_position_violation, st.max_velocity_violation);
  CHECK(spread <= 2.1e-4, "crank spread %.2e rad (the maximal path's today: 2.1e-4)", spread);
  tu_close(&r);
  free(text);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_reduced paths|rhombic|fourbars SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "paths")) case_paths(argv[2]);
  else if (!strcmp(argv[1], "rhombic")) case_rhombic(argv[2]);
  else if (!strcmp(argv[1], "fourbars")) case_fourbars();
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("test_reduced");
}
