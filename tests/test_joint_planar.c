/* The planar recursions of the joint-coordinate tree (joint_tree.c, planar
 * mode) against its 3-D recursions, on every planar app scene (check's
 * planar=1 with a joint path) and on the generators chain, tree, ladder and
 * fourbars (issue 16 item 3):
 *
 *   recursions: at random states (q, u) and speed derivatives u̇, the same
 *     model on two trees, one with planar mode off: poses, twists, inverse
 *     dynamics tau, M⁻¹ tau (factor + solve), forward dynamics, the joint
 *     loads after each, point velocities, body ω and generalized point forces
 *     agree to round-off. Bounds, relative to each quantity's largest entry
 *     over the model (the scale the round-off of a sum of such terms is made
 *     of): 1e-13 for the twists and the point velocities (a few operations per
 *     node on the path, an error of some 10 ε per node summed in quadrature);
 *     1e-12 for tau and the loads (a sum over the subtree with moment arms of
 *     the mechanism's size, and cancellation between inertia and applied
 *     terms), and 1e-10 of max |M⁻¹ tau| for the solves and forward dynamics
 *     (M's conditioning enters: a chain of 12 rods has κ(M) ~ 1e4, and the
 *     dense checks of test_joint_tree accept 1e-11 for much smaller trees);
 *   runs: whole simulations (the public API, the knob KS_JOINT_PLANAR=0 for
 *     the 3-D recursions) agree within the integration tolerance, BDF and
 *     ERK: at rtol 1e-9, every output column at t = 0.5 (or the scene's
 *     t_end when shorter) within 1e-5 of its
 *     scale (the two runs take different steps once round-off differs, each
 *     within ~rtol of the solution, with the error growth of the motion).
 *
 *   test_joint_planar recursions|runs SCENE_DIR */
#define _POSIX_C_SOURCE 200809L /* open_memstream, setenv */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/scene.h"
#include "kanesim/sim.h"
#include "engine/joint/joint_tree.h"
#include "testrand.h"
#include "testutil.h"

/* A planar tree of every planar joint type in the plane normal to world y
 * (joint frames turned z -> y): a prismatic and a planar joint, a reversed
 * revolute (jD: its child A is placed by jA) and a reversed planar joint
 * (jE), a fixed joint, bodies at different heights along the normal, a
 * product of inertia in the plane, a joint torque and a damped spring. */
static const char mixed_scene[] =
    "{\"name\": \"mixed planar\", \"gravity\": [0.5, 0, -9.81], \"bodies\": [\n"
    " {\"name\": \"A\", \"mass\": 1.2, \"inertia\": [0.05, 0.09, 0.1, 0.002, 0, 0]},\n"
    " {\"name\": \"B\", \"mass\": 0.8, \"inertia\": [0.02, 0.05, 0.04]},\n"
    " {\"name\": \"C\", \"mass\": 0.5, \"inertia\": [0.01, 0.02, 0.015, -0.001, 0, 0]},\n"
    " {\"name\": \"D\", \"mass\": 0.7, \"inertia\": [0.03, 0.025, 0.05]},\n"
    " {\"name\": \"E\", \"mass\": 0.4, \"inertia\": [0.012, 0.01, 0.02]},\n"
    " {\"name\": \"F\", \"mass\": 0.6, \"inertia\": [0.02, 0.03, 0.04]}],\n"
    " \"joints\": [\n"
    " {\"name\": \"jA\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"A\","
    "  \"parent_frame\": {\"position\": [0.1, 0.2, 0], \"rotation\": [0.7071067811865476, -0.7071067811865476, 0, 0]},"
    "  \"child_frame\": {\"position\": [-0.3, 0, 0.05]}, \"q0\": 0.3, \"u0\": 0.5},\n"
    " {\"name\": \"jB\", \"type\": \"prismatic\", \"parent\": \"A\", \"child\": \"B\","
    "  \"parent_frame\": {\"position\": [0.3, 0, 0], \"rotation\": [0.7071067811865476, 0, 0.7071067811865476, 0]},"
    "  \"child_frame\": {\"position\": [0, 0.1, -0.1], \"rotation\": [0.7071067811865476, 0, 0.7071067811865476, 0]},"
    "  \"q0\": 0.1, \"u0\": -0.2},\n"
    " {\"name\": \"jC\", \"type\": \"planar\", \"parent\": \"B\", \"child\": \"C\","
    "  \"parent_frame\": {\"position\": [0, 0.1, 0.03]}, \"child_frame\": {\"position\": [-0.1, 0, 0.02]},"
    "  \"q0\": [0.1, 0.0, 0.5]},\n"
    " {\"name\": \"jD\", \"type\": \"revolute\", \"parent\": \"D\", \"child\": \"A\","
    "  \"parent_frame\": {\"position\": [0.25, 0, -0.04]}, \"child_frame\": {\"position\": [0.1, 0.05, 0]}, \"q0\": 0.2},\n"
    " {\"name\": \"jE\", \"type\": \"planar\", \"parent\": \"E\", \"child\": \"C\","
    "  \"parent_frame\": {\"position\": [0.1, -0.1, 0.06]}, \"child_frame\": {\"position\": [0.05, 0.1, 0]},"
    "  \"q0\": [0.2, -0.1, 0.4]},\n"
    " {\"name\": \"jF\", \"type\": \"fixed\", \"parent\": \"C\", \"child\": \"F\","
    "  \"parent_frame\": {\"position\": [0, 0.2, 0]}, \"child_frame\": {\"position\": [0, -0.2, 0.1],"
    "  \"rotation\": [0.7071067811865476, 0, 0, 0.7071067811865476]}}],\n"
    " \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"jA\", \"value\": 0.7},\n"
    "  {\"type\": \"spring\", \"body1\": \"ground\", \"point1\": [0.5, 0.3, 0.2], \"body2\": \"B\","
    "   \"point2\": [0.1, 0, 0.05], \"stiffness\": 20, \"damping\": 0.5, \"rest_length\": 0.3}],\n"
    " \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}\n";

static double vmax(const double *a, int n) {
  double d = 0;
  for (int i = 0; i < n; i++) d = fmax(d, fabs(a[i]));
  return d;
}

static double vdiff(const double *a, const double *b, int n) {
  double d = 0;
  for (int i = 0; i < n; i++) d = fmax(d, fabs(a[i] - b[i]));
  return d;
}

/* |a − b| <= tol * scale, printed with the label on failure; returns the ratio. */
static double agree(const char *label, const char *what, int trial, const double *a, const double *b, int n,
                    double scale, double tol) {
  double d = vdiff(a, b, n), r = scale > 0 ? d / scale : d;
  CHECK(d <= tol * scale, "%s trial %d: %s differ by %.3g of %.3g (%.3g, bound %.0e)", label, trial, what, d, scale, r,
        tol);
  return r;
}

/* The 3-D loads of every tree joint (after an inverse or forward dynamics), 6 per joint. */
static void loads(ks_jtree *T, double *out) {
  ks_jtree_loads(T);
  for (int j = 0; j < T->m->njoint; j++) {
    double *o = out + 6 * j;
    memset(o, 0, 6 * sizeof(double));
    if (T->joint_node[j] >= 0) ks_jtree_joint_load(T, T->joint_node[j], o, o + 3);
  }
}

/* The planar against the 3-D recursions on model m at random states; largest ratios into worst[]. */
static void compare_model(const char *label, const ks_model *m, int must_be_planar, double worst[6]) {
  ks_jtree P, D;
  CHECK(!ks_jtree_init(&P, m) && !ks_jtree_init(&D, m), "%s: ks_jtree_init", label);
  ks_jtree_set_planar(&D, 0);
  if (!P.planar) {
    CHECK(!must_be_planar, "%s: not on the planar recursions", label);
    printf("%s: planar model, tree not planar (a free joint or floating body): 3-D recursions\n", label);
    ks_jtree_free(&P);
    ks_jtree_free(&D);
    return;
  }
  CHECK(!D.planar, "%s: planar mode not off", label);
  int nq = P.nq, nu = P.nu, nj = m->njoint, n = P.n;
  double L = m->length_scale > 0 ? m->length_scale : 1.0;
  double *q = malloc(sizeof(double) * (nq + 1)), *u = malloc(sizeof(double) * (nu + 1));
  double *ud = malloc(sizeof(double) * (nu + 1)), *tp = malloc(sizeof(double) * (nu + 1));
  double *td = malloc(sizeof(double) * (nu + 1)), *xp = malloc(sizeof(double) * (nu + 1));
  double *xd = malloc(sizeof(double) * (nu + 1)), *lp = malloc(sizeof(double) * (6 * nj + 1));
  double *ld = malloc(sizeof(double) * (6 * nj + 1)), *y = malloc(sizeof(double) * (nu + 1));
  for (int trial = 0; trial < 8; trial++) {
    for (int k = 0; k < nq; k++) q[k] = 3 * tu_rnd(); /* angles and displacements: no quaternions */
    for (int k = 0; k < nu; k++) {
      u[k] = 2 * tu_rnd();
      ud[k] = 5 * tu_rnd();
      y[k] = tu_rnd();
    }
    ks_jtree *T[2] = {&P, &D};
    for (int s = 0; s < 2; s++) {
      ks_jtree_positions(T[s], q);
      ks_jtree_velocities(T[s], q, u);
      ks_jtree_applied(T[s], 0.3);
      ks_jtree_inverse_dynamics(T[s], q, u, ud, s ? td : tp);
      loads(T[s], s ? ld : lp);
    }
    /* poses: the same code in both modes (the planar quantities are projections of them) */
    CHECK(vdiff(P.xr, D.xr, 3 * n) == 0 && vdiff(P.xR, D.xR, 9 * n) == 0, "%s: poses differ", label);
    double vs = vmax(D.xv, 3 * n) + L * vmax(D.xw, 3 * n);
    worst[0] = fmax(worst[0], agree(label, "ω", trial, P.xw, D.xw, 3 * n, vs / L, 1e-13));
    worst[0] = fmax(worst[0], agree(label, "mass-centre velocities", trial, P.xv, D.xv, 3 * n, vs, 1e-13));
    double as = vmax(D.xa, 3 * n) + L * vmax(D.xal, 3 * n);
    worst[1] = fmax(worst[1], agree(label, "α", trial, P.xal, D.xal, 3 * n, as / L, 1e-12));
    worst[1] = fmax(worst[1], agree(label, "accelerations", trial, P.xa, D.xa, 3 * n, as, 1e-12));
    worst[1] = fmax(worst[1], agree(label, "tau", trial, tp, td, nu, vmax(td, nu), 1e-12));
    worst[2] = fmax(worst[2], agree(label, "inverse-dynamics loads", trial, lp, ld, 6 * nj, vmax(ld, 6 * nj), 1e-12));
    /* factor + solve: M⁻¹ tau */
    CHECK(!ks_jtree_factor(&P) && !ks_jtree_factor(&D), "%s: factor", label);
    ks_jtree_solve(&P, td, xp);
    ks_jtree_solve(&D, td, xd);
    worst[3] = fmax(worst[3], agree(label, "M⁻¹ tau", trial, xp, xd, nu, vmax(xd, nu), 1e-10));
    /* the factorisation's point helpers, on each body */
    for (int b = 0; b < m->nbody; b++) {
      double s[3] = {tu_rnd(), tu_rnd(), tu_rnd()}, F[3] = {tu_rnd(), tu_rnd(), tu_rnd()}, x[3], vp[3], vd[3], wp[3], wd[3];
      const double *R = D.xR + 9 * D.body_node[b], *r = D.xr + 3 * D.body_node[b];
      for (int a = 0; a < 3; a++) x[a] = r[a] + R[3 * a] * s[0] + R[3 * a + 1] * s[1] + R[3 * a + 2] * s[2];
      ks_jtree_point_velocity_f(&P, b, x, u, vp);
      ks_jtree_point_velocity_f(&D, b, x, u, vd);
      ks_jtree_body_omega_f(&P, b, u, wp);
      ks_jtree_body_omega_f(&D, b, u, wd);
      worst[0] = fmax(worst[0], agree(label, "point velocity", trial, vp, vd, 3, vs, 1e-13));
      worst[0] = fmax(worst[0], agree(label, "body ω", trial, wp, wd, 3, vs / L, 1e-13));
      memset(xp, 0, sizeof(double) * nu);
      memset(xd, 0, sizeof(double) * nu);
      ks_jtree_point_force_f(&P, b, x, F, xp);
      ks_jtree_point_force_f(&D, b, x, F, xd);
      worst[1] = fmax(worst[1], agree(label, "point force", trial, xp, xd, nu, vmax(xd, nu) + 1e-300, 1e-12));
    }
    /* forward dynamics (from poses of another state: the stages run again) and its loads */
    for (int k = 0; k < nu; k++) u[k] = 2 * tu_rnd();
    CHECK(!ks_jtree_forward_dynamics(&P, 0.1, q, u, xp) && !ks_jtree_forward_dynamics(&D, 0.1, q, u, xd),
          "%s: forward dynamics", label);
    worst[4] = fmax(worst[4], agree(label, "forward dynamics", trial, xp, xd, nu, vmax(xd, nu), 1e-10));
    loads(&P, lp);
    loads(&D, ld);
    worst[5] = fmax(worst[5], agree(label, "forward-dynamics loads", trial, lp, ld, 6 * nj, vmax(ld, 6 * nj), 1e-10));
  }
  free(q); free(u); free(ud); free(tp); free(td); free(xp); free(xd); free(lp); free(ld); free(y);
  ks_jtree_free(&P);
  ks_jtree_free(&D);
}

/* Load and compile text (a path when is_path); NULL model when it fails or has no joint path. */
static int open_model(const char *text, int is_path, ks_scene **sc, ks_model **m) {
  ks_error err = {0};
  *sc = NULL;
  *m = NULL;
  int rc = is_path ? ks_scene_load_file(text, sc, &err) : ks_scene_load_string(text, "<gen>", sc, &err);
  if (!rc) rc = ks_model_compile(*sc, m, &err);
  CHECK(!rc, "%s: %s", is_path ? text : "gen", err.text);
  return rc;
}

static const struct { const char *kind; long a, b; } gens[] = {
    {"chain", 12, 0}, {"tree", 4, 2}, {"ladder", 5, 0}, {"fourbars", 5, 0}};

/* Every planar scene file with a joint path, then the generators. */
static void case_recursions(const char *dir) {
  static const char *group[6] = {"twists", "tau", "ID loads", "M⁻¹ tau", "forward dynamics", "FD loads"};
  double worst[6] = {0, 0, 0, 0, 0, 0};
  tu_rnd_seed(1616);
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  int nplanar = 0;
  struct dirent *e;
  while (d && (e = readdir(d))) {
    size_t len = strlen(e->d_name);
    if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    ks_scene *sc;
    ks_model *m;
    if (open_model(path, 1, &sc, &m)) continue;
    if (m->planar && m->joint_path) {
      compare_model(e->d_name, m, 0, worst);
      nplanar++;
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  if (d) closedir(d);
  CHECK(nplanar >= 5, "only %d planar scenes with a joint path in %s", nplanar, dir);
  {
    ks_scene *sc;
    ks_model *m;
    if (!open_model(mixed_scene, 0, &sc, &m)) {
      int rev = 0;
      CHECK(m->planar, "mixed scene: not planar: %s", m->planar_why);
      compare_model("mixed planar", m, 1, worst);
      for (int j = 0; j < m->njoint; j++) rev += m->joint_reversed[j];
      CHECK(rev == 2, "mixed scene: %d reversed joints, expected 2", rev);
      ks_model_free(&m);
      ks_scene_free(&sc);
    }
  }
  for (size_t g = 0; g < sizeof gens / sizeof gens[0]; g++) {
    char *text = tu_gen_text(gens[g].kind, gens[g].a, gens[g].b), label[64];
    snprintf(label, sizeof label, "gen %s %ld", gens[g].kind, gens[g].a);
    ks_scene *sc;
    ks_model *m;
    if (text && !open_model(text, 0, &sc, &m)) {
      CHECK(m->planar, "%s: not planar", label);
      compare_model(label, m, 1, worst);
      ks_model_free(&m);
      ks_scene_free(&sc);
    }
    free(text);
  }
  printf("%d planar scenes and %zu generators; largest relative differences:", nplanar, sizeof gens / sizeof gens[0]);
  for (int k = 0; k < 6; k++) printf(" %s %.2g", group[k], worst[k]);
  printf("\n");
}

/* The output row at t of a run of m (integrator erk or bdf) with planar recursions on or off. */
static int run_row(const ks_model *m, int erk, int planar, double t, double rtol, double *row, int *ncol) {
  ks_error err = {0};
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = rtol;
  o.atol = 1e-3 * rtol;
  o.reactions = 1;
  o.formulation = KS_FORMULATION_JOINT;
  o.integrator = erk ? KS_INTEGRATOR_ERK : KS_INTEGRATOR_BDF;
  setenv("KS_JOINT_PLANAR", planar ? "1" : "0", 1); /* read at create (tuning.h) */
  ks_sim *s = NULL;
  int rc = ks_sim_create(m, &o, &s, &err);
  unsetenv("KS_JOINT_PLANAR");
  if (!rc) rc = ks_sim_advance(s, t, &err);
  if (!rc) {
    *ncol = ks_sim_ncolumns(s);
    rc = ks_sim_output_row_n(s, row, *ncol, &err);
  }
  CHECK(!rc, "run (%s, planar %d): %s", erk ? "erk" : "bdf", planar, err.text);
  ks_sim_free(&s);
  return rc;
}

/* Whole runs, BDF and ERK, planar against 3-D recursions: the scene files, then the generators. */
static void case_runs(const char *dir) {
  const double rtol = 1e-9, t_max = 0.5, tol = 1e-5;
  char *src[128];
  int is_path[128], ns = 0, nrun = 0;
  double worst = 0;
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  struct dirent *e;
  while (d && (e = readdir(d)) && ns < 120) {
    size_t len = strlen(e->d_name);
    if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
    src[ns] = malloc(strlen(dir) + len + 2);
    sprintf(src[ns], "%s/%s", dir, e->d_name);
    is_path[ns++] = 1;
  }
  if (d) closedir(d);
  for (size_t g = 0; g < sizeof gens / sizeof gens[0]; g++) {
    src[ns] = tu_gen_text(gens[g].kind, gens[g].a, gens[g].b);
    is_path[ns++] = 0;
  }
  src[ns] = strdup(mixed_scene);
  is_path[ns++] = 0;
  for (int k = 0; k < ns; k++) {
    ks_scene *sc;
    ks_model *m;
    if (!src[k] || open_model(src[k], is_path[k], &sc, &m)) continue;
    const char *label = is_path[k] ? strrchr(src[k], '/') + 1 : m->scene->name;
    int planar = 0;
    if (m->planar && m->joint_path) {
      ks_jtree T;
      planar = !ks_jtree_init(&T, m) && T.planar;
      ks_jtree_free(&T);
    }
    double t = fmin(t_max, m->scene->t_end); /* Andrews' squeezer: its own 0.03 s */
    for (int erk = 0; planar && erk < 2; erk++) {
      double *r1 = malloc(sizeof(double) * 4096), *r0 = malloc(sizeof(double) * 4096);
      int n1 = 0, n0 = 0;
      if (!run_row(m, erk, 1, t, rtol, r1, &n1) && !run_row(m, erk, 0, t, rtol, r0, &n0) && n1 == n0 && n1 <= 4096) {
        double scale = vmax(r0 + 1, n0 - 1) + 1e-300, dd = vdiff(r1 + 1, r0 + 1, n0 - 1);
        CHECK(dd <= tol * scale, "%s (%s): planar and 3-D runs differ by %.3g of %.3g at t = %g", label,
              erk ? "erk" : "bdf", dd, scale, t);
        worst = fmax(worst, dd / scale);
        if (getenv("TU_VERBOSE")) printf("%s %s %.3g\n", label, erk ? "erk" : "bdf", dd / scale);
        nrun++;
      }
      free(r1);
      free(r0);
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  for (int k = 0; k < ns; k++) free(src[k]);
  CHECK(nrun >= 18, "only %d run pairs", nrun);
  printf("%d run pairs (bdf, erk) at rtol %g: largest difference %.2g of the row's scale\n", nrun, rtol, worst);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_joint_planar recursions|runs SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "recursions")) case_recursions(argv[2]);
  else if (!strcmp(argv[1], "runs")) case_runs(argv[2]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("joint_planar");
}
