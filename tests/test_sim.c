/* The simulation facade (sim/sim.c): ks_sim_advance refuses a time before
 * the current one and a time past options.t_stop (IDA and ERKStep stop there:
 * before this check the state silently stayed at t_stop while the time said
 * otherwise), with one line naming both times; advancing to the current time
 * and to t_stop itself works, on both integrators. */
#include "testutil.h"

#include "kanesim/sim.h"

static void check_integrator(const ks_model *m, int integrator) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.t_stop = 0.5;
  o.integrator = integrator;
  o.formulation = KS_FORMULATION_JOINT;
  ks_sim *s = NULL;
  ks_error err = {0};
  const char *name = ks_integrator_name(integrator);
  if (ks_sim_create(m, &o, &s, &err)) {
    CHECK(0, "%s: create: %s", name, err.text);
    return;
  }
  CHECK(!ks_sim_advance(s, 0.0, &err), "%s: advance to the current time 0: %s", name, err.text);
  CHECK(!ks_sim_advance(s, 0.25, &err) && ks_sim_time(s) == 0.25, "%s: advance to 0.25: %s", name, err.text);
  const double q025 = ks_sim_q(s)[0];
  int rc = ks_sim_advance(s, 0.1, &err);
  printf("%s: backwards: %d \"%s\"\n", name, rc, err.text);
  CHECK(rc == KS_ERR_ARGUMENT && strstr(err.text, "cannot advance to t = 0.10000000000000001: the simulation is at t = 0.25"),
        "%s: backwards: %d \"%s\"", name, rc, err.text);
  CHECK(ks_sim_time(s) == 0.25 && ks_sim_q(s)[0] == q025, "%s: a refused advance moved the state", name);
  rc = ks_sim_advance(s, 0.75, &err);
  printf("%s: past t_stop: %d \"%s\"\n", name, rc, err.text);
  CHECK(rc == KS_ERR_ARGUMENT && strstr(err.text, "past the stop time t_stop = 0.5"), "%s: past t_stop: %d \"%s\"", name,
        rc, err.text);
  CHECK(!ks_sim_advance(s, 0.5, &err) && ks_sim_time(s) == 0.5, "%s: advance to t_stop: %s", name, err.text);
  ks_sim_free(&s);
}

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  char *path = tu_strf("%s/double_pendulum.json", argv[1]);
  ks_scene *sc;
  ks_model *m;
  if (!tu_model_open(path, 1, &sc, &m)) {
    check_integrator(m, KS_INTEGRATOR_BDF);
    check_integrator(m, KS_INTEGRATOR_ERK);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  free(path);
  return tu_result("sim");
}
