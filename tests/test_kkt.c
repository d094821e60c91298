/* The maximal coordinates' saddle-point system (lib/src/model/kkt.c):
 *     [ W  Jᵀ ] [x]   [f]
 *     [ J  0  ] [y] = [g]
 * against the same matrix written out densely from the model's arrays and
 * the active rows' Jacobian (ks_maximal_rows), on the repository's scenes
 * (loops with dependent rows, prismatic, springs, particles). Checked:
 *   solve: the residual ‖K z − b‖ of a random right-hand side at round-off,
 *     for the mass and the metric weights, and after a refactorisation at a
 *     second configuration (the same pattern, new values);
 *   rows off: a row switched off (J row zero, 1 on its diagonal) gives
 *     y_a = b_a and the residual of that reduced matrix at round-off;
 *   closed form: a uniform rod (mass m, length L) hinged at one end, at rest
 *     and horizontal under gravity g: angular acceleration 3 g / (2 L), mass
 *     centre acceleration 3 g / 4 downwards, hinge load m g / 4 upwards.
 *
 *   test_kkt solve|rows_off|rod SCENE_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/kkt.h"
#include "model/maximal.h"
#include "testrand.h"
#include "testutil.h"

/* Speed index of entry e (0..11, parent then child, 6 each) of active row a's
 * Jacobian, -1 where there is no speed (ground, a particle's rotation). */
static int speed_of(const ks_model *m, int a, int e) {
  int j = m->row_joint[m->active_row[a]];
  int b = e < 6 ? m->joint_parent[j] : m->joint_child[j];
  if (b < 0 || (m->body_particle[b] && e % 6 >= 3)) return -1;
  return m->body_vadr[b] + e % 6;
}

/* The dense K (n x n, row-major, n = nv + na) of weight w from rowJ; rows with
 * on[a] == 0 (on may be NULL) get J = 0 and 1 on the diagonal. */
static void dense_kkt(const ks_model *m, const double *rowJ, ks_kkt_weight w, const int *on, double *K) {
  const int nv = m->nv, na = m->nrow_active, n = nv + na;
  memset(K, 0, sizeof(double) * (size_t)n * (size_t)n);
  for (int b = 0; b < m->nbody; b++) {
    int o = m->body_vadr[b];
    for (int i = 0; i < 3; i++) K[(o + i) * n + o + i] = w == KS_KKT_MASS ? m->body_mass[b] : 1.0;
    if (m->body_particle[b]) continue;
    for (int i = 0; i < 3; i++)
      for (int k = 0; k < 3; k++)
        K[(o + 3 + i) * n + o + 3 + k] = w == KS_KKT_MASS ? m->body_inertia[9 * b + 3 * i + k]
                                                          : (i == k ? m->length_scale * m->length_scale : 0.0);
  }
  for (int a = 0; a < na; a++) {
    if (on && !on[a]) {
      K[(nv + a) * n + nv + a] = 1.0;
      continue;
    }
    for (int e = 0; e < 12; e++) {
      int s = speed_of(m, a, e);
      if (s < 0) continue;
      K[(nv + a) * n + s] += rowJ[12 * a + e];
      K[s * n + nv + a] += rowJ[12 * a + e];
    }
  }
}

/* Backward error bound of the checks: KLU's LU with partial (threshold)
 * pivoting is backward stable, ‖K z − b‖ ≲ c n eps ‖K‖ ‖z‖ with n <= 83 here
 * (1.8e-14 for c = 1); 1e-13 leaves a factor ~5 for pivot growth and the
 * solve's own round-off (observed <= 1e-16). A sign error in one entry of J
 * or Jᵀ gives O(1). */
#define BACKWARD_TOL 1e-13

static const char *const scenes[] = {"four_bar.json", "slider_crank.json", "iftomm_bricard.json",
                                     "iftomm_flyball_governor.json", "iftomm_simple_pendulum.json",
                                     "iftomm_andrews.json", "double_pendulum.json"};

/* A random state near q0 (positions moved by ~0.05, quaternions renormalised) for refactorisation. */
static void perturbed(const ks_model *m, double *q) {
  memcpy(q, m->q0, sizeof(double) * (size_t)m->nq);
  for (int b = 0; b < m->nbody; b++) {
    double *qb = q + m->body_qadr[b];
    for (int i = 0; i < 3; i++) qb[i] += 0.05 * tu_rnd();
    if (m->body_particle[b]) continue;
    for (int i = 3; i < 7; i++) qb[i] += 0.05 * tu_rnd();
    ks_quat_normalize(qb + 3);
  }
}

/* Solve random right-hand sides, mass and metric, at q0 and after a refactorisation. */
static void test_solve(const char *dir) {
  tu_rnd_seed(12345);
  for (size_t s = 0; s < sizeof scenes / sizeof scenes[0]; s++) {
    char *path = tu_strf("%s/%s", dir, scenes[s]);
    ks_scene *sc;
    ks_model *m;
    if (tu_model_open(path, 1, &sc, &m)) {
      free(path);
      continue;
    }
    ks_maximal e;
    CHECK(!ks_maximal_init(&e, m), "%s: init", scenes[s]);
    const int n = m->nv + m->nrow_active;
    double *K = malloc(sizeof(double) * (size_t)n * (size_t)n), *b = malloc(sizeof(double) * (size_t)n);
    double *z = malloc(sizeof(double) * (size_t)n), *q = malloc(sizeof(double) * (size_t)m->nq);
    ks_kkt k;
    memset(&k, 0, sizeof k); /* built on its first factorisation */
    for (int pass = 0; pass < 4; pass++) { /* q0 mass, q0 metric, moved mass (refactor), moved metric */
      ks_kkt_weight w = pass % 2 ? KS_KKT_METRIC : KS_KKT_MASS;
      if (pass < 2) memcpy(q, m->q0, sizeof(double) * (size_t)m->nq);
      else if (pass == 2) perturbed(m, q);
      ks_maximal_kinematics(&e, q, NULL);
      ks_maximal_rows(&e);
      int rc = ks_kkt_factor(&k, m, e.rowJ, w);
      CHECK(rc == 0, "%s pass %d: factor %d", scenes[s], pass, rc);
      if (rc) break;
      CHECK(k.n == n, "%s: size %lld, want %d", scenes[s], (long long)k.n, n);
      for (int i = 0; i < n; i++) b[i] = z[i] = tu_rnd();
      CHECK(!ks_kkt_solve(&k, z), "%s: solve", scenes[s]);
      dense_kkt(m, e.rowJ, w, NULL, K);
      double be = tu_backward_error(K, z, b, n);
      printf("%-30s n %3d %s %s: backward error %.2e\n", scenes[s], n, pass % 2 ? "metric" : "mass  ",
             pass < 2 ? "q0   " : "moved", be);
      CHECK(be < BACKWARD_TOL, "%s pass %d: backward error %.3g", scenes[s], pass, be);
    }
    ks_kkt_free(&k);
    ks_maximal_free(&e);
    free(K); free(b); free(z); free(q); free(path);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
}

/* Each loop-block row switched off in turn (its J row zeroed as callers do). */
static void test_rows_off(const char *dir) {
  tu_rnd_seed(777);
  for (size_t s = 0; s < sizeof scenes / sizeof scenes[0]; s++) {
    char *path = tu_strf("%s/%s", dir, scenes[s]);
    ks_scene *sc;
    ks_model *m;
    if (tu_model_open(path, 1, &sc, &m)) {
      free(path);
      continue;
    }
    ks_maximal e;
    ks_maximal_init(&e, m);
    const int nv = m->nv, na = m->nrow_active, n = nv + na;
    double *K = malloc(sizeof(double) * (size_t)n * (size_t)n), *b = malloc(sizeof(double) * (size_t)n);
    double *z = malloc(sizeof(double) * (size_t)n), *J = malloc(sizeof(double) * 12 * (size_t)(na + 1));
    int *on = malloc(sizeof(int) * (size_t)(na + 1));
    ks_kkt k;
    memset(&k, 0, sizeof k);
    ks_maximal_kinematics(&e, m->q0, NULL);
    ks_maximal_rows(&e);
    int tried = 0, solved = 0;
    for (int a = 0; a < na; a++) {
      if (m->joint_block[m->row_joint[m->active_row[a]]] < 0) continue;
      tried++;
      for (int i = 0; i < na; i++) on[i] = i != a;
      memcpy(J, e.rowJ, sizeof(double) * 12 * (size_t)na);
      memset(J + 12 * a, 0, 12 * sizeof(double));
      if (ks_kkt_factor_rows(&k, m, J, KS_KKT_MASS, on)) {
        /* a tree of the loop may need the row: only a singular report is allowed, never a wrong solve */
        continue;
      }
      for (int i = 0; i < n; i++) b[i] = z[i] = tu_rnd();
      solved++;
      ks_kkt_solve(&k, z);
      dense_kkt(m, J, KS_KKT_MASS, on, K);
      double be = tu_backward_error(K, z, b, n);
      CHECK(be < BACKWARD_TOL, "%s row %d off: backward error %.3g", scenes[s], a, be);
      CHECK(z[nv + a] == b[nv + a], "%s row %d off: y_a %.17g, want b_a %.17g", scenes[s], a, z[nv + a], b[nv + a]);
    }
    printf("%-30s %d loop rows switched off in turn, %d of them solvable\n", scenes[s], tried, solved);
    CHECK(solved > 0 || tried == 0, "%s: no row could be switched off", scenes[s]);
    ks_kkt_free(&k);
    ks_maximal_free(&e);
    free(K); free(b); free(z); free(J); free(on); free(path);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
}

/* A uniform rod hinged at one end, at rest and horizontal (closed form). */
static void test_rod(void) {
  const double g = 9.81, mass = 2.0, L = 1.5, Iz = mass * L * L / 12;
  char *text = tu_strf(
      "{\"name\": \"rod\", \"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"rod\", \"mass\": %.17g, \"inertia\": [1e-4, %.17g, %.17g]}],"
      " \"joints\": [{\"name\": \"hinge\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod\","
      " \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [%.17g, 0, 0]}, \"q0\": 0, \"u0\": 0}],"
      " \"forces\": [], \"simulation\": {\"t_end\": 1, \"dt_out\": 0.1}}",
      -g, mass, Iz, Iz, -L / 2);
  ks_scene *sc;
  ks_model *m;
  if (tu_model_open(text, 0, &sc, &m)) {
    free(text);
    return;
  }
  ks_maximal e;
  ks_maximal_init(&e, m);
  ks_maximal_kinematics(&e, m->q0, m->v0);
  ks_maximal_rows(&e);
  ks_maximal_gamma(&e);
  ks_maximal_forces(&e, 0, m->q0, m->v0);
  const int nv = m->nv, na = m->nrow_active, n = nv + na;
  double *z = malloc(sizeof(double) * (size_t)n), *JT = calloc((size_t)nv, sizeof(double));
  for (int i = 0; i < nv; i++) z[i] = e.force[i];
  for (int a = 0; a < na; a++) z[nv + a] = -e.gamma[a];
  ks_kkt k;
  memset(&k, 0, sizeof k);
  CHECK(!ks_kkt_factor(&k, m, e.rowJ, KS_KKT_MASS) && !ks_kkt_solve(&k, z), "rod: factor/solve");
  for (int a = 0; a < na; a++) /* Jᵀ y: the constraint's generalised force, = f − W x */
    for (int c = 0; c < 12; c++) {
      int s = speed_of(m, a, c);
      if (s >= 0) JT[s] += e.rowJ[12 * a + c] * z[nv + a];
    }
  /* world angular acceleration: R ω̇_body (the rod lies along x, R = I at q0) */
  double R[9], alpha[3];
  ks_quat_to_mat(R, m->q0 + 3);
  ks_mat3_mulvec(alpha, R, z + 3);
  /* conditioning: K has entries from Iz = 0.375 to 1, solve error ~1e-15; 1e-12 of g is far below a wrong term */
  const double tol = 1e-12 * g;
  printf("rod: alpha_z %.15g (want %.15g), a_y %.15g (want %.15g), hinge load y %.15g (want %.15g)\n", alpha[2],
         -1.5 * g / L, z[1], -0.75 * g, -JT[1], mass * g / 4);
  CHECK(fabs(alpha[2] + 1.5 * g / L) < tol / L, "rod: angular acceleration %.17g, want %.17g", alpha[2], -1.5 * g / L);
  CHECK(fabs(alpha[0]) < tol && fabs(alpha[1]) < tol, "rod: out-of-plane angular acceleration");
  CHECK(fabs(z[1] + 0.75 * g) < tol && fabs(z[0]) < tol && fabs(z[2]) < tol, "rod: mass centre acceleration (%g %g %g)",
        z[0], z[1], z[2]);
  /* the hinge's load on the rod, −Jᵀy (Jᵀ y = f − W x): m g / 4 up, nothing along x */
  CHECK(fabs(-JT[1] - mass * g / 4) < tol * mass && fabs(JT[0]) < tol * mass && fabs(JT[2]) < tol * mass,
        "rod: hinge load (%g %g %g), want (0 %g 0)", -JT[0], -JT[1], -JT[2], mass * g / 4);
  ks_kkt_free(&k);
  ks_maximal_free(&e);
  free(z); free(JT); free(text);
  ks_model_free(&m);
  ks_scene_free(&sc);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_kkt solve|rows_off|rod SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "solve")) test_solve(argv[2]);
  else if (!strcmp(argv[1], "rows_off")) test_rows_off(argv[2]);
  else if (!strcmp(argv[1], "rod")) test_rod();
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("kkt");
}
