/* The joint-coordinate recursions (lib/src joint_tree.c) against
 * independent answers, Pinocchio-crba style: on a tree of every joint type
 * (revolute with a tilted frame, spherical, prismatic, universal,
 * cylindrical, planar, free, fixed, a reversed cylindrical (parent outboard), a floating rigid
 * root and a floating particle; full inertia tensors, a joint torque and two
 * springs) at random states (testrand.h):
 *   M(q) rebuilt from inverse-dynamics columns (tau(e_k) - tau(0)) is
 *   symmetric and positive definite and gives ½ uᵀ M u = the bodies' kinetic
 *   energy from their twists; the articulated-body solve against a dense LU
 *   solve of M; forward dynamics against M u̇ = f - C and inverse dynamics
 *   (tau(u̇) = 0); the energy rate along the forward-dynamics motion
 *   (central differences of kinetic + gravity + spring energy) equals the
 *   joint torque's power; the twists against differences of the poses along
 *   q̇ = K(q) u; q̇'s quaternion rows against ½ p ⊗ (0, ω); point velocities,
 *   body ω and generalized point forces of the factorisation against
 *   differences and virtual power; Newton-Euler on every body after forward
 *   dynamics (accelerations from differences of the twists, the joint loads
 *   of ks_jtree_joint_load, gravity, torque, springs);
 * and a single pendulum against its closed form (M = I + m d²,
 * θ̈ = (τ - m g d cos θ) / M, the pin load m (a - g) with no moment), on the
 * planar recursions and on the 3-D ones (the planar against the 3-D on every
 * planar scene: test_joint_planar.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "joint_tree.h"
#include "spatial.h"
#include "testrand.h"
#include "testutil.h"

static const char tree_scene[] =
    "{\"name\": \"tree\", \"gravity\": [0.3, -9.81, 0.5], \"bodies\": [\n"
    " {\"name\": \"A\", \"mass\": 1.2, \"inertia\": [0.05, 0.09, 0.1, 0.002, -0.001, 0.003]},\n"
    " {\"name\": \"B\", \"mass\": 0.8, \"inertia\": [0.02, 0.05, 0.04]},\n"
    " {\"name\": \"C\", \"mass\": 0.5, \"inertia\": [0.01, 0.02, 0.015, 0.001, 0.0, -0.002]},\n"
    " {\"name\": \"D\", \"mass\": 0.7, \"inertia\": [0.03, 0.025, 0.05]},\n"
    " {\"name\": \"E\", \"mass\": 0.4, \"inertia\": [0.012, 0.01, 0.02]},\n"
    " {\"name\": \"F\", \"mass\": 0.6, \"inertia\": [0.02, 0.03, 0.04, -0.001, 0.002, 0.0]},\n"
    " {\"name\": \"G\", \"mass\": 0.3, \"inertia\": [0.005, 0.006, 0.007]},\n"
    " {\"name\": \"H\", \"mass\": 0.9, \"inertia\": [0.04, 0.03, 0.02]},\n"
    " {\"name\": \"K\", \"mass\": 1.1, \"inertia\": [0.05, 0.06, 0.02]},\n"
    " {\"name\": \"float\", \"mass\": 2.0, \"inertia\": [0.15, 0.2, 0.3, 0.01, 0.0, 0.02], \"position\": [2, 0, 0]},\n"
    " {\"name\": \"pt\", \"mass\": 0.25, \"position\": [0, 2, 0]}],\n"
    " \"joints\": [\n"
    " {\"name\": \"jA\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"A\","
    "  \"parent_frame\": {\"position\": [0.1, 0.2, 0], \"rotation\": [0.9238795325112867, 0.3826834323650898, 0, 0]},"
    "  \"child_frame\": {\"position\": [-0.3, 0, 0]}, \"q0\": 0.3, \"u0\": 0},\n"
    " {\"name\": \"jB\", \"type\": \"spherical\", \"parent\": \"A\", \"child\": \"B\","
    "  \"parent_frame\": {\"position\": [0.3, 0, 0]}, \"child_frame\": {\"position\": [-0.2, 0.05, 0],"
    "  \"rotation\": [0.8660254037844387, 0, 0.5, 0]}},\n"
    " {\"name\": \"jC\", \"type\": \"prismatic\", \"parent\": \"B\", \"child\": \"C\","
    "  \"parent_frame\": {\"position\": [0.2, 0, 0], \"rotation\": [0.7071067811865476, 0, 0.7071067811865476, 0]},"
    "  \"child_frame\": {\"position\": [0, 0, -0.1]}, \"q0\": 0.1, \"u0\": 0},\n"
    " {\"name\": \"jD\", \"type\": \"universal\", \"parent\": \"A\", \"child\": \"D\","
    "  \"parent_frame\": {\"position\": [0.0, 0.1, 0.1]}, \"child_frame\": {\"position\": [-0.25, 0, 0]}, \"q0\": [0.2, -0.3]},\n"
    " {\"name\": \"jE\", \"type\": \"cylindrical\", \"parent\": \"D\", \"child\": \"E\","
    "  \"parent_frame\": {\"position\": [0.25, 0, 0]}, \"child_frame\": {\"position\": [0, 0, -0.15],"
    "  \"rotation\": [0.9659258262890683, 0.2588190451025208, 0, 0]}, \"q0\": [0.05, 0.4]},\n"
    " {\"name\": \"jF\", \"type\": \"planar\", \"parent\": \"C\", \"child\": \"F\","
    "  \"parent_frame\": {\"position\": [0, 0.1, 0.1]}, \"child_frame\": {\"position\": [-0.1, 0, 0]}, \"q0\": [0.1, 0.0, 0.5]},\n"
    " {\"name\": \"jG\", \"type\": \"free\", \"parent\": \"E\", \"child\": \"G\","
    "  \"parent_frame\": {\"position\": [0, 0, 0.15]}, \"child_frame\": {\"position\": [0, -0.1, 0]}},\n"
    " {\"name\": \"jH\", \"type\": \"fixed\", \"parent\": \"B\", \"child\": \"H\","
    "  \"parent_frame\": {\"position\": [0, 0.2, 0]}, \"child_frame\": {\"position\": [0, -0.2, 0],"
    "  \"rotation\": [0.7071067811865476, 0, 0, 0.7071067811865476]}},\n"
    " {\"name\": \"jK\", \"type\": \"cylindrical\", \"parent\": \"K\", \"child\": \"D\","
    "  \"parent_frame\": {\"position\": [0.4, 0, 0], \"rotation\": [0.9238795325112867, 0, 0.3826834323650898, 0]},"
    "  \"child_frame\": {\"position\": [0.1, 0, -0.1]}, \"q0\": [0.1, 0.2]}],\n"
    " \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"jA\", \"value\": 0.7},\n"
    "  {\"type\": \"spring\", \"body1\": \"B\", \"point1\": [0.1, 0, 0], \"body2\": \"G\", \"point2\": [0, 0.05, 0],"
    "   \"stiffness\": 20, \"damping\": 0, \"rest_length\": 0.3},\n"
    "  {\"type\": \"spring\", \"body1\": \"ground\", \"point1\": [0, 2.5, 0], \"body2\": \"pt\", \"point2\": [0, 0, 0],"
    "   \"stiffness\": 5, \"damping\": 0, \"rest_length\": 0.2}],\n"
    " \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}\n";

typedef struct {
  ks_scene *s;
  ks_model *m;
  ks_jtree T;
} fixture;

static int open_tree(fixture *f, const char *text) {
  memset(f, 0, sizeof *f);
  ks_error err = {0};
  int rc = ks_scene_load_string(text, "tree", &f->s, &err);
  if (!rc) rc = ks_model_compile(f->s, &f->m, &err);
  CHECK(!rc, "scene: %s", err.text);
  if (rc) return -1;
  rc = ks_jtree_init(&f->T, f->m);
  CHECK(!rc, "ks_jtree_init: %d", rc);
  return rc;
}

static void close_tree(fixture *f) {
  ks_jtree_free(&f->T);
  ks_model_free(&f->m);
  ks_scene_free(&f->s);
}

/* Random coordinates (angles and displacements in [-1, 1], unit quaternions) and speeds. */
static void random_state(const ks_jtree *T, double *q, double *u) {
  for (int i = 0; i < T->n; i++) {
    double *qi = q + T->node_qadr[i];
    for (int k = 0; k < T->node_nlin[i]; k++) qi[k] = tu_rnd();
    if (T->node_quat[i] >= 0) tu_rnd_quat(qi + T->node_nlin[i]);
  }
  for (int k = 0; k < T->nu; k++) u[k] = tu_rnd();
}

/* tau = M ud + C - f at (q, u). */
static void inverse(ks_jtree *T, const double *q, const double *u, const double *ud, double *tau) {
  ks_jtree_positions(T, q);
  ks_jtree_velocities(T, q, u);
  ks_jtree_applied(T, 0.0);
  ks_jtree_inverse_dynamics(T, q, u, ud, tau);
}

/* M (nu x nu, column-major) from inverse-dynamics columns. */
static void mass_matrix(ks_jtree *T, const double *q, const double *u, double *M) {
  int n = T->nu;
  double *e = calloc((size_t)n, sizeof(double)), *t0 = malloc(sizeof(double) * (size_t)n);
  inverse(T, q, u, e, t0);
  for (int k = 0; k < n; k++) {
    e[k] = 1;
    inverse(T, q, u, e, M + (size_t)k * n);
    e[k] = 0;
    for (int i = 0; i < n; i++) M[(size_t)k * n + i] -= t0[i];
  }
  free(e);
  free(t0);
}

/* Solve A x = b (n x n column-major, copied) by Gaussian elimination with partial pivoting. */
static void dense_solve(int n, const double *A0, const double *b, double *x) {
  double *A = malloc(sizeof(double) * (size_t)n * n);
  memcpy(A, A0, sizeof(double) * (size_t)n * n);
  memcpy(x, b, sizeof(double) * (size_t)n);
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(A[(size_t)c * n + r]) > fabs(A[(size_t)c * n + p])) p = r;
    for (int k = 0; k < n; k++) {
      double t = A[(size_t)k * n + c];
      A[(size_t)k * n + c] = A[(size_t)k * n + p];
      A[(size_t)k * n + p] = t;
    }
    double t = x[c];
    x[c] = x[p];
    x[p] = t;
    for (int r = c + 1; r < n; r++) {
      double l = A[(size_t)c * n + r] / A[(size_t)c * n + c];
      for (int k = c; k < n; k++) A[(size_t)k * n + r] -= l * A[(size_t)k * n + c];
      x[r] -= l * x[c];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    for (int k = c + 1; k < n; k++) x[c] -= A[(size_t)k * n + c] * x[k];
    x[c] /= A[(size_t)c * n + c];
  }
  free(A);
}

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

/* Kinetic energy from the bodies' twists at the tree's current poses and twists. */
static double kinetic(const ks_jtree *T) {
  const ks_model *m = T->m;
  double E = 0;
  for (int i = 0; i < T->n; i++) {
    int b = T->node_body[i];
    const double *R = T->xR + 9 * i, *v = T->xv + 3 * i, *w = T->xw + 3 * i, *I = m->body_inertia + 9 * b;
    double wb[3], Iw[3];
    ks_mat3_tmulvec(wb, R, w); /* body axes */
    ks_mat3_mulvec(Iw, I, wb);
    E += 0.5 * m->body_mass[b] * ks_vec3_dot(v, v) + 0.5 * ks_vec3_dot(wb, Iw);
  }
  return E;
}

/* World position of the point at body-axes offset s on body b (-1: s), at the tree's poses. */
static void point(const ks_jtree *T, int b, const double *s, double x[3]) {
  if (b < 0) {
    memcpy(x, s, 3 * sizeof(double));
    return;
  }
  int i = T->body_node[b];
  ks_mat3_mulvec(x, T->xR + 9 * i, s);
  ks_vec3_add(x, x, T->xr + 3 * i);
}

/* Potential energy: gravity and springs, at the tree's poses. */
static double potential(const ks_jtree *T) {
  const ks_model *m = T->m;
  double E = 0;
  for (int i = 0; i < T->n; i++) E -= m->body_mass[T->node_body[i]] * ks_vec3_dot(m->gravity, T->xr + 3 * i);
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] != KS_FORCE_SPRING) continue;
    double x1[3], x2[3], d[3];
    point(T, m->force_body[2 * k], m->force_point + 6 * k, x1);
    point(T, m->force_body[2 * k + 1], m->force_point + 6 * k + 3, x2);
    ks_vec3_sub(d, x2, x1);
    double e = ks_vec3_norm(d) - m->force_spring[3 * k + 2];
    E += 0.5 * m->force_spring[3 * k] * e * e;
  }
  return E;
}

/* The state moved by s along the motion: q + s K(q) u, u + s ud. */
static void along(const ks_jtree *T, const double *q, const double *u, const double *ud, double s, double *qs,
                  double *us) {
  ks_jtree_qdot(T, q, u, qs);
  for (int k = 0; k < T->nq; k++) qs[k] = q[k] + s * qs[k];
  for (int k = 0; k < T->nu; k++) us[k] = u[k] + s * ud[k];
}

/* Newton-Euler on every body after forward dynamics at (q, u) -> ud: the
 * accelerations from differences of the twists along the motion, the loads
 * of every tree joint (ks_jtree_joint_load: parent on child, moment about
 * the child frame's origin) with gravity, the joint torque and the springs:
 * m a = ΣF and I α + ω x I ω = ΣM (about the mass centre, world). */
static void newton_euler(ks_jtree *T, const double *q, const double *u, const double *ud, int trial) {
  const ks_model *m = T->m;
  int nb = m->nbody;
  double *F = calloc(6 * (size_t)nb, sizeof(double)); /* per body: moment about its centre, force */
  double *qs = malloc(sizeof(double) * T->nq), *us = malloc(sizeof(double) * T->nu), dummy[64];
  CHECK(!ks_jtree_forward_dynamics(T, 0.0, q, u, dummy), "forward dynamics");
  ks_jtree_loads(T);
  /* joint loads, gravity, torque and springs at the poses of q */
  for (int j = 0; j < m->njoint; j++) {
    if (T->joint_node[j] < 0) continue;
    double Fj[3], Mj[3], xo[3];
    ks_jtree_joint_load(T, T->joint_node[j], Fj, Mj);
    point(T, m->joint_child[j], m->joint_cpos + 3 * j, xo); /* the child frame's origin */
    for (int side = 0; side < 2; side++) {
      int b = side ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      double sg = side ? 1 : -1, arm[3], mo[3];
      ks_vec3_sub(arm, xo, T->xr + 3 * T->body_node[b]);
      ks_vec3_cross(mo, arm, Fj);
      for (int a = 0; a < 3; a++) {
        F[6 * b + a] += sg * (Mj[a] + mo[a]);
        F[6 * b + 3 + a] += sg * Fj[a];
      }
    }
  }
  for (int b = 0; b < nb; b++)
    for (int a = 0; a < 3; a++) F[6 * b + 3 + a] += m->body_mass[b] * m->gravity[a];
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] == KS_FORCE_JOINT_TORQUE) { /* about the parent frame's z, child +, parent - */
      int j = m->force_joint[k], bp = m->joint_parent[j], bc = m->joint_child[j];
      double FPz[3], Rp[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, Fr[9];
      if (bp >= 0) memcpy(Rp, T->xR + 9 * T->body_node[bp], sizeof Rp);
      ks_mat3_mul(Fr, Rp, m->joint_prot + 9 * j);
      for (int a = 0; a < 3; a++) FPz[a] = Fr[3 * a + 2] * m->force_value[k];
      for (int a = 0; a < 3; a++) {
        if (bc >= 0) F[6 * bc + a] += FPz[a];
        if (bp >= 0) F[6 * bp + a] -= FPz[a];
      }
    } else { /* springs without damping: k (len - l0) along the line */
      int b1 = m->force_body[2 * k], b2 = m->force_body[2 * k + 1];
      double x1[3], x2[3], d[3];
      point(T, b1, m->force_point + 6 * k, x1);
      point(T, b2, m->force_point + 6 * k + 3, x2);
      ks_vec3_sub(d, x2, x1);
      double len = ks_vec3_norm(d), ten = m->force_spring[3 * k] * (len - m->force_spring[3 * k + 2]) / len;
      for (int side = 0; side < 2; side++) {
        int b = side ? b2 : b1;
        if (b < 0) continue;
        double f[3], arm[3], mo[3];
        ks_vec3_scale(f, d, side ? -ten : ten);
        ks_vec3_sub(arm, side ? x2 : x1, T->xr + 3 * T->body_node[b]);
        ks_vec3_cross(mo, arm, f);
        for (int a = 0; a < 3; a++) {
          F[6 * b + a] += mo[a];
          F[6 * b + 3 + a] += f[a];
        }
      }
    }
  }
  /* twists now and their rates by differences */
  double *v0 = malloc(sizeof(double) * 6 * (size_t)nb), *dv = calloc(6 * (size_t)nb, sizeof(double));
  double *R0 = malloc(sizeof(double) * 9 * (size_t)nb);
  for (int b = 0; b < nb; b++) {
    int i = T->body_node[b];
    memcpy(v0 + 6 * b, T->xw + 3 * i, 3 * sizeof(double));
    memcpy(v0 + 6 * b + 3, T->xv + 3 * i, 3 * sizeof(double));
    memcpy(R0 + 9 * b, T->xR + 9 * i, 9 * sizeof(double));
  }
  const double h = 1e-4, c4[4] = {1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12}, sh[4] = {-2, -1, 1, 2};
  for (int s = 0; s < 4; s++) {
    along(T, q, u, ud, sh[s] * h, qs, us);
    ks_jtree_positions(T, qs);
    ks_jtree_velocities(T, qs, us);
    for (int b = 0; b < nb; b++) {
      int i = T->body_node[b];
      for (int a = 0; a < 3; a++) {
        dv[6 * b + a] += c4[s] * T->xw[3 * i + a] / h;
        dv[6 * b + 3 + a] += c4[s] * T->xv[3 * i + a] / h;
      }
    }
  }
  for (int b = 0; b < nb; b++) {
    const double *w = v0 + 6 * b, *al = dv + 6 * b, *acc = dv + 6 * b + 3, *R = R0 + 9 * b;
    double wb[3], alb[3], h1[3], n1[3], gy[3], nw[3], ef[3], em[3];
    ks_mat3_tmulvec(wb, R, w);
    ks_mat3_tmulvec(alb, R, al);
    ks_mat3_mulvec(h1, m->body_inertia + 9 * b, wb);
    ks_mat3_mulvec(n1, m->body_inertia + 9 * b, alb);
    ks_vec3_cross(gy, wb, h1);
    ks_vec3_add(n1, n1, gy);
    ks_mat3_mulvec(nw, R, n1);
    double scale = 1;
    for (int a = 0; a < 3; a++) {
      ef[a] = m->body_mass[b] * acc[a] - F[6 * b + 3 + a];
      em[a] = m->body_particle[b] ? F[6 * b + a] : nw[a] - F[6 * b + a];
      scale = fmax(scale, fabs(F[6 * b + 3 + a]));
    }
    CHECK(vmax(ef, 3) < 1e-9 * scale && vmax(em, 3) < 1e-9 * scale,
          "trial %d body %d: Newton-Euler residual force %g, moment %g", trial, b, vmax(ef, 3), vmax(em, 3));
  }
  free(F); free(qs); free(us); free(v0); free(dv); free(R0);
}

/* The random-state checks on the tree. */
static void check_tree(void) {
  fixture f;
  if (open_tree(&f, tree_scene)) return;
  ks_jtree *T = &f.T;
  const ks_model *m = f.m;
  int n = T->nu, nq = T->nq;
  CHECK(T->n == 11 && T->nquat == 3, "tree: %d nodes, %d quaternions", T->n, T->nquat);
  /* speeds: 1 + 3 + 1 + 2 + 2 + 3 + 6 + 0 + 2 + 6 + 3 */
  CHECK(n == 29, "tree: %d speeds, expected 29", n);
  int rev = 0;
  for (int i = 0; i < T->n; i++) rev += T->node_rev[i];
  CHECK(rev == 1, "tree: %d reversed nodes, expected 1 (jK)", rev);
  double *q = malloc(sizeof(double) * nq), *u = malloc(sizeof(double) * n), *ud = malloc(sizeof(double) * n);
  double *M = malloc(sizeof(double) * n * n), *tau = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
  double *y = malloc(sizeof(double) * n), *t0 = malloc(sizeof(double) * n), *zero = calloc(n, sizeof(double));
  double *qs = malloc(sizeof(double) * nq), *us = malloc(sizeof(double) * n), *qd = malloc(sizeof(double) * nq);
  tu_rnd_seed(4242);
  for (int trial = 0; trial < 20; trial++) {
    random_state(T, q, u);
    mass_matrix(T, q, u, M);
    double Mmax = vmax(M, n * n), asym = 0;
    for (int i = 0; i < n; i++)
      for (int k = 0; k < n; k++) asym = fmax(asym, fabs(M[(size_t)k * n + i] - M[(size_t)i * n + k]));
    CHECK(asym <= 1e-13 * Mmax, "trial %d: M not symmetric: %g of %g", trial, asym, Mmax);
    /* positive definite: Cholesky succeeds */
    double *L = malloc(sizeof(double) * n * n);
    memcpy(L, M, sizeof(double) * n * n);
    int spd = 1;
    for (int c = 0; c < n && spd; c++) {
      for (int k = 0; k < c; k++)
        for (int r = c; r < n; r++) L[(size_t)c * n + r] -= L[(size_t)k * n + r] * L[(size_t)k * n + c];
      if (!(L[(size_t)c * n + c] > 0)) spd = 0;
      double d = sqrt(L[(size_t)c * n + c]);
      for (int r = c; r < n; r++) L[(size_t)c * n + r] /= d;
    }
    free(L);
    CHECK(spd, "trial %d: M not positive definite", trial);
    /* ½ uᵀ M u = kinetic energy of the twists */
    inverse(T, q, u, zero, t0);
    double ke = kinetic(T), uMu = 0;
    for (int i = 0; i < n; i++)
      for (int k = 0; k < n; k++) uMu += u[i] * M[(size_t)k * n + i] * u[k];
    CHECK(fabs(0.5 * uMu - ke) <= 1e-12 * ke, "trial %d: ½ uᵀ M u = %.15g, kinetic energy %.15g", trial, 0.5 * uMu, ke);
    /* the articulated-body solve against dense LU */
    ks_jtree_positions(T, q);
    CHECK(!ks_jtree_factor(T), "trial %d: factor", trial);
    for (int k = 0; k < n; k++) tau[k] = tu_rnd();
    ks_jtree_solve(T, tau, x);
    dense_solve(n, M, tau, y);
    CHECK(vdiff(x, y, n) <= 1e-11 * vmax(y, n), "trial %d: M⁻¹ tau vs dense: %g of %g", trial, vdiff(x, y, n), vmax(y, n));
    memcpy(y, tau, sizeof(double) * n);
    ks_jtree_solve(T, y, y); /* aliasing allowed */
    CHECK(vdiff(x, y, n) == 0, "trial %d: in-place solve differs by %g", trial, vdiff(x, y, n));
    /* forward dynamics against M ud = -(C - f) and inverse dynamics */
    CHECK(!ks_jtree_forward_dynamics(T, 0.0, q, u, ud), "trial %d: forward dynamics", trial);
    for (int k = 0; k < n; k++) tau[k] = -t0[k];
    dense_solve(n, M, tau, y);
    CHECK(vdiff(ud, y, n) <= 1e-11 * vmax(y, n), "trial %d: forward dynamics vs dense: %g of %g", trial,
          vdiff(ud, y, n), vmax(y, n));
    inverse(T, q, u, ud, tau);
    CHECK(vmax(tau, n) <= 1e-11 * vmax(t0, n), "trial %d: tau(forward dynamics) = %g (C - f %g)", trial, vmax(tau, n),
          vmax(t0, n));
    /* energy rate along the motion = the joint torque's power */
    const double h = 1e-4, c4[4] = {1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12}, sh[4] = {-2, -1, 1, 2};
    double dE = 0;
    for (int s = 0; s < 4; s++) {
      along(T, q, u, ud, sh[s] * h, qs, us);
      ks_jtree_positions(T, qs);
      ks_jtree_velocities(T, qs, us);
      dE += c4[s] * (kinetic(T) + potential(T)) / h;
    }
    double power = 0.7 * u[T->node_uadr[T->joint_node[0]]];
    CHECK(fabs(dE - power) <= 1e-8 * (fabs(power) + ke), "trial %d: dE/dt %.12g, torque power %.12g", trial, dE, power);
    /* twists against differences of the poses along q̇ = K u */
    ks_jtree_positions(T, q);
    ks_jtree_velocities(T, q, u);
    double *xv = malloc(sizeof(double) * 3 * T->n), *xw = malloc(sizeof(double) * 3 * T->n);
    double *xr0 = calloc(3 * T->n, sizeof(double)), *dR = calloc(9 * T->n, sizeof(double)), *R0 = malloc(sizeof(double) * 9 * T->n);
    memcpy(xv, T->xv, sizeof(double) * 3 * T->n);
    memcpy(xw, T->xw, sizeof(double) * 3 * T->n);
    memcpy(R0, T->xR, sizeof(double) * 9 * T->n);
    for (int s = 0; s < 4; s++) {
      along(T, q, u, zero, sh[s] * h, qs, us);
      ks_jtree_positions(T, qs);
      for (int i = 0; i < 3 * T->n; i++) xr0[i] += c4[s] * T->xr[i] / h;
      for (int i = 0; i < 9 * T->n; i++) dR[i] += c4[s] * T->xR[i] / h;
    }
    for (int i = 0; i < T->n; i++) {
      double S[9];
      const double *Ri = R0 + 9 * i, *di = dR + 9 * i;
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) S[3 * a + b] = di[3 * a] * Ri[3 * b] + di[3 * a + 1] * Ri[3 * b + 1] + di[3 * a + 2] * Ri[3 * b + 2];
      double w[3] = {S[7], S[2], S[3]};
      CHECK(vdiff(xv + 3 * i, xr0 + 3 * i, 3) < 1e-9, "trial %d node %d: velocity vs differences %g", trial, i,
            vdiff(xv + 3 * i, xr0 + 3 * i, 3));
      CHECK(vdiff(xw + 3 * i, w, 3) < 1e-9, "trial %d node %d: ω vs Ṙ Rᵀ %g", trial, i, vdiff(xw + 3 * i, w, 3));
    }
    /* q̇'s quaternion rows: ½ p ⊗ (0, ω) */
    ks_jtree_qdot(T, q, u, qd);
    for (int i = 0; i < T->n; i++) {
      int oq = T->node_qadr[i], ou = T->node_uadr[i], nl = T->node_nlin[i];
      CHECK(vdiff(qd + oq, u + ou, nl) == 0, "node %d: linear q̇ != u", i);
      if (T->node_quat[i] < 0) continue;
      double w[4] = {0, u[ou + nl], u[ou + nl + 1], u[ou + nl + 2]}, pw[4];
      ks_quat_mul(pw, q + oq + nl, w);
      for (int a = 0; a < 4; a++) pw[a] *= 0.5;
      CHECK(vdiff(qd + oq + nl, pw, 4) < 1e-15, "node %d: quaternion q̇ vs ½ p ⊗ (0, ω): %g", i, vdiff(qd + oq + nl, pw, 4));
    }
    /* the factorisation's point velocities, body ω, generalized point forces */
    ks_jtree_positions(T, q);
    ks_jtree_velocities(T, q, u);
    ks_jtree_factor(T);
    for (int b = 0; b < m->nbody; b++) {
      int i = T->body_node[b];
      double s[3] = {tu_rnd(), tu_rnd(), tu_rnd()}, xw0[3], vj[3], wj[3], pv[3] = {0, 0, 0}, F[3] = {tu_rnd(), tu_rnd(), tu_rnd()};
      point(T, b, s, xw0);
      ks_jtree_point_velocity_f(T, b, xw0, u, vj);
      ks_jtree_body_omega_f(T, b, u, wj);
      for (int st = 0; st < 4; st++) {
        double xs[3];
        along(T, q, u, zero, sh[st] * h, qs, us);
        ks_jtree_positions(T, qs);
        point(T, b, s, xs);
        for (int a = 0; a < 3; a++) pv[a] += c4[st] * xs[a] / h;
      }
      ks_jtree_positions(T, q); /* back, for the next body's point (the factorisation is q's) */
      CHECK(vdiff(vj, pv, 3) < 1e-9, "trial %d body %d: point velocity vs differences %g", trial, b, vdiff(vj, pv, 3));
      CHECK(vdiff(wj, xw + 3 * i, 3) < 1e-13, "trial %d body %d: body ω %g", trial, b, vdiff(wj, xw + 3 * i, 3));
      for (int k = 0; k < n; k++) { tau[k] = 0; y[k] = tu_rnd(); }
      ks_jtree_point_force_f(T, b, xw0, F, tau);
      double vy[3], p1 = 0;
      ks_jtree_point_velocity_f(T, b, xw0, y, vy);
      for (int k = 0; k < n; k++) p1 += tau[k] * y[k];
      CHECK(fabs(p1 - ks_vec3_dot(F, vy)) < 1e-13, "trial %d body %d: (J^T F).y %.15g vs F.(J y) %.15g", trial, b, p1,
            ks_vec3_dot(F, vy));
    }
    free(xv); free(xw); free(xr0); free(dR); free(R0);
    newton_euler(T, q, u, ud, trial);
  }
  free(q); free(u); free(ud); free(M); free(tau); free(x); free(y); free(t0); free(zero); free(qs); free(us); free(qd);
  close_tree(&f);
}

/* A single pendulum against its closed form. */
static void check_pendulum(void) {
  const double mass = 1.7, d = 0.45, Izz = 0.06, g = 9.81, torque = 0.9;
  char text[1024];
  snprintf(text, sizeof text,
           "{\"name\": \"pendulum\", \"gravity\": [0, %.17g, 0], \"bodies\": [{\"name\": \"rod\", \"mass\": %.17g,"
           " \"inertia\": [0.001, %.17g, %.17g]}], \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\","
           " \"parent\": \"ground\", \"child\": \"rod\", \"parent_frame\": {\"position\": [0.2, 0.3, 0]},"
           " \"child_frame\": {\"position\": [%.17g, 0, 0]}, \"q0\": 0, \"u0\": 0}],"
           " \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"pin\", \"value\": %.17g}],"
           " \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}",
           -g, mass, Izz, Izz, -d, torque);
  fixture f;
  if (open_tree(&f, text)) return;
  ks_jtree *T = &f.T;
  CHECK(T->nu == 1 && T->nq == 1, "pendulum: %d speeds", T->nu);
  CHECK(T->planar, "pendulum: not on the planar recursions");
  for (int k = 0; k < 14; k++) {
    if (k == 7) ks_jtree_set_planar(T, 0); /* then the 3-D recursions */
    double th = -3 + k % 7, w = 0.5 * (k % 7) - 1.2, ud, zero = 0, M, tau0;
    inverse(T, &th, &w, &zero, &tau0);
    double one = 1, tau1;
    inverse(T, &th, &w, &one, &tau1);
    M = tau1 - tau0;
    double Mx = Izz + mass * d * d, udx = (torque - mass * g * d * cos(th)) / Mx;
    CHECK(fabs(M - Mx) <= 1e-14 * Mx, "pendulum θ %g: M %.17g, expected %.17g", th, M, Mx);
    CHECK(!ks_jtree_forward_dynamics(T, 0.0, &th, &w, &ud), "pendulum: forward dynamics");
    CHECK(fabs(ud - udx) <= 1e-13 * (fabs(udx) + 1), "pendulum θ %g: θ̈ %.17g, expected %.17g", th, ud, udx);
    /* the pin's load on the rod after forward dynamics: m (a - g), no moment */
    double F[3], Mo[3], c = cos(th), s = sin(th);
    ks_jtree_loads(T);
    ks_jtree_joint_load(T, 0, F, Mo);
    double a[3] = {-udx * d * s - w * w * d * c, udx * d * c - w * w * d * s, 0};
    double Fx[3] = {mass * a[0], mass * (a[1] + g), 0};
    CHECK(vdiff(F, Fx, 3) <= 1e-12 * (vmax(Fx, 3) + 1), "pendulum θ %g: pin force (%g %g %g), expected (%g %g %g)", th,
          F[0], F[1], F[2], Fx[0], Fx[1], Fx[2]);
    CHECK(vmax(Mo, 3) <= 1e-12, "pendulum θ %g: pin moment (%g %g %g), expected 0", th, Mo[0], Mo[1], Mo[2]);
    CHECK(fabs(T->xr[0] - (0.2 + d * c)) < 1e-15 && fabs(T->xr[1] - (0.3 + d * s)) < 1e-15, "pendulum: centre");
  }
  close_tree(&f);
}

int main(void) {
  check_pendulum();
  check_tree();
  return tu_result("joint_tree");
}
