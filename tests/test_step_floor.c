/* IDA's step floor (ks_min_step, error_weights.h) on long runs (issue 13,
 * defect 4): the double pendulum with an end time of 1e9 s runs past t = 60 s
 * on the joint, planar and 3-D maximal paths (with a floor of 1e-14 x the end
 * time it failed at t = 53.9, 3.3 and 4.3 s: h = 1e-5 is above what its
 * error test needs there), conserving its energy; and the floor itself.
 *
 *   test_step_floor SCENE_DIR */
#include "testutil.h"
#include "integrate/error_weights.h"

/* The floor's values: 1e-14 of the time reached, of the output time up to 1 s. */
static void test_floor(void) {
  CHECK(ks_min_step(0, 0.01) == 1e-16, "%g", ks_min_step(0, 0.01));
  CHECK(ks_min_step(0, 1e9) == 1e-14, "%g", ks_min_step(0, 1e9));
  CHECK(ks_min_step(53.9, 54) == 1e-14 * 53.9, "%g", ks_min_step(53.9, 54));
  CHECK(ks_min_step(-2, 0.5) == 2e-14, "%g", ks_min_step(-2, 0.5));
}

/* The double pendulum (no damping) to t = 60 s with t_stop = 1e9 at rtol 1e-8,
 * atol 1e-10 on each path: every advance succeeds (the check that failed
 * before), and |E - E0| stays below 1e-4 of the largest kinetic energy (BDF at
 * rtol 1e-8 drifted 0.8-2.3e-5 of it over the 60 s, measured and printed; a
 * run that diverged or lost its accuracy would break it by orders of magnitude). */
static void test_long(const char *dir) {
  char path[1024];
  snprintf(path, sizeof path, "%s/double_pendulum.json", dir);
  const char *name[3] = {"joint", "planar", "3-D maximal"};
  for (int k = 0; k < 3; k++) {
    ks_sim_options o = tu_options(1e-8, 1e-10);
    o.t_stop = 1e9;
    o.formulation = k == 0 ? KS_FORMULATION_JOINT : KS_FORMULATION_MAXIMAL;
    o.no_planar = k == 2;
    tu_run r;
    if (tu_open(&r, path, 1, &o)) continue;
    double T0, V0, tmax = 0, drift = 0, t = 0;
    ks_sim_energy(r.sim, &T0, &V0);
    for (int i = 1; i <= 600; i++) {
      if (tu_advance(&r, 0.1 * i)) break;
      double T, V;
      ks_sim_energy(r.sim, &T, &V);
      tmax = fmax(tmax, T);
      drift = fmax(drift, fabs(T + V - T0 - V0));
      t = ks_sim_time(r.sim);
    }
    printf("%-12s reached t = %g s, energy drift %.3g of max kinetic %.3g\n", name[k], t, drift / tmax, tmax);
    CHECK(t == 60.0, "%s: stopped at t = %g", name[k], t);
    CHECK(drift < 1e-4 * tmax, "%s: energy drift %.3g of the kinetic energy", name[k], drift / tmax);
    tu_close(&r);
  }
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: test_step_floor SCENE_DIR\n");
    return 2;
  }
  test_floor();
  test_long(argv[1]);
  return tu_result(argv[0]);
}
