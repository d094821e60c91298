/* The joint-coordinate engine (joint_engine.c, joint_tree.c, joint_linsol.c)
 * checked against the maximal-coordinate engine (ks_sim), which shares only
 * the model with it: other unknowns, other equations (Kane with multipliers in
 * body coordinates against one recursive Newton–Euler sweep in joint
 * coordinates), other Newton solves (KLU on the KKT system against the
 * articulated-body factorisation of M).
 *
 *   test_joint_engine CASE SCENE_DIR [ARGS]
 *
 * Each scene case (chain, double_pendulum, spherical, tree, types, reversed,
 * forces) makes two comparisons of the output rows (every column of ks_sim's
 * layout: joint q/u/a, body x/y/z, joint loads) every 0.01 s over [0, 1] s.
 * The largest difference of each column group over the run is scaled by the
 * largest |value| of the group (at least 1 rad, rad/s, rad/s²; the length
 * scale for positions; the weight of the mechanism for forces, times the
 * length scale for moments):
 *
 *   same states   the joint engine integrates (rtol 1e-9); at each output time
 *                 its state, mapped to maximal coordinates, is given to the
 *                 maximal engine, whose row there comes from its own
 *                 acceleration-level KKT solve. Only the dynamics differ: the
 *                 accelerations and loads must agree to 1e-9 (round-off of two
 *                 different linear solves; measured 1e-16 - 3e-14).
 *   trajectories  both engines integrate: the joint engine at rtol 1e-9, the
 *                 maximal one at rtol_max (atol 1e-2 rtol each). Differences
 *                 within 1000 rtol_max. Why that much: over the O(1000) steps
 *                 of a 1 s run the global error of either engine grows to
 *                 10-200 x rtol on these chaotic mechanisms — measured against a
 *                 third run (the joint engine at rtol 1e-12), e.g. 1.7e-7 and
 *                 2.1e-7 in the accelerations of the double pendulum's whip at
 *                 t = 0.88 s for the maximal and the joint engine at rtol 1e-9.
 *                 A wrong term misses by 1e-4 or more. Second check on the
 *                 same reference: the joint engine's own global error at rtol
 *                 1e-9 stays within 1000 rtol (its error control converges).
 *                 At equal rtol the maximal engine is sometimes the more
 *                 accurate (it error-controls ~20 unknowns per body, so it
 *                 takes more steps: 1003 against 663 on the double pendulum).
 *                 Accelerations get 10x that: on stiff scenes they amplify the
 *                 state error by k/m (the flyball governor, k/m ≈ 2.7e5 s⁻²: the
 *                 maximal engine's own error in the slider's acceleration at
 *                 rtol 1e-7 is 3.7e-4 of the largest, the joint engine's 1.6e-7).
 *                 rtol_max is 1e-9 on the planar scenes. On the 3-D scenes the
 *                 maximal path (at this commit) fails to start below rtol 1e-7
 *                 (IDA_CONV_FAIL at t = 0; below 1e-6 for the universal joint),
 *                 so it runs at 1e-7 (1e-6) there.
 *
 * energy   conservative scenes over 2 s at rtol 1e-10, atol 1e-12 in the joint
 *          engine: |E − E0| <= 1e-7 x max kinetic energy (the maximal path's
 *          criterion in test_conservation.c; measured 3e-10 - 4e-9), energy by
 *          ks_maximal_energy on the engine's maximal state.
 * newton   steps, Newton iterations and convergence failures with the O(N)
 *          Newton matrix (∂(C − f)/∂(q, u) dropped; M refreshed per step
 *          attempt, or per iteration) against the exact dense finite-difference
 *          matrix: within 10 % + 5 steps (10 iterations), failures within 2,
 *          the end state within 1000 rtol.
 * loops    the rhombic linkage, four-bar and slider-crank are accepted (loop
 *          closures: test_joint_loops.c), and particles (floating 3-DOF roots:
 *          only distance joints attach them);
 *          an integration failure names the time, IDA's flag and a joint.
 * scenes   every scene of SCENE_DIR: trees through both comparisons, loop
 *          scenes left to test_joint_loops.c, particles refused.
 * file PATH [RTOL_MAX]   both comparisons on any tree scene file;
 * newton_file PATH [RTOL] the newton comparison on any tree scene file;
 * dump NAME              print one of the test scenes as JSON. */
#define _POSIX_C_SOURCE 200809L
#include "testsim.h"

#include <dirent.h>
#include <stdarg.h>

#include "engine/joint/joint_engine.h"
#include "engine/joint/joint_linsol.h"
#include "model/joint_rows.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "base/spatial.h"

#define DT 0.01
#define STATE_TOL 1e-9
#define RTOL_MAX_3D 1e-7

/* ------------------------------------------------------------ scene text */

/* Growing text buffer. */
typedef struct {
  char *s;
  size_t n;
} text;

/* Append printf output. */
static void add(text *t, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  t->s = realloc(t->s, t->n + (size_t)n + 1);
  if (!t->s) abort();
  va_start(ap, fmt);
  vsnprintf(t->s + t->n, (size_t)n + 1, fmt, ap);
  va_end(ap);
  t->n += (size_t)n;
}

/* Unit quaternion [w x y z] text of a rotation by angle about (ax, ay, az). */
static char *quat_text(double ax, double ay, double az, double angle) {
  double a[3] = {ax, ay, az}, q[4], n = ks_vec3_norm(a);
  for (int i = 0; i < 3; i++) a[i] /= n;
  ks_quat_from_axis_angle(q, a, angle);
  return tu_strf("[%.17g, %.17g, %.17g, %.17g]", q[0], q[1], q[2], q[3]);
}

/* Scene head with gravity g. */
static void scene_begin(text *t, const char *name, double gx, double gy, double gz) {
  add(t, "{\"name\": \"%s\", \"gravity\": [%.17g, %.17g, %.17g], \"bodies\": [", name, gx, gy, gz);
}

/* A body entry (first: no leading comma). */
static void body(text *t, int first, const char *name, double mass, double ix, double iy, double iz) {
  add(t, "%s{\"name\": \"%s\", \"mass\": %.17g, \"inertia\": [%.17g, %.17g, %.17g]}", first ? "" : ", ", name,
      mass, ix, iy, iz);
}

/* A body with a full inertia tensor and an initial state (a floating one). */
static void body_state(text *t, int first, const char *name, double mass, const char *inertia6,
                       const char *pos, const char *rot, const char *vel, const char *angvel) {
  add(t,
      "%s{\"name\": \"%s\", \"mass\": %.17g, \"inertia\": %s, \"position\": %s, \"rotation\": %s, "
      "\"velocity\": %s, \"angular_velocity\": %s}",
      first ? "" : ", ", name, mass, inertia6, pos, rot, vel, angvel);
}

/* A joint entry; frames as JSON arrays, q0/u0 as JSON (NULL: default). */
static void joint(text *t, int first, const char *name, const char *type, const char *parent, const char *child,
                  const char *ppos, const char *prot, const char *cpos, const char *crot, const char *q0,
                  const char *u0) {
  add(t, "%s{\"name\": \"%s\", \"type\": \"%s\", \"parent\": \"%s\", \"child\": \"%s\", ", first ? "" : ", ", name,
      type, parent, child);
  add(t, "\"parent_frame\": {\"position\": %s, \"rotation\": %s}, ", ppos, prot ? prot : "[1, 0, 0, 0]");
  add(t, "\"child_frame\": {\"position\": %s, \"rotation\": %s}", cpos, crot ? crot : "[1, 0, 0, 0]");
  if (q0) add(t, ", \"q0\": %s", q0);
  if (u0) add(t, ", \"u0\": %s", u0);
  add(t, "}");
}

/* The contract's chain of n rods as text (caller frees). */
static char *chain_json(long n) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) abort();
  ks_gen_chain_write(f, n);
  fclose(f);
  return buf;
}

/* A 3-D chain of n rods (axial inertia ia) on spherical joints, set swinging and twisting. */
static char *spherical_chain_json(int n, double ia) {
  text t = {0};
  scene_begin(&t, "spherical chain", 0, -9.81, 0);
  for (int k = 1; k <= n; k++) {
    char nm[16];
    snprintf(nm, sizeof nm, "rod%d", k);
    body(&t, k == 1, nm, 1.0, ia, 1.0 / 12, 1.0 / 12);
  }
  add(&t, "], \"joints\": [");
  for (int k = 1; k <= n; k++) {
    char nm[16], par[16], ch[16];
    snprintf(nm, sizeof nm, "ball%d", k);
    snprintf(par, sizeof par, "rod%d", k - 1);
    snprintf(ch, sizeof ch, "rod%d", k);
    char *q0 = quat_text(0.2 * k, 1, 0.5, 0.3 * (k % 3));
    const char *u0 = k == 1 ? "[0.3, 1.5, 0.5]" : k == 3 ? "[1.0, 0, -2.0]" : "[0, 0, 0]";
    joint(&t, k == 1, nm, "spherical", k == 1 ? "ground" : par, ch, k == 1 ? "[0, 0, 0]" : "[0.5, 0, 0]", NULL,
          "[-0.5, 0, 0]", NULL, q0, u0);
    free(q0);
  }
  add(&t, "], \"forces\": []}");
  return t.s;
}

/* A tree: a hub turning about a tilted axis with three branches (two revolutes
 * in series, spherical then universal, a welded arm). */
static char *tree_json(void) {
  text t = {0};
  scene_begin(&t, "branched tree", 0, -9.81, 0);
  body(&t, 1, "hub", 2.0, 0.2, 0.3, 0.25);
  body(&t, 0, "a1", 1.0, 0.005, 0.08, 0.08);
  body(&t, 0, "a2", 0.7, 0.004, 0.05, 0.05);
  body(&t, 0, "b1", 1.2, 0.01, 0.1, 0.09);
  body(&t, 0, "b2", 0.5, 0.01, 0.02, 0.025);
  body(&t, 0, "c1", 0.8, 0.02, 0.03, 0.04);
  add(&t, "], \"joints\": [");
  char *r1 = quat_text(1, 0.2, 0, -1.2), *r2 = quat_text(0, 1, 0.3, 0.7), *r3 = quat_text(0.3, 0.4, 1, 0.9);
  char *qb = quat_text(1, 1, 0, 0.4);
  joint(&t, 1, "j_hub", "revolute", "ground", "hub", "[0, 0, 0]", r1, "[0, 0, 0]", NULL, "0.2", "2.0");
  joint(&t, 0, "j_a1", "revolute", "hub", "a1", "[0.3, 0, 0]", r2, "[-0.4, 0, 0]", NULL, "0.5", "-1.0");
  joint(&t, 0, "j_a2", "revolute", "a1", "a2", "[0.4, 0, 0]", NULL, "[-0.3, 0.05, 0]", r3, "-0.3", "0.5");
  joint(&t, 0, "j_b1", "spherical", "hub", "b1", "[-0.3, 0, 0.1]", NULL, "[0.4, 0, 0]", NULL, qb, "[0.5, -1, 0.8]");
  joint(&t, 0, "j_b2", "universal", "b1", "b2", "[-0.4, 0, 0]", r2, "[0.2, 0, 0]", NULL, "[0.3, -0.2]", "[1.0, 2.0]");
  joint(&t, 0, "j_c1", "fixed", "hub", "c1", "[0, 0.3, 0]", r3, "[0, -0.1, 0.05]", NULL, NULL, NULL);
  add(&t, "], \"forces\": []}");
  free(r1); free(r2); free(r3); free(qb);
  return t.s;
}

/* One scene per joint type (prismatic, universal, cylindrical, planar, fixed,
 * free), each body hanging from the ground or from a pendulum, frames rotated
 * so no joint axis is a world axis; name "prismatic" etc. */
static char *joint_type_json(const char *type) {
  text t = {0};
  char *ra = quat_text(1, 2, 0.5, 0.8), *rb = quat_text(-0.4, 1, 1, 1.1);
  scene_begin(&t, type, 0.5, -9.81, 0.3);
  body(&t, 1, "arm", 1.0, 0.01, 0.0833, 0.0833);
  body(&t, 0, "box", 0.8, 0.02, 0.035, 0.05);
  add(&t, "], \"joints\": [");
  joint(&t, 1, "pin", "revolute", "ground", "arm", "[0, 0, 0]", ra, "[-0.5, 0, 0]", NULL, "0.4", "1.0");
  char *qs = quat_text(0.5, -1, 0.3, 0.6), *qf = quat_text(-0.2, 0.4, 1, 1.3), *qfree = NULL;
  qfree = tu_strf("[0.1, 0.2, -0.1, %s", qf + 1);
  const char *q0 = "0.1", *u0 = "0.5";
  if (!strcmp(type, "spherical")) q0 = qs, u0 = "[1.0, -0.5, 2.0]";
  if (!strcmp(type, "universal")) q0 = "[0.3, -0.6]", u0 = "[1.0, -0.7]";
  if (!strcmp(type, "cylindrical")) q0 = "[0.05, 0.4]", u0 = "[0.3, 2.0]";
  if (!strcmp(type, "planar")) q0 = "[0.1, -0.05, 0.3]", u0 = "[0.4, 0.2, 1.5]";
  if (!strcmp(type, "fixed")) q0 = NULL, u0 = NULL;
  if (!strcmp(type, "free")) q0 = qfree, u0 = "[0.5, -0.3, 0.2, 1.0, -2.0, 3.0]";
  joint(&t, 0, "slot", type, "arm", "box", "[0.5, 0, 0]", rb, "[0.1, -0.05, 0.02]", ra, q0, u0);
  add(&t, "], \"forces\": [");
  if (!strcmp(type, "prismatic") || !strcmp(type, "cylindrical") || !strcmp(type, "planar") || !strcmp(type, "free"))
    add(&t, "{\"type\": \"spring\", \"body1\": \"arm\", \"point1\": [0.5, 0, 0], \"body2\": \"box\", "
            "\"point2\": [0.1, -0.05, 0.02], \"stiffness\": 40, \"damping\": 0, \"rest_length\": 0}");
  add(&t, "]}");
  free(ra); free(rb); free(qs); free(qf); free(qfree);
  return t.s;
}

/* Joints the tree traverses from child to parent (the root joint's child is the
 * ground, a spherical one in the middle), with applied torques on them, and a
 * floating body (no joint to the ground) carrying a flap on a hinge. */
static char *reversed_json(int torques) {
  text t = {0};
  char *ra = quat_text(0.3, 1, 0.2, 0.6), *rb = quat_text(1, 0, 1, -0.5), *qs = quat_text(0.5, 1, -1, 0.7);
  char *rf = quat_text(1, 1, 1, 0.3);
  scene_begin(&t, "reversed", 0, -9.81, 0);
  body(&t, 1, "rodA", 1.0, 0.01, 0.0833, 0.0833);
  body(&t, 0, "rodB", 0.9, 0.012, 0.07, 0.075);
  body(&t, 0, "rodC", 0.6, 0.008, 0.04, 0.045);
  body_state(&t, 0, "float", 1.5, "[0.05, 0.08, 0.11, 0.01, -0.005, 0.02]", "[2, 1, 0]", rf, "[1, 2, 0.5]",
             "[0.5, 6, -1]");
  body(&t, 0, "flap", 0.3, 0.004, 0.003, 0.006);
  add(&t, "], \"joints\": [");
  joint(&t, 1, "hinge", "revolute", "float", "flap", "[0.2, 0, 0]", rb, "[-0.1, 0, 0]", NULL, "0.4", "-3.0");
  joint(&t, 0, "pinA", "revolute", "rodA", "ground", "[-0.5, 0, 0]", ra, "[0, 0, 0]", NULL, "0.3", "-1.2");
  joint(&t, 0, "ballB", "spherical", "rodB", "rodA", "[-0.45, 0, 0]", rb, "[0.5, 0, 0]", NULL, qs, "[0.4, 1.0, -0.6]");
  joint(&t, 0, "uniC", "universal", "rodC", "rodB", "[-0.3, 0.02, 0]", ra, "[0.45, 0, 0]", rb, "[0.2, 0.5]",
        "[-1.0, 0.8]");
  if (torques)
    add(&t, "], \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"pinA\", \"value\": 1.5}, "
            "{\"type\": \"joint_torque\", \"joint\": \"ballB\", \"value\": -0.8}, "
            "{\"type\": \"joint_torque\", \"joint\": \"uniC\", \"value\": 0.4}]}");
  else
    add(&t, "], \"forces\": []}");
  free(ra); free(rb); free(qs); free(rf);
  return t.s;
}

/* Double pendulum driven by joint torques, a prismatic slider pushed by a
 * joint force, and a damped spring from the ground to the lower rod. */
static char *forces_json(void) {
  text t = {0};
  char *rp = quat_text(1, 0, 0.3, 1.0);
  scene_begin(&t, "forces", 0, -9.81, 0);
  body(&t, 1, "rod1", 1.0, 0.0001, 0.0833, 0.0833);
  body(&t, 0, "rod2", 1.0, 0.0001, 0.0833, 0.0833);
  body(&t, 0, "slider", 0.5, 0.001, 0.001, 0.001);
  add(&t, "], \"joints\": [");
  joint(&t, 1, "pin1", "revolute", "ground", "rod1", "[0, 0, 0]", NULL, "[-0.5, 0, 0]", NULL, "1.0", "0");
  joint(&t, 0, "pin2", "revolute", "rod1", "rod2", "[0.5, 0, 0]", NULL, "[-0.5, 0, 0]", NULL, "0.5", "0");
  joint(&t, 0, "slide", "prismatic", "rod2", "slider", "[0, 0, 0]", rp, "[0, 0, 0]", NULL, "0.1", "0.2");
  add(&t, "], \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"pin1\", \"value\": 3.0}, "
          "{\"type\": \"joint_torque\", \"joint\": \"pin2\", \"value\": -1.2}, "
          "{\"type\": \"joint_torque\", \"joint\": \"slide\", \"value\": 0.7}, "
          "{\"type\": \"spring\", \"body1\": \"ground\", \"point1\": [1.5, -1, 0], \"body2\": \"rod2\", "
          "\"point2\": [0.5, 0, 0], \"stiffness\": 25, \"damping\": 1.5, \"rest_length\": 0.8}]}");
  free(rp);
  return t.s;
}

/* ------------------------------------------------------------ runs */

typedef struct {
  ks_scene *scene;
  ks_model *model;
} loaded;

/* Load and compile scene text (or a file when is_path). */
static int load(loaded *L, const char *text_or_path, int is_path) {
  ks_error err = {0};
  memset(L, 0, sizeof *L);
  int rc = is_path ? ks_scene_load_file(text_or_path, &L->scene, &err)
                   : ks_scene_load_string(text_or_path, "<test>", &L->scene, &err);
  if (!rc) rc = ks_model_compile(L->scene, &L->model, &err);
  if (rc) {
    fprintf(stderr, "load: %s\n", err.text);
    tu_failures++;
  }
  return rc;
}

static void unload(loaded *L) {
  ks_model_free(&L->model);
  ks_scene_free(&L->scene);
}

/* The maximal path's row at (t, q, v) from its acceleration-level KKT solve
 * (ks_maximal_accelerations), for when ks_sim runs another engine: the joint
 * columns' accelerations (ks_joint_rates_accels) and every joint's load
 * (output.c's convention: rows' child-side coefficients times λ, moment about the
 * child frame origin, negated when the child is the ground) into out; the other
 * columns copied from like. Trees only (no dependent rows). 0 or -1. */
static int kkt_row(const ks_model *m, ks_maximal *e, double t, const double *q, const double *v, const double *like,
                   double *out) {
  int ncol = 1;
  for (int j = 0; j < m->njoint; j++) ncol += m->joint_nq[j] + 2 * m->joint_nu[j];
  ncol += 3 * m->nbody;
  double *vdot = calloc((size_t)m->nv + 1, sizeof(double)), *lam = calloc((size_t)m->nrow_active + 1, sizeof(double));
  int rc = ks_maximal_accelerations(e, t, q, v, vdot, lam) ? -1 : 0;
  memcpy(out, like, sizeof(double) * (size_t)(ncol + 6 * m->njoint));
  int c = 1;
  for (int j = 0; j < m->njoint && !rc; j++) {
    int nq = m->joint_nq[j], nu = m->joint_nu[j];
    if (nq == 0) continue;
    double uj[6], aj[6];
    ks_joint_rates_accels(m, j, q, v, vdot, uj, aj);
    c += nq + nu;
    for (int i = 0; i < nu; i++) out[c++] = aj[i];
  }
  for (int j = 0; j < m->njoint && !rc; j++) { /* e's poses are at q after the solve */
    int a = m->joint_parent[j], b = m->joint_child[j], side = b >= 0, body = side ? b : a;
    double f[3] = {0, 0, 0}, mb[3] = {0, 0, 0}, mw[3] = {0, 0, 0}, pC[3], FC[9], arm[3], tq[3];
    for (int k = 0; k < m->joint_nrow[j]; k++) {
      int r = m->joint_rowadr[j] + k, ra = m->row_active[r];
      double phi, J[12];
      if (ra < 0) continue;
      ks_row_eval(m, r, e->xpos, e->xmat, &phi, J, J + 6);
      for (int i = 0; i < 3; i++) {
        f[i] += J[6 * side + i] * lam[ra];
        mb[i] += J[6 * side + 3 + i] * lam[ra];
      }
    }
    ks_joint_frame(m, j, 1, e->xpos, e->xmat, pC, FC);
    if (!m->body_particle[body]) ks_mat3_mulvec(mw, e->xmat + 9 * body, mb);
    ks_vec3_sub(arm, e->xpos + 3 * body, pC);
    ks_vec3_cross(tq, arm, f);
    ks_vec3_add(mw, mw, tq);
    double sg = side ? 1.0 : -1.0;
    for (int i = 0; i < 3; i++) {
      out[ncol + 6 * j + i] = sg * f[i];
      out[ncol + 6 * j + 3 + i] = sg * mw[i];
    }
  }
  free(vdot);
  free(lam);
  return rc;
}

/* What compare checks. */
typedef enum {
  TRAJ,  /* both engines integrate; rows compared at the output times */
  STATE  /* the joint engine integrates; the maximal engine's row is computed at the
            joint engine's state (mapped to maximal coordinates): the dynamics alone */
} compare_mode;

/* Compare both engines on a scene over [0, t_end] at rtol (joint engine) and
 * rtol_max (maximal engine); the largest scaled difference of each column group
 * must be within tol. Returns the largest. */
static double compare(const char *label, const char *text_or_path, int is_path, compare_mode mode, double rtol,
                      double rtol_max, double t_end, double tol) {
  loaded L;
  if (load(&L, text_or_path, is_path)) return INFINITY;
  const ks_model *m = L.model;
  ks_sim_options o = tu_options(rtol, rtol * 1e-2), om = tu_options(rtol_max, rtol_max * 1e-2);
  o.t_stop = om.t_stop = t_end;
  ks_error err = {0};
  ks_sim *sim = NULL;
  tu_joint je = {0}, ref = {0};
  ks_sim_options oref = tu_options(1e-12, 1e-14);
  oref.t_stop = t_end;
  if (ks_sim_create(m, &om, &sim, &err) || tu_joint_create(&je, m, &o, -1, &err) ||
      (mode == TRAJ && tu_joint_create(&ref, m, &oref, -1, &err))) {
    CHECK(0, "%s: %s", label, err.text);
    ks_sim_free(&sim);
    unload(&L);
    return INFINITY;
  }
  ks_maximal kkt;
  if (ks_maximal_init(&kkt, m)) {
    CHECK(0, "%s: ks_maximal_init", label);
    return INFINITY;
  }
  int nc = ks_sim_ncolumns(sim);
  double *r1 = calloc((size_t)nc, sizeof(double)), *r2 = calloc((size_t)nc + 8, sizeof(double));
  double *r3 = calloc((size_t)nc + 8, sizeof(double)), eref[2][6] = {{0}};
  for (int c = nc; c < nc + 8; c++) r2[c] = r3[c] = -12345.0; /* the joint engine's rows must be nc long */
  double *qm = calloc((size_t)m->nq, sizeof(double)), *vm = calloc((size_t)m->nv, sizeof(double));
  int *grp = malloc(sizeof(int) * (size_t)nc);
  for (int c = 0; c < nc; c++) grp[c] = tu_column_group(ks_sim_column_name(sim, c));
  double diff[6] = {0}, big[6] = {0};
  int worst_col[6] = {0};
  double worst_t[6] = {0};
  int nsteps = (int)lround(t_end / DT);
  for (int k = 0; k <= nsteps; k++) {
    double t = k == nsteps ? t_end : k * DT;
    if (k > 0 && ((mode == TRAJ && (ks_sim_advance(sim, t, &err) || tu_joint_advance(&ref, t, &err))) ||
                  tu_joint_advance(&je, t, &err))) {
      CHECK(0, "%s: %s", label, err.text);
      break;
    }
    if (mode == STATE) {
      tu_joint_maximal_state(&je, qm, vm);
      if (tu_engine_is(sim, "maximal")) tu_sim_set_state(sim, t, qm, vm);
    }
    if (mode == STATE && !tu_engine_is(sim, "maximal")) { /* ks_sim runs another engine (planar mode): the KKT row directly */
      if (tu_joint_row(&je, o.reactions, r2, &err) || kkt_row(m, &kkt, t, qm, vm, r2, r1)) {
        CHECK(0, "%s: %s", label, err.text);
        break;
      }
    } else if (ks_sim_output_row(sim, r1, &err) || tu_joint_row(&je, o.reactions, r2, &err)) {
      CHECK(0, "%s: %s", label, err.text);
      break;
    }
    CHECK(r1[0] == r2[0], "%s: times %.17g and %.17g", label, r1[0], r2[0]);
    for (int c = nc; c < nc + 8; c++) CHECK(r2[c] == -12345.0, "%s: joint engine row longer than %d", label, nc);
    if (ref.je && !tu_joint_row(&ref, oref.reactions, r3, &err))
      for (int c = 1; c < nc; c++) {
        eref[0][grp[c]] = fmax(eref[0][grp[c]], fabs(r1[c] - r3[c]));
        eref[1][grp[c]] = fmax(eref[1][grp[c]], fabs(r2[c] - r3[c]));
      }
    for (int c = 1; c < nc; c++) {
      int g = grp[c];
      double d = fabs(r1[c] - r2[c]);
      big[g] = fmax(big[g], fabs(r1[c]));
      if (!(d <= diff[g])) {
        diff[g] = isnan(d) ? INFINITY : d;
        worst_col[g] = c;
        worst_t[g] = t;
      }
    }
  }
  double W = 0;
  for (int b = 0; b < m->nbody; b++) W += m->body_mass[b];
  W = fmax(1.0, W * ks_vec3_norm(m->gravity));
  double L0 = fmax(1.0, m->length_scale);
  double scale[6] = {fmax(1, big[0]), fmax(1, big[1]), fmax(1, big[2]), L0, fmax(W, big[4]), fmax(W * L0, big[5])};
  double worst = 0;
  ks_sim_stats s1, s2;
  ks_sim_get_stats(sim, &s1);
  tu_joint_stats(&je, &s2);
  if (mode == TRAJ)
    printf("%s (trajectories, rtol joint %.0e, maximal %.0e): steps maximal %ld, joint %ld\n", label, rtol,
           rtol_max, s1.steps, s2.steps);
  else
    printf("%s (same states, rtol %.0e): joint steps %ld\n", label, rtol, s2.steps);
  for (int g = 0; g < 6; g++) {
    if (big[g] == 0 && diff[g] == 0) continue;
    double e = diff[g] / scale[g], tg = mode == TRAJ && g == 2 ? 10 * tol : tol; /* see the header: a */
    worst = fmax(worst, e);
    printf("  %-2s %.3e of %-8.3g (at %s, t = %.2f)  tol %.0e", tu_group_name[g], e, scale[g],
           ks_sim_column_name(sim, worst_col[g]), worst_t[g], tg);
    if (ref.je) printf("; against rtol 1e-12: maximal %.2e, joint %.2e", eref[0][g] / scale[g], eref[1][g] / scale[g]);
    printf("\n");
    CHECK(e <= tg, "%s: %s columns differ by %.3e (scaled) > %.0e at %s, t = %.2f", label, tu_group_name[g], e,
          tg, ks_sim_column_name(sim, worst_col[g]), worst_t[g]);
    if (ref.je) { /* the joint engine's own global error at rtol: within 1000 rtol of its rtol 1e-12 run */
      double ej = eref[1][g] / scale[g];
      CHECK(ej <= 1000 * rtol, "%s: %s: joint engine error %.3e against its rtol 1e-12 run > 1000 x %.0e", label,
            tu_group_name[g], ej, rtol);
    }
  }
  free(r1); free(r2); free(r3); free(grp); free(qm); free(vm);
  ks_maximal_free(&kkt);
  tu_joint_free(&je);
  tu_joint_free(&ref);
  ks_sim_free(&sim);
  unload(&L);
  return worst;
}

/* Both checks on one scene: the dynamics at the same states (tolerance STATE_TOL),
 * and the trajectories (joint engine at rtol 1e-9, maximal at rtol_max). */
static void both(const char *label, const char *text_or_path, int is_path, double rtol_max) {
  compare(label, text_or_path, is_path, STATE, 1e-9, 1e-9, 1.0, STATE_TOL);
  compare(label, text_or_path, is_path, TRAJ, 1e-9, rtol_max, 1.0, 1000 * rtol_max);
}

/* ------------------------------------------------------------ cases */

static void case_chain(void) {
  long ns[4] = {1, 2, 5, 10};
  for (int i = 0; i < 4; i++) {
    char *s = chain_json(ns[i]), label[32];
    snprintf(label, sizeof label, "chain n=%ld", ns[i]);
    both(label, s, 0, 1e-9);
    free(s);
  }
}

static void case_double_pendulum(const char *dir) {
  char *p = tu_strf("%s/double_pendulum.json", dir);
  both("double_pendulum", p, 1, 1e-9);
  free(p);
}

static void case_spherical(void) {
  char *s = spherical_chain_json(4, 0.01);
  both("spherical chain n=4", s, 0, RTOL_MAX_3D);
  free(s);
}

static void case_tree(void) {
  char *s = tree_json();
  both("tree", s, 0, RTOL_MAX_3D);
  free(s);
}

/* A scene without coordinates: one body welded to the ground, one welded to it. */
static const char *welded_json =
    "{\"gravity\": [0.3, -9.81, 0.1], \"bodies\": [{\"name\": \"a\", \"mass\": 2, \"inertia\": [0.1, 0.2, 0.25]},"
    " {\"name\": \"b\", \"mass\": 1, \"inertia\": [0.01, 0.02, 0.025]}],"
    " \"joints\": [{\"name\": \"weld\", \"type\": \"fixed\", \"parent\": \"ground\", \"child\": \"a\","
    " \"parent_frame\": {\"position\": [0, 1, 0], \"rotation\": [0.8, 0.6, 0, 0]}, \"child_frame\": {\"position\": [0.3, 0, 0]}},"
    " {\"name\": \"weld2\", \"type\": \"fixed\", \"parent\": \"a\", \"child\": \"b\","
    " \"parent_frame\": {\"position\": [0.2, 0.1, 0]}, \"child_frame\": {\"position\": [-0.1, 0, 0.05]}}]}";

static void case_types(void) {
  both("welded (no coordinates)", welded_json, 0, RTOL_MAX_3D);
  const char *types[] = {"revolute", "prismatic", "universal", "cylindrical", "planar", "spherical", "fixed", "free"};
  for (int i = 0; i < 8; i++) {
    char *s = joint_type_json(types[i]), label[64];
    snprintf(label, sizeof label, "joint type %s", types[i]);
    /* the maximal path fails to start (IDA_CONV_FAIL at t = 0) on the universal case below rtol 1e-6 */
    both(label, s, 0, strcmp(types[i], "universal") ? RTOL_MAX_3D : 1e-6);
    free(s);
  }
}

static void case_reversed(void) {
  char *s = reversed_json(1);
  both("reversed joints + floating body", s, 0, RTOL_MAX_3D);
  free(s);
}

static void case_forces(void) {
  char *s = forces_json();
  both("joint torques, joint force, damped spring", s, 0, RTOL_MAX_3D);
  free(s);
}

/* Energy of the joint engine's state, by the maximal path's own energy code. */
static double energy(tu_joint *je, ks_maximal *e, double *q, double *v, double *kinetic) {
  double T, V;
  tu_joint_maximal_state(je, q, v);
  ks_maximal_energy(e, q, v, &T, &V);
  *kinetic = T;
  return T + V;
}

/* |E − E0| over [0, t_end] at rtol 1e-10, atol 1e-12. */
static void energy_case(const char *label, const char *text_or_path, int is_path, double t_end) {
  loaded L;
  if (load(&L, text_or_path, is_path)) return;
  const ks_model *m = L.model;
  ks_sim_options o = tu_options(1e-10, 1e-12);
  o.reactions = 0;
  o.t_stop = t_end;
  ks_error err = {0};
  tu_joint je = {0};
  ks_maximal e;
  double *q = calloc((size_t)m->nq, sizeof(double)), *v = calloc((size_t)m->nv, sizeof(double));
  if (ks_maximal_init(&e, m) || tu_joint_create(&je, m, &o, -1, &err)) {
    CHECK(0, "%s: %s", label, err.text);
  } else {
    double T, E0 = energy(&je, &e, q, v, &T), maxT = T, drift = 0;
    int n = (int)lround(t_end / DT);
    for (int k = 1; k <= n; k++) {
      if (tu_joint_advance(&je, k * DT, &err)) {
        CHECK(0, "%s: %s", label, err.text);
        break;
      }
      double E = energy(&je, &e, q, v, &T);
      maxT = fmax(maxT, T);
      drift = fmax(drift, fabs(E - E0));
    }
    ks_sim_stats st;
    tu_joint_stats(&je, &st);
    printf("%s: max |E - E0| = %.3e = %.3e of max T = %.4g J over %.1f s, %ld steps  (tol 1e-7 x max T)\n", label,
           drift, drift / maxT, maxT, t_end, st.steps);
    CHECK(drift <= 1e-7 * maxT, "%s: energy drift %.3e > 1e-7 x %.4g", label, drift, maxT);
  }
  tu_joint_free(&je);
  ks_maximal_free(&e);
  free(q);
  free(v);
  unload(&L);
}

static void case_energy(const char *dir) {
  char *s = chain_json(5), *p = tu_strf("%s/double_pendulum.json", dir);
  energy_case("chain n=5", s, 0, 2.0);
  energy_case("double_pendulum", p, 1, 2.0);
  free(s);
  free(p);
  s = spherical_chain_json(4, 0.01);
  energy_case("spherical chain n=4", s, 0, 2.0);
  free(s);
  s = tree_json();
  energy_case("tree", s, 0, 2.0);
  free(s);
  s = reversed_json(0);
  energy_case("reversed joints + floating body", s, 0, 2.0);
  free(s);
  const char *types[] = {"prismatic", "universal", "cylindrical", "planar", "fixed", "free"};
  for (int i = 0; i < 6; i++) {
    char label[64];
    s = joint_type_json(types[i]);
    snprintf(label, sizeof label, "joint type %s", types[i]);
    energy_case(label, s, 0, 2.0);
    free(s);
  }
}

/* IDA's counters with one Newton matrix. */
typedef struct {
  ks_sim_stats st;
  double wall, qend;
} newton_run;

/* Run the joint engine with Newton matrix mode over [0, 1] s, rows every 0.01 s. */
static int newton_one(const ks_model *m, int mode, double rtol, newton_run *r) {
  ks_sim_options o = tu_options(rtol, rtol * 1e-2);
  o.t_stop = 1.0;
  ks_error err = {0};
  tu_joint je;
  int rc = tu_joint_create(&je, m, &o, mode, &err);
  double *row = calloc(4096, sizeof(double));
  for (int k = 1; !rc && k <= 100; k++) {
    rc = tu_joint_advance(&je, k * DT, &err);
    if (!rc) rc = tu_joint_row(&je, o.reactions, row, &err);
  }
  if (rc) CHECK(0, "newton mode %d: %s", mode, err.text);
  if (je.drv) tu_joint_stats(&je, &r->st);
  r->wall = r->st.wall_s;
  r->qend = row[1];
  free(row);
  tu_joint_free(&je);
  return rc;
}

/* The O(N) Newton matrix (∂(C − f)/∂(q, u) dropped) against the exact dense one. */
static void newton_case(const char *label, const char *text_or_path, int is_path, double rtol) {
  loaded L;
  if (load(&L, text_or_path, is_path)) return;
  static const char *names[3] = {"recursive (M every step)", "recursive (M every iteration)",
                                 "exact dense FD (every step)"};
  newton_run r[3];
  memset(r, 0, sizeof r);
  printf("%s, rtol %.0e:\n", label, rtol);
  for (int mode = 0; mode < 3; mode++) {
    if (newton_one(L.model, mode, rtol, &r[mode])) break;
    printf("  %-30s steps %5ld  newton iters %5ld  conv fails %3ld  err-test fails %3ld  matrices %5ld  "
           "res evals %6ld  %.3f s\n",
           names[mode], r[mode].st.steps, r[mode].st.newton_iters, r[mode].st.newton_fails,
           r[mode].st.error_test_fails, r[mode].st.jac_evals, r[mode].st.res_evals, r[mode].wall);
  }
  /* the dropped terms (same freshness: every iteration) and the default refresh
   * policy, each against the exact matrix */
  const newton_run *x = &r[KS_JNEWTON_DENSE_FD];
  for (int mode = KS_JNEWTON_RECURSIVE; mode <= KS_JNEWTON_RECURSIVE_EVERY; mode++) {
    const newton_run *a = &r[mode];
    CHECK(a->st.steps <= 1.1 * x->st.steps + 5, "%s: %ld steps with %s, %ld exact", label, a->st.steps,
          names[mode], x->st.steps);
    CHECK(a->st.newton_iters <= 1.1 * x->st.newton_iters + 10, "%s: %ld Newton iterations with %s, %ld exact",
          label, a->st.newton_iters, names[mode], x->st.newton_iters);
    CHECK(a->st.newton_fails <= x->st.newton_fails + 2, "%s: %ld convergence failures with %s, %ld exact", label,
          a->st.newton_fails, names[mode], x->st.newton_fails);
    CHECK(fabs(a->qend - x->qend) <= 1e3 * rtol, "%s: first coordinate at t = 1: %.12g with %s, %.12g exact",
          label, a->qend, names[mode], x->qend);
  }
  unload(&L);
}

static void case_newton(const char *dir) {
  char *p = tu_strf("%s/double_pendulum.json", dir), *s = chain_json(5);
  newton_case("double_pendulum", p, 1, 1e-9);
  newton_case("double_pendulum", p, 1, 1e-6);
  newton_case("chain n=5", s, 0, 1e-9);
  free(p);
  free(s);
  s = spherical_chain_json(4, 0.01);
  newton_case("spherical chain n=4", s, 0, 1e-9);
  free(s);
  s = spherical_chain_json(10, 1e-4); /* slender rods spinning about their axes */
  newton_case("spherical chain n=10, axial inertia 1e-4", s, 0, 1e-6);
  free(s);
  s = tree_json();
  newton_case("tree", s, 0, 1e-9);
  free(s);
  s = joint_type_json("prismatic");
  newton_case("prismatic + spring (k = 40 N/m)", s, 0, 1e-9);
  free(s);
  s = forces_json();
  newton_case("torques + damped spring (k = 25, c = 1.5)", s, 0, 1e-9);
  free(s);
  /* stiff: k = 8e5 N/m, c = 4e4 N s/m on 5 kg arms; without the spring terms in the
   * Newton matrix this takes 7294 steps (KS_JOINT_SPRINGS=0) */
  p = tu_strf("%s/iftomm_flyball_governor.json", dir);
  newton_case("flyball governor (stiff springs)", p, 1, 1e-6);
  free(p);
}

/* Scenes the joint engine must refuse, with the reason. */
static void refuse(const char *label, const char *text_or_path, int is_path, const char *expect) {
  loaded L;
  if (load(&L, text_or_path, is_path)) return;
  char why[512];
  int ok = ks_joint_engine_supports(L.model, why, sizeof why);
  ks_error err = {0};
  tu_joint je;
  int rc = tu_joint_create(&je, L.model, NULL, -1, &err);
  printf("%s: supports %d, \"%s\"; create: %d \"%s\"\n", label, ok, why, rc, err.text);
  CHECK(!ok, "%s: accepted", label);
  CHECK(strstr(why, expect) == why, "%s: reason \"%s\", expected \"%s...\"", label, why, expect);
  CHECK(rc == KS_ERR_UNSUPPORTED && strstr(err.text, why) && !je.je, "%s: create gave %d \"%s\"", label, rc, err.text);
  /* the named joint must be a loop closure */
  const char *q = strchr(why, '\''), *e = q ? strchr(q + 1, '\'') : NULL;
  if (!strcmp(expect, "scene has loop closures (joint '") && q && e) {
    char name[256];
    snprintf(name, sizeof name, "%.*s", (int)(e - q - 1), q + 1);
    int j = ks_scene_joint_index(L.scene, name);
    CHECK(j >= 0 && !L.model->joint_in_tree[j], "%s: joint '%s' is not a loop closure", label, name);
  }
  tu_joint_free(&je);
  unload(&L);
}

/* An integration failure names the time, IDA's flag and a joint (rtol 1e-20:
 * IDA_TOO_MUCH_ACC at t = 0); max_steps stops the run with the time and the
 * limit (the IDA driver's one line for every engine). */
static void failure_report(const char *dir) {
  char *p = tu_strf("%s/double_pendulum.json", dir);
  loaded L;
  if (load(&L, p, 1)) return;
  ks_sim_options o = tu_options(1e-20, 1e-22);
  ks_error err = {0};
  tu_joint je;
  int rc = tu_joint_create(&je, L.model, &o, -1, &err);
  if (!rc) rc = tu_joint_advance(&je, 1.0, &err);
  printf("rtol 1e-20: %d \"%s\"\n", rc, err.text);
  CHECK(rc == KS_ERR_SOLVER && strstr(err.text, "integration failed at t = ") && strstr(err.text, "IDA_TOO_MUCH_ACC") &&
            strstr(err.text, "joint 'pin"),
        "failure report: %d \"%s\"", rc, err.text);
  tu_joint_free(&je);
  o = tu_options(1e-9, 1e-11);
  o.max_steps = 3;
  rc = tu_joint_create(&je, L.model, &o, -1, &err);
  if (!rc) rc = tu_joint_advance(&je, 1.0, &err);
  printf("max_steps = 3: %d \"%s\"\n", rc, err.text);
  CHECK(rc == KS_ERR_SOLVER && strstr(err.text, "integration stopped at t = ") && strstr(err.text, "max_steps (3) reached"),
        "max_steps report: %d \"%s\"", rc, err.text);
  tu_joint_free(&je);
  unload(&L);
  free(p);
}

static void case_loops(const char *dir) {
  failure_report(dir);
  /* loop closures are supported since issue #6 phase 2 (test_joint_loops.c) */
  const char *files[3] = {"rhombic_linkage.json", "four_bar.json", "slider_crank.json"};
  for (int i = 0; i < 3; i++) {
    char *p = tu_strf("%s/%s", dir, files[i]);
    loaded L;
    if (!load(&L, p, 1)) {
      char why[512];
      CHECK(ks_joint_engine_supports(L.model, why, sizeof why), "%s refused: %s", files[i], why);
      unload(&L);
    }
    free(p);
  }
  /* a particle is a floating 3-DOF root (distance links and free particles) */
  const char *accepted[2] = {
      "{\"bodies\": [{\"name\": \"rod\", \"mass\": 1, \"inertia\": [0.01, 0.1, 0.1]},"
      " {\"name\": \"bob\", \"mass\": 1, \"position\": [1.5, 0, 0]}],"
      " \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod\","
      " \"child_frame\": {\"position\": [-0.5, 0, 0]}},"
      " {\"name\": \"link\", \"type\": \"distance\", \"parent\": \"rod\", \"child\": \"bob\","
      " \"parent_frame\": {\"position\": [0.5, 0, 0]}}]}",
      "{\"bodies\": [{\"name\": \"bob\", \"mass\": 1}], \"joints\": []}"};
  for (int i = 0; i < 2; i++) {
    loaded L;
    if (load(&L, accepted[i], 0)) continue;
    char why[512];
    CHECK(ks_joint_engine_supports(L.model, why, sizeof why), "particle scene %d refused: %s", i, why);
    unload(&L);
  }
  /* (a particle on a tree joint cannot occur: only distance joints, never tree
   * joints, attach particles; the engine would refuse one). Refused: more closure
   * rows than the dense closure Jacobian's cap (gen ladder 600: 1200 x 10800) */
  char *lad = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&lad, &len);
  if (f) {
    ks_gen_ladder_write(f, 600);
    fclose(f);
    refuse("ladder of 600 loops", lad, 0, "1200 loop-closure rows: the dense 1200 x 10800 closure Jacobian is too large");
  }
  free(lad);
}

/* The tightest rtol in 1e-9 .. 1e-6 at which the maximal path gets through its
 * first 0.01 s on the scene (it fails to start below 1e-7 on several 3-D ones). */
static double maximal_rtol(const char *path) {
  loaded L;
  if (load(&L, path, 1)) return 1e-6;
  double r = 1e-9;
  for (; r < 1e-6; r *= 10) {
    ks_sim_options o = tu_options(r, r * 1e-2);
    ks_error err = {0};
    ks_sim *sim = NULL;
    int rc = ks_sim_create(L.model, &o, &sim, &err);
    if (!rc) rc = ks_sim_advance(sim, DT, &err);
    ks_sim_free(&sim);
    if (!rc) break;
  }
  unload(&L);
  return r;
}

/* Two threads on the joint path (the per-body loop of
 * the engine's maximal state, from 1000 bodies; OpenMP state vectors,
 * forced with KS_OMP_VECTORS below KS_PARALLEL_MIN_UNKNOWNS): a gen chain of
 * 2000 rods for 0.05 s on one thread; on two
 * with serial vectors (nothing reduced across threads: bitwise the same);
 * on two with OpenMP vectors (IDA's norms summed in another order: within
 * the integration error, measured against a run at rtol / 100, as
 * test_split_solver's maximal cases). */
static void case_threads(void) {
  const long n = 2000;
  const double t_end = 0.05, rtol = 1e-6;
  char *json = chain_json(n);
  tu_run r[4];
  int ok = 1;
  for (int k = 0; k < 4 && ok; k++) {
    ks_sim_options o = tu_options(k == 3 ? rtol / 100 : rtol, (k == 3 ? rtol / 100 : rtol) / 100);
    o.formulation = KS_FORMULATION_JOINT;
    o.threads = k == 1 || k == 2 ? 2 : 1;
    o.t_stop = t_end;
    setenv("KS_OMP_VECTORS", k == 2 ? "1" : "0", 1);
    ok = !tu_open(&r[k], json, 0, &o) && !tu_advance(&r[k], t_end);
  }
  unsetenv("KS_OMP_VECTORS");
  free(json);
  CHECK(ok, "joint chain %ld: runs", n);
  if (!ok) return;
  int bitwise = r[0].ncol == r[1].ncol && !memcmp(r[0].row, r[1].row, sizeof(double) * (size_t)r[0].ncol);
  double dmax = 0, emax = 0;
  for (int i = 1; i < r[0].ncol; i++) {
    int g = tu_column_group(ks_sim_column_name(r[0].sim, i));
    if (g > 1) continue; /* joint coordinates and speeds */
    double d = fabs(r[0].row[i] - r[2].row[i]), e = fabs(r[0].row[i] - r[3].row[i]);
    if (d > dmax || d != d) dmax = d;
    if (e > emax) emax = e;
  }
  printf("joint chain %ld, t = %g, rtol %g: 1 vs 2 threads (serial vectors) %s; 1 vs 2 (OpenMP vectors) "
         "%.2e; integration error %.2e\n",
         n, t_end, rtol, bitwise ? "bitwise equal" : "DIFFER", dmax, emax);
  CHECK(bitwise, "joint chain: 1 thread and 2 threads (serial vectors) differ");
  CHECK(dmax <= 10 * emax + 1e-12, "joint chain: threads 1 and 2 differ by %.3g (integration error %.3g)", dmax,
        emax);
  for (int k = 0; k < 4; k++) tu_close(&r[k]);
}

/* Every scene file in dir: trees through both comparisons (maximal at the
 * tightest rtol it starts at, see maximal_rtol); loop scenes are
 * test_joint_loops.c's (their indeterminate loads differ by construction);
 * scenes refused must name a particle. */
static void case_scenes(const char *dir) {
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  if (!d) return;
  struct dirent *e;
  char *names[256];
  int n = 0;
  while ((e = readdir(d)) && n < 256) {
    size_t len = strlen(e->d_name);
    if (len > 5 && !strcmp(e->d_name + len - 5, ".json")) names[n++] = tu_strf("%s/%s", dir, e->d_name);
  }
  closedir(d);
  for (int i = 0; i < n; i++) {
    loaded L;
    if (load(&L, names[i], 1)) continue;
    char why[512];
    int ok = ks_joint_engine_supports(L.model, why, sizeof why), loops = 0;
    for (int j = 0; j < L.model->njoint; j++) loops |= !L.model->joint_in_tree[j];
    unload(&L);
    if (ok && loops) {
      printf("%s: loop closures: compared in test_joint_loops\n", names[i]);
    } else if (ok) {
      both(names[i], names[i], 1, maximal_rtol(names[i]));
    } else {
      printf("%s: refused: %s\n", names[i], why);
      CHECK(strstr(why, "is a particle") != NULL,
            "%s: refused for \"%s\"", names[i], why);
    }
    free(names[i]);
  }
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_joint_engine CASE SCENE_DIR\n");
    return 2;
  }
  const char *c = argv[1], *dir = argv[2];
  if (!strcmp(c, "chain")) case_chain();
  else if (!strcmp(c, "double_pendulum")) case_double_pendulum(dir);
  else if (!strcmp(c, "spherical")) case_spherical();
  else if (!strcmp(c, "tree")) case_tree();
  else if (!strcmp(c, "types")) case_types();
  else if (!strcmp(c, "reversed")) case_reversed();
  else if (!strcmp(c, "forces")) case_forces();
  else if (!strcmp(c, "energy")) case_energy(dir);
  else if (!strcmp(c, "newton")) case_newton(dir);
  else if (!strcmp(c, "loops")) case_loops(dir);
  else if (!strcmp(c, "scenes")) case_scenes(dir);
  else if (!strcmp(c, "threads")) case_threads();
  else if (!strcmp(c, "file") && argc > 3) { /* any tree scene: file SCENE_DIR PATH [RTOL_MAX] */
    both(argv[3], argv[3], 1, argc > 4 ? atof(argv[4]) : RTOL_MAX_3D);
  } else if (!strcmp(c, "newton_file") && argc > 3) { /* newton_file SCENE_DIR PATH [RTOL] */
    newton_case(argv[3], argv[3], 1, argc > 4 ? atof(argv[4]) : 1e-9);
  } else if (!strcmp(c, "dump") && argc > 3) { /* print a test scene: dump SCENE_DIR NAME */
    const char *w = argv[3];
    char *t = !strcmp(w, "spherical") ? spherical_chain_json(4, 0.01) : !strcmp(w, "tree") ? tree_json()
              : !strcmp(w, "reversed") ? reversed_json(1) : !strcmp(w, "forces") ? forces_json()
              : joint_type_json(w);
    fputs(t, stdout);
    free(t);
    return 0;
  } else {
    fprintf(stderr, "unknown case '%s'\n", c);
    return 2;
  }
  return tu_result(c);
}
