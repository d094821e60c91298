/* The explicit integrator on the joint-coordinate path (integrate/erk_driver.c,
 * the joint engine's rhs and projection, the integrator choice of
 * sim/formulation.c), checked against the BDF path through ks_sim.
 *
 *   test_erk_driver CASE SCENE_DIR
 *
 * compare   every app scene the joint path takes and gen chain 10, tree 3x2,
 *           fourbars 2 and rope 4 (quaternions): ERK and BDF at rtol 1e-9
 *           (atol 1e-11), rows with loads every 0.01 s over 1 s. The largest
 *           difference of each column group, over the group's largest |value|
 *           (at least 1; lengths: the length scale; forces: the weight,
 *           moments: times the length scale), within 1000 rtol for q, x and
 *           1e4 rtol for u, a, F, M: the global error of either integrator grows
 *           to 10-200 rtol over a run of these chaotic mechanisms
 *           (test_joint_engine.c's measurement against an rtol 1e-12 run), up
 *           to 2100 rtol in BDF's rates of the slider-crank (ERK's: 28 rtol;
 *           measured against BDF at rtol 1e-12), and accelerations and loads
 *           amplify the state error by the stiffness over the mass (the flyball
 *           governor's k/m ~ 2.7e5 s^-2). Andrews' squeezer over its 0.03 s.
 *           Observed: <= 2.2e-6 (slider-crank u), most below 1e-7. A wrong
 *           term misses by 1e-4 or more.
 * energy    conservative scenes over 2 s at rtol 1e-10, atol 1e-12 on ERK:
 *           |E - E0| <= 1e-7 x max kinetic energy (the BDF bound of
 *           test_joint_engine.c's energy case).
 * loops     the loop scenes at rtol 1e-10, atol 1e-12 on ERK over 1 s: the
 *           closure violations after every step's projection and at every
 *           output row (the engine's statistics) <= 1e-10 in lengths; the
 *           singular-configuration count zero on the app scenes, not on gen
 *           fourbars 2 (its flat position at t = 0.71).
 * auto      auto says gen chain --n 100 is not stiff and the chain with a spring
 *           stiff, and runs bdf on both (the explicit path is not faster yet)
 *           (k 1e6 N/m, c 1e4 N s/m, rest length 0) from rod100's tip to the
 *           ground point [100, 0, 0], and bdf for the flyball governor, the
 *           stiff-spring stress scene and the loop scenes; the statistics say
 *           which ran.
 * failure   the exploding spring on ERK fails in one line naming the time,
 *           ARKODE's flag and the body; max_steps stops an ERK run there.
 * merson    Merson's 4(5) table (KS_ERK_TABLE=-2): its real stability limit
 *           against the root of |R(-x)| = 1 for Merson's stability polynomial
 *           1 + z + z²/2 + z³/6 + z⁴/24 + z⁵/144 (to the 1e-3 of the scan),
 *           and the compare case's scenes and bounds on it (a wrong
 *           coefficient drops the order: errors of 1e-4 and more). */
#define _POSIX_C_SOURCE 200809L
#include "integrate/erk_driver.h"
#include "testsim.h"

#define DT 0.01

/* Options of a joint-path run on integrator integ. */
static ks_sim_options joint_options(double rtol, double atol, int integ) {
  ks_sim_options o = tu_options(rtol, atol);
  o.formulation = KS_FORMULATION_JOINT;
  o.integrator = integ;
  return o;
}

/* ERK against BDF on one scene (text, or a file when is_path) over t_end. */
static void compare_one(const char *label, const char *src, int is_path, double t_end) {
  const double rtol = 1e-9;
  ks_sim_options oe = joint_options(rtol, 1e-11, KS_INTEGRATOR_ERK), ob = joint_options(rtol, 1e-11, KS_INTEGRATOR_BDF);
  oe.t_stop = ob.t_stop = t_end;
  tu_run e, b;
  if (tu_open(&e, src, is_path, &oe)) return;
  if (tu_open(&b, src, is_path, &ob)) {
    tu_close(&e);
    return;
  }
  const ks_model *m = e.model;
  double W = 0, g = sqrt(m->gravity[0] * m->gravity[0] + m->gravity[1] * m->gravity[1] + m->gravity[2] * m->gravity[2]);
  for (int k = 0; k < m->nbody; k++) W += m->body_mass[k] * g;
  double diff[6] = {0}, big[6] = {1, 1, 1, m->length_scale, fmax(W, 1), fmax(W, 1) * m->length_scale};
  int n = (int)lround(t_end / DT), ok = 1;
  for (int k = 0; k <= n && ok; k++) {
    if (k > 0 && (tu_advance(&e, k * DT) || tu_advance(&b, k * DT))) ok = 0;
    for (int i = 1; ok && i < e.ncol; i++) {
      int gi = tu_column_group(ks_sim_column_name(e.sim, i));
      diff[gi] = fmax(diff[gi], fabs(e.row[i] - b.row[i]));
      big[gi] = fmax(big[gi], fabs(b.row[i]));
    }
  }
  ks_sim_stats se, sb;
  ks_sim_get_stats(e.sim, &se);
  ks_sim_get_stats(b.sim, &sb);
  CHECK(se.integrator == KS_INTEGRATOR_ERK && sb.integrator == KS_INTEGRATOR_BDF, "%s: integrators %d, %d", label,
        se.integrator, sb.integrator);
  printf("%-24s erk %5ld steps %6ld rhs | bdf %5ld steps:", label, se.steps, se.res_evals, sb.steps);
  for (int gi = 0; gi < 6; gi++) {
    double r = diff[gi] / big[gi], bound = (gi == 0 || gi == 3 ? 1e3 : 1e4) * rtol;
    printf(" %s %.1e", tu_group_name[gi], r);
    CHECK(ok && r <= bound, "%s: column group %s differs by %.3e of %.3g (bound %.0e)", label, tu_group_name[gi], r,
          big[gi], bound);
  }
  printf("\n");
  tu_close(&e);
  tu_close(&b);
}

/* Every app scene the joint path takes, then the generators. */
static void case_compare(const char *dir) {
  static const char *scenes[] = {"double_pendulum", "four_bar", "iftomm_andrews", "iftomm_bricard",
                                 "iftomm_flyball_governor", "iftomm_simple_pendulum", "rhombic_linkage",
                                 "slider_crank"};
  for (size_t i = 0; i < sizeof scenes / sizeof *scenes; i++) {
    char *p = tu_strf("%s/%s.json", dir, scenes[i]);
    compare_one(scenes[i], p, 1, strcmp(scenes[i], "iftomm_andrews") ? 1.0 : 0.03);
    free(p);
  }
  struct { const char *kind; long a, b; } gens[] = {{"chain", 10, 0}, {"tree", 3, 2}, {"fourbars", 2, 0}, {"rope", 4, 0}};
  for (size_t i = 0; i < sizeof gens / sizeof *gens; i++) {
    char *s = tu_gen_text(gens[i].kind, gens[i].a, gens[i].b), *label = tu_strf("gen %s %ld", gens[i].kind, gens[i].a);
    compare_one(label, s, 0, 1.0);
    free(s);
    free(label);
  }
}

/* Energy drift of a conservative scene on ERK over t_end. */
static void energy_one(const char *label, const char *src, int is_path, double t_end) {
  ks_sim_options o = joint_options(1e-10, 1e-12, KS_INTEGRATOR_ERK);
  o.reactions = 0;
  o.t_stop = t_end;
  tu_run r;
  if (tu_open(&r, src, is_path, &o)) return;
  double T, V;
  ks_sim_energy(r.sim, &T, &V);
  double E0 = T + V, maxT = T, drift = 0;
  int n = (int)lround(t_end / DT);
  for (int k = 1; k <= n; k++) {
    if (tu_advance(&r, k * DT)) break;
    ks_sim_energy(r.sim, &T, &V);
    maxT = fmax(maxT, T);
    drift = fmax(drift, fabs(T + V - E0));
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("%-24s max |E - E0| = %.3e = %.3e of max T = %.4g J over %.1f s, %ld steps (tol 1e-7 x max T)\n", label,
         drift, drift / maxT, maxT, t_end, st.steps);
  CHECK(drift <= 1e-7 * maxT, "%s: energy drift %.3e > 1e-7 x %.4g", label, drift, maxT);
  tu_close(&r);
}

static void case_energy(const char *dir) {
  char *p = tu_strf("%s/double_pendulum.json", dir);
  energy_one("double_pendulum", p, 1, 2.0);
  free(p);
  p = tu_strf("%s/rhombic_linkage.json", dir);
  energy_one("rhombic_linkage", p, 1, 2.0);
  free(p);
  struct { const char *kind; long a, b; } gens[] = {{"chain", 5, 0}, {"tree", 3, 2}, {"rope", 4, 0}};
  for (size_t i = 0; i < sizeof gens / sizeof *gens; i++) {
    char *s = tu_gen_text(gens[i].kind, gens[i].a, gens[i].b), *label = tu_strf("gen %s %ld", gens[i].kind, gens[i].a);
    energy_one(label, s, 0, 2.0);
    free(s);
    free(label);
  }
}

/* Closure violations at every step and output row of an ERK run at rtol 1e-10. */
static void loops_one(const char *label, const char *src, int is_path, double t_end) {
  ks_sim_options o = joint_options(1e-10, 1e-12, KS_INTEGRATOR_ERK);
  o.t_stop = t_end;
  tu_run r;
  if (tu_open(&r, src, is_path, &o)) return;
  int n = (int)lround(t_end / DT);
  for (int k = 1; k <= n; k++)
    if (tu_advance(&r, k * DT)) break;
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("%-24s %5ld steps: max |phi| %.2e, max |J u| %.2e (tol 1e-10)\n", label, st.steps,
         st.max_position_violation, st.max_velocity_violation);
  CHECK(st.t == t_end && st.steps > 0, "%s: ended at t = %g", label, st.t);
  CHECK(st.max_position_violation <= 1e-10, "%s: position violation %.3e", label, st.max_position_violation);
  CHECK(st.max_velocity_violation <= 1e-10, "%s: velocity violation %.3e", label, st.max_velocity_violation);
  /* the app scenes' rows stay conditioned (Bricard's least ρ 2.7e-3, Andrews' 1.8e-2); gen fourbars
   * passes its flat position at t = 0.71 */
  int want = !strncmp(label, "gen fourbars", 12);
  CHECK((st.singular_projections > 0) == want, "%s: %ld singular projections", label, st.singular_projections);
  tu_close(&r);
}

static void case_loops(const char *dir) {
  static const char *scenes[] = {"four_bar", "iftomm_andrews", "iftomm_bricard", "iftomm_simple_pendulum",
                                 "rhombic_linkage", "slider_crank"};
  for (size_t i = 0; i < sizeof scenes / sizeof *scenes; i++) {
    char *p = tu_strf("%s/%s.json", dir, scenes[i]);
    loops_one(scenes[i], p, 1, strcmp(scenes[i], "iftomm_andrews") ? 1.0 : 0.03);
    free(p);
  }
  char *s = tu_gen_text("fourbars", 2, 0);
  loops_one("gen fourbars 2", s, 0, 1.0);
  free(s);
}

/* The integrator auto picks for a scene (text or file), as check prints it and as ks_sim runs it. */
static void auto_one(const char *label, const char *src, int is_path, int want, const char *reason) {
  ks_scene *sc;
  ks_model *m;
  if (tu_model_open(src, is_path, &sc, &m)) return;
  char why[512];
  int got = ks_integrator_choose(m, NULL, why, sizeof why);
  printf("%-24s %s: %s\n", label, ks_integrator_name(got), why);
  CHECK(got == want, "%s: auto picks %s, expected %s", label, ks_integrator_name(got), ks_integrator_name(want));
  CHECK(strstr(why, reason) == why, "%s: reason '%s', expected '%s...'", label, why, reason);
  ks_sim_options o;
  ks_sim_options_default(&o);
  ks_sim *s = NULL;
  ks_error err = {0};
  if (ks_sim_create(m, &o, &s, &err)) {
    CHECK(0, "%s: %s", label, err.text);
  } else {
    ks_sim_stats st;
    ks_sim_get_stats(s, &st);
    CHECK(st.integrator == want, "%s: ran %s", label, ks_integrator_name(st.integrator));
  }
  ks_sim_free(&s);
  ks_model_free(&m);
  ks_scene_free(&sc);
}

/* gen chain --n 100 plus the stiff spring of issue 16 (JSON text, malloc'd). */
static char *chain_with_spring(void) {
  char *c = tu_gen_text("chain", 100, 0);
  if (!c) return NULL;
  char *f = strstr(c, "\"forces\": []"); /* the generator's empty list */
  if (!f) {
    free(c);
    return NULL;
  }
  *f = 0;
  char *s = tu_strf("%s\"forces\": [{\"type\": \"spring\", \"body1\": \"rod100\", \"point1\": [0.5, 0, 0], "
                    "\"body2\": \"ground\", \"point2\": [100, 0, 0], \"stiffness\": 1e6, \"damping\": 1e4, "
                    "\"rest_length\": 0}]%s", c, f + strlen("\"forces\": []"));
  free(c);
  return s;
}

static void case_auto(const char *dir) {
  char *c = tu_gen_text("chain", 100, 0), *cs = chain_with_spring();
  CHECK(cs != NULL, "no \"forces\": [] in gen chain's scene");
  if (!cs) cs = tu_strf("{}");
  auto_one("gen chain 100", c, 0, KS_INTEGRATOR_BDF, "not stiff");
  auto_one("gen chain 100 + spring", cs, 0, KS_INTEGRATOR_BDF, "stiff");
  free(c);
  free(cs);
  char *p = tu_strf("%s/iftomm_flyball_governor.json", dir);
  auto_one("flyball governor", p, 1, KS_INTEGRATOR_BDF, "stiff");
  free(p);
  p = tu_strf("%s/../../tests/scenes/stress/stiff_spring.json", dir);
  auto_one("stiff spring (stress)", p, 1, KS_INTEGRATOR_BDF, "stiff");
  free(p);
  p = tu_strf("%s/rhombic_linkage.json", dir);
  auto_one("rhombic linkage", p, 1, KS_INTEGRATOR_BDF, "2 loop-closure rows");
  free(p);
  p = tu_strf("%s/double_pendulum.json", dir);
  auto_one("double pendulum", p, 1, KS_INTEGRATOR_BDF, "not stiff");
  free(p);
}

static void case_failure(const char *dir) {
  /* a step the explicit integrator cannot take: one line, time, flag, body */
  char *p = tu_strf("%s/../../tests/scenes/stress/exploding_spring.json", dir);
  ks_sim_options o = joint_options(1e-6, 1e-8, KS_INTEGRATOR_ERK);
  tu_run r;
  if (!tu_open(&r, p, 1, &o)) {
    ks_error err = {0};
    int rc = ks_sim_advance(r.sim, 0.01, &err);
    printf("exploding spring: %s\n", err.text);
    CHECK(rc == KS_ERR_SOLVER, "exploding spring: rc %d", rc);
    CHECK(strstr(err.text, "integration failed at t = ") && strstr(err.text, ": ARK_ERR_FAILURE (At t = ") &&
              strstr(err.text, "most involved: floating body 'p'") && !strchr(err.text, '\n'),
          "exploding spring: '%s'", err.text);
    tu_close(&r);
  }
  free(p);
  /* max_steps */
  char *c = tu_gen_text("chain", 10, 0);
  o.max_steps = 5;
  if (!tu_open(&r, c, 0, &o)) {
    ks_error err = {0};
    int rc = ks_sim_advance(r.sim, 1.0, &err);
    ks_sim_stats st;
    ks_sim_get_stats(r.sim, &st);
    printf("max_steps 5: %s (%ld steps)\n", err.text, st.steps);
    CHECK(rc == KS_ERR_SOLVER && strstr(err.text, "max_steps (5) reached") && st.steps == 5,
          "max_steps: rc %d, '%s', %ld steps", rc, err.text, st.steps);
    tu_close(&r);
  }
  free(c);
}

/* Merson's stability polynomial at real x. */
static double merson_poly(double x) { return 1 + x + x * x / 2 + x * x * x / 6 + pow(x, 4) / 24 + pow(x, 5) / 144; }

/* Merson's table: stability limit, then the compare case on it. */
static void case_merson(const char *dir) {
  double lo = 1, hi = 10; /* |R(-1)| < 1 < |R(-10)| */
  for (int k = 0; k < 100; k++) {
    double mid = 0.5 * (lo + hi);
    if (fabs(merson_poly(-mid)) <= 1) lo = mid;
    else hi = mid;
  }
  double got = ks_erk_real_stability(KS_ERK_MERSON);
  printf("Merson real stability: table %.4f, polynomial %.6f\n", got, lo);
  CHECK(fabs(got - lo) <= 1.1e-3, "Merson's real stability limit %.6f, the polynomial's %.6f", got, lo);
  setenv("KS_ERK_TABLE", "-2", 1);
  case_compare(dir);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_erk_driver compare|energy|loops|auto|failure SCENE_DIR\n");
    return 2;
  }
  const char *c = argv[1], *dir = argv[2];
  if (!strcmp(c, "compare")) case_compare(dir);
  else if (!strcmp(c, "energy")) case_energy(dir);
  else if (!strcmp(c, "loops")) case_loops(dir);
  else if (!strcmp(c, "auto")) case_auto(dir);
  else if (!strcmp(c, "failure")) case_failure(dir);
  else if (!strcmp(c, "merson")) case_merson(dir);
  else {
    fprintf(stderr, "unknown case %s\n", c);
    return 2;
  }
  return tu_result(c);
}
