/* Tests of the scaling-study generators (gen_scenes.c): tree, ladder,
 * fourbars, rope, ropeladder.
 *
 *   test_gen            every generator's text loads without warnings and
 *                       compiles with the expected bodies, joints, loop blocks,
 *                       redundant rows and dof; the compiled start needs no
 *                       assembly and equals the pose and velocity each body
 *                       line states; the layouts (tree angles and names, the
 *                       ladder's rails and rungs, the fourbars' squares and
 *                       +1 m/s crank tip, the rope's flick); size limits and
 *                       write errors of the library calls.
 *   test_gen --large N [DIR]
 *                       each generator at size N through a file in DIR
 *                       (ks_scene_load_file): bodies and joints, and for the
 *                       loop-free tree and rope the compiled counts; prints
 *                       sizes and times. */
#define _POSIX_C_SOURCE 200809L

#include <limits.h>
#include <stdint.h>
#include <time.h>

#include "testutil.h"

#define PI 3.14159265358979323846

/* ---- small helpers ------------------------------------------------------ */

/* r = q v q* for a unit quaternion q = [w x y z]. */
static void quat_rotate(double r[3], const double q[4], const double v[3]) {
  double w = q[0], x = q[1], y = q[2], z = q[3];
  double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                 2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                 2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  for (int i = 0; i < 3; i++) r[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
}

/* c = a x b. */
static void cross(double c[3], const double a[3], const double b[3]) {
  double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  memcpy(c, t, sizeof t);
}

/* Largest |a_i - b_i| over 3 components. */
static double dist3(const double a[3], const double b[3]) {
  double d = 0;
  for (int i = 0; i < 3; i++) d = fmax(d, fabs(a[i] - b[i]));
  return d;
}

/* A rod's compiled initial state (world): centre, ends (-x, +x), direction,
 * centre velocity, angular velocity. */
typedef struct {
  double r[3], base[3], tip[3], dir[3], v[3], w[3];
} rod_state;

/* The initial state of body b from the model's q0 and v0 (omega in body axes). */
static rod_state rod_at(const ks_model *m, int b) {
  rod_state s;
  const double *q = m->q0 + m->body_qadr[b], *v = m->v0 + m->body_vadr[b];
  const double ex[3] = {1, 0, 0};
  memcpy(s.r, q, sizeof s.r);
  memcpy(s.v, v, sizeof s.v);
  quat_rotate(s.dir, q + 3, ex);
  quat_rotate(s.w, q + 3, v + 3);
  for (int i = 0; i < 3; i++) {
    s.base[i] = s.r[i] - 0.5 * s.dir[i];
    s.tip[i] = s.r[i] + 0.5 * s.dir[i];
  }
  return s;
}

/* Velocity (world) of the rod's point at offset d (world) from its centre. */
static void point_velocity(double out[3], const rod_state *s, const double d[3]) {
  cross(out, s->w, d);
  for (int i = 0; i < 3; i++) out[i] += s->v[i];
}

/* A generator call: the text of its scene in *text (caller frees). */
typedef int (*gen_fn)(FILE *f, long a, long b);
static int call_tree(FILE *f, long a, long b) { return ks_gen_tree_write(f, a, b); }
static int call_ladder(FILE *f, long a, long b) { (void)b; return ks_gen_ladder_write(f, a); }
static int call_fourbars(FILE *f, long a, long b) { (void)b; return ks_gen_fourbars_write(f, a); }
static int call_rope(FILE *f, long a, long b) { (void)b; return ks_gen_rope_write(f, a); }
static int call_ropeladder(FILE *f, long a, long b) { (void)b; return ks_gen_ropeladder_write(f, a); }

/* Generate into memory; NULL (and a failure) when the writer fails. */
static char *gen_text(gen_fn fn, long a, long b) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) {
    CHECK(0, "open_memstream failed");
    return NULL;
  }
  int rc = fn(f, a, b);
  fclose(f);
  CHECK(rc == 0, "generator (%ld, %ld) returned %d", a, b, rc);
  if (rc) {
    free(buf);
    return NULL;
  }
  return buf;
}

/* Expected structure of a generated scene. */
typedef struct {
  const char *label;
  gen_fn fn;
  long a, b;
  int nbody, njoint, nblock, nredundant, ndof;
} gen_case;

/* Load and compile text; checks it loads without warnings. 0 or -1. */
static int load_compile(const char *label, const char *text, ks_scene **s, ks_model **m) {
  ks_error err = {0, ""};
  *s = NULL;
  *m = NULL;
  if (ks_scene_load_string(text, label, s, &err)) {
    CHECK(0, "%s: does not load: %s", label, err.text);
    return -1;
  }
  CHECK((*s)->nwarning == 0, "%s: %d warnings, first: %s", label, (*s)->nwarning,
        (*s)->nwarning ? (*s)->warnings[0] : "");
  if (ks_model_compile(*s, m, &err)) {
    CHECK(0, "%s: does not compile: %s", label, err.text);
    return -1;
  }
  return 0;
}

/* The counts of a compiled model against the case. */
static void check_counts(const gen_case *c, const ks_model *m) {
  CHECK(m->nbody == c->nbody, "%s: %d bodies, expected %d", c->label, m->nbody, c->nbody);
  CHECK(m->njoint == c->njoint, "%s: %d joints, expected %d", c->label, m->njoint, c->njoint);
  CHECK(m->nblock == c->nblock, "%s: %d loop blocks, expected %d", c->label, m->nblock, c->nblock);
  CHECK(m->nrow - m->nrow_active == c->nredundant, "%s: %d redundant rows, expected %d", c->label,
        m->nrow - m->nrow_active, c->nredundant);
  CHECK(m->ndof == c->ndof, "%s: %d dof, expected %d", c->label, m->ndof, c->ndof);
  CHECK(m->adjust_joint < 0 || m->max_adjustment < 1e-12, "%s: the start needs assembly: %g at joint %d",
        c->label, m->max_adjustment, m->adjust_joint);
}

/* Each body line's stated pose and velocity equal the compiled start. */
static void check_body_guesses(const char *label, const ks_scene *s, const ks_model *m) {
  double worst = 0;
  int worst_body = -1;
  for (int b = 0; b < m->nbody; b++) {
    const ks_scene_body *sb = &s->bodies[b];
    rod_state st = rod_at(m, b);
    const double *q = m->q0 + m->body_qadr[b];
    double sign = q[0] * sb->rotation[0] + q[3] * sb->rotation[3] < 0 ? -1 : 1, e = 0;
    CHECK(sb->has_position, "%s: body %s has no position", label, sb->name);
    e = fmax(e, dist3(st.r, sb->position));
    for (int i = 0; i < 4; i++) e = fmax(e, fabs(q[3 + i] - sign * sb->rotation[i]));
    e = fmax(e, dist3(st.v, sb->velocity));
    e = fmax(e, dist3(st.w, sb->angular_velocity));
    if (e > worst) worst = e, worst_body = b;
  }
  CHECK(worst < 1e-12, "%s: body %s states a start %g away from the compiled one", label,
        worst_body >= 0 ? s->bodies[worst_body].name : "?", worst);
}

/* Names PREFIX<first>..PREFIX<first+n-1> at bodies (or joints) from index at. */
static void check_names(const char *label, const ks_scene *s, int joints, int at, const char *prefix, long first,
                        long n) {
  char want[48];
  for (long k = 0; k < n; k++) {
    snprintf(want, sizeof want, "%s%ld", prefix, first + k);
    const char *got = joints ? s->joints[at + k].name : s->bodies[at + k].name;
    if (strcmp(got, want)) {
      CHECK(0, "%s: %s[%ld] is '%s', expected '%s'", label, joints ? "joints" : "bodies", at + k, got, want);
      return;
    }
  }
}

/* ---- structure of every generator ------------------------------------- */

static const gen_case cases[] = {
    /* label, generator, a, b, bodies, joints, blocks, redundant, dof */
    {"tree 1x1", call_tree, 1, 1, 1, 1, 0, 0, 1},
    {"tree 5x1", call_tree, 5, 1, 5, 5, 0, 0, 5},
    {"tree 3x2", call_tree, 3, 2, 7, 7, 0, 0, 7},
    {"tree 4x3", call_tree, 4, 3, 40, 40, 0, 0, 40},
    {"tree 2x6", call_tree, 2, 6, 7, 7, 0, 0, 7},
    {"tree 8x2", call_tree, 8, 2, 255, 255, 0, 0, 255},
    {"ladder 1", call_ladder, 1, 0, 3, 4, 1, 3, 1},
    {"ladder 3", call_ladder, 3, 0, 9, 12, 1, 9, 3},
    {"ladder 20", call_ladder, 20, 0, 60, 80, 1, 60, 20},
    {"fourbars 1", call_fourbars, 1, 0, 3, 4, 1, 3, 1},
    {"fourbars 3", call_fourbars, 3, 0, 7, 10, 1, 9, 1},
    {"fourbars 20", call_fourbars, 20, 0, 41, 61, 1, 60, 1},
    {"rope 1", call_rope, 1, 0, 1, 1, 0, 0, 3},
    {"rope 6", call_rope, 6, 0, 6, 6, 0, 0, 18},
    {"ropeladder 1", call_ropeladder, 1, 0, 3, 4, 1, 0, 6},
    {"ropeladder 7", call_ropeladder, 7, 0, 21, 28, 1, 0, 42},
};
#define NCASE (sizeof cases / sizeof cases[0])

/* Tree: names, parents, pin angles (the documented fan), no two rods alike. */
static void check_tree(const gen_case *c, const ks_scene *s, const ks_model *m) {
  long n = m->nbody, B = c->b;
  check_names(c->label, s, 0, 0, "rod", 1, n);
  check_names(c->label, s, 1, 0, "pin", 1, n);
  /* level of each rod (1-based), from the level sizes 1, B, B^2, ... */
  int *level = calloc((size_t)n + 1, sizeof *level);
  long first = 1, size = 1;
  for (int l = 1; first <= n; l++, first += size, size *= B)
    for (long k = first; k < first + size && k <= n; k++) level[k] = l;
  for (long k = 1; k <= n; k++) {
    const ks_scene_joint *j = &s->joints[k - 1];
    long parent = k == 1 ? 0 : (k - 2) / B + 1, i = k == 1 ? 0 : (k - 2) % B;
    CHECK(j->child == k - 1 && j->parent == parent - 1, "%s: pin%ld joins %d to %d, expected %ld to %ld", c->label,
          k, j->parent, j->child, parent - 1, k - 1);
    double want = k == 1 ? 0 : ((double)i - 0.5 * (double)(B - 1)) * (PI / 2) / pow((double)B, level[parent]);
    CHECK(fabs(j->q0[0] - want) < 1e-15, "%s: pin%ld q0 = %.17g, expected %.17g", c->label, k, j->q0[0], want);
    rod_state r = rod_at(m, (int)k - 1);
    if (k == 1) {
      const double origin[3] = {0, 0, 0};
      CHECK(dist3(r.base, origin) < 1e-14, "%s: rod1 does not start at the origin", c->label);
    } else {
      rod_state p = rod_at(m, (int)parent - 1);
      double rel = atan2(p.dir[0] * r.dir[1] - p.dir[1] * r.dir[0], p.dir[0] * r.dir[0] + p.dir[1] * r.dir[1]);
      CHECK(dist3(r.base, p.tip) < 1e-12, "%s: rod%ld does not start at its parent's tip", c->label, k);
      CHECK(fabs(rel - want) < 1e-12, "%s: rod%ld at %.17g to its parent, expected %.17g", c->label, k, rel, want);
    }
    CHECK(fabs(r.dir[2]) < 1e-15 && fabs(r.r[2]) < 1e-15, "%s: rod%ld leaves the plane", c->label, k);
    CHECK(fabs(atan2(r.dir[1], r.dir[0])) <= PI / 4 + 1e-12, "%s: rod%ld more than 45 degrees from +x", c->label,
          k);
  }
  /* no two rods coincide (same base and direction) */
  int alike = 0;
  for (long a = 0; a < n && !alike; a++) {
    rod_state ra = rod_at(m, (int)a);
    for (long b = a + 1; b < n && !alike; b++) {
      rod_state rb = rod_at(m, (int)b);
      if (dist3(ra.base, rb.base) < 1e-9 && dist3(ra.dir, rb.dir) < 1e-9) {
        CHECK(0, "%s: rod%ld and rod%ld coincide", c->label, a + 1, b + 1);
        alike = 1;
      }
    }
  }
  free(level);
}

/* Ladder: rails along +x at y = 0 and 1, vertical rungs at x = 1..N, the
 * documented names and ground pins, at rest. */
static void check_ladder(const gen_case *c, const ks_scene *s, const ks_model *m) {
  long n = c->a;
  check_names(c->label, s, 0, 0, "lower", 1, n);
  check_names(c->label, s, 0, (int)n, "upper", 1, n);
  check_names(c->label, s, 0, (int)(2 * n), "rung", 1, n);
  check_names(c->label, s, 1, 0, "lpin", 1, n);
  check_names(c->label, s, 1, (int)n, "upin", 1, n);
  check_names(c->label, s, 1, (int)(2 * n), "foot", 1, n);
  check_names(c->label, s, 1, (int)(3 * n), "head", 1, n);
  CHECK(s->joints[0].parent == -1 && s->joints[n].parent == -1 && s->joints[n].parent_pos[1] == 1,
        "%s: the rails are not pinned to ground at (0,0,0) and (0,1,0)", c->label);
  double e = 0;
  for (long k = 1; k <= n; k++) {
    rod_state lo = rod_at(m, (int)k - 1), up = rod_at(m, (int)(n + k - 1)), rung = rod_at(m, (int)(2 * n + k - 1));
    double lo_base[3] = {(double)k - 1, 0, 0}, lo_tip[3] = {(double)k, 0, 0};
    double up_base[3] = {(double)k - 1, 1, 0}, up_tip[3] = {(double)k, 1, 0};
    e = fmax(e, fmax(dist3(lo.base, lo_base), dist3(lo.tip, lo_tip)));
    e = fmax(e, fmax(dist3(up.base, up_base), dist3(up.tip, up_tip)));
    e = fmax(e, fmax(dist3(rung.base, lo_tip), dist3(rung.tip, up_tip)));
  }
  CHECK(e < 1e-12, "%s: the layout is %g away from the rails and rungs", c->label, e);
  for (int i = 0; i < m->nv; i++) CHECK(m->v0[i] == 0, "%s: not at rest (v0[%d] = %g)", c->label, i, m->v0[i]);
}

/* Fourbars: squares on the ground line, the crank tips at +1 m/s along x, couplers translating. */
static void check_fourbars(const gen_case *c, const ks_scene *s, const ks_model *m) {
  long n = c->a;
  check_names(c->label, s, 0, 0, "crank", 0, n + 1);
  check_names(c->label, s, 0, (int)(n + 1), "coupler", 1, n);
  check_names(c->label, s, 1, 0, "ground", 0, n + 1);
  check_names(c->label, s, 1, (int)(n + 1), "left", 1, n);
  check_names(c->label, s, 1, (int)(2 * n + 1), "right", 1, n);
  double e = 0, ev = 0;
  const double plus_x[3] = {1, 0, 0};
  for (long k = 0; k <= n; k++) {
    rod_state cr = rod_at(m, (int)k);
    double pivot[3] = {(double)k, 0, 0}, tip[3] = {(double)k, 1, 0}, vtip[3], vpivot[3], d[3];
    e = fmax(e, fmax(dist3(cr.base, pivot), dist3(cr.tip, tip)));
    for (int i = 0; i < 3; i++) d[i] = 0.5 * cr.dir[i];
    point_velocity(vtip, &cr, d);
    for (int i = 0; i < 3; i++) d[i] = -d[i];
    point_velocity(vpivot, &cr, d);
    ev = fmax(ev, fmax(dist3(vtip, plus_x), dist3(vpivot, (double[3]){0, 0, 0})));
    if (k == 0) CHECK(dist3(vtip, plus_x) < 1e-14, "%s: crank0's tip moves at [%g %g %g], not +1 m/s along x",
                      c->label, vtip[0], vtip[1], vtip[2]);
  }
  for (long k = 1; k <= n; k++) {
    rod_state cp = rod_at(m, (int)(n + k));
    double left[3] = {(double)k - 1, 1, 0}, right[3] = {(double)k, 1, 0}, w0[3] = {0, 0, 0};
    e = fmax(e, fmax(dist3(cp.base, left), dist3(cp.tip, right)));
    ev = fmax(ev, fmax(dist3(cp.v, plus_x), dist3(cp.w, w0)));
  }
  CHECK(e < 1e-12, "%s: the cranks and couplers are %g away from the squares", c->label, e);
  CHECK(ev < 1e-12, "%s: velocities %g away from the translating row", c->label, ev);
}

/* Rope: along +x on spherical joints, identity q0, only the last rod moving,
 * its tip at 0.5 m/s along -z. */
static void check_rope(const gen_case *c, const ks_scene *s, const ks_model *m) {
  long n = c->a;
  check_names(c->label, s, 0, 0, "rod", 1, n);
  check_names(c->label, s, 1, 0, "ball", 1, n);
  double e = 0;
  for (long k = 1; k <= n; k++) {
    const ks_scene_joint *j = &s->joints[k - 1];
    CHECK(j->type == KS_JOINT_SPHERICAL && j->q0[0] == 1 && j->q0[1] == 0 && j->q0[2] == 0 && j->q0[3] == 0,
          "%s: ball%ld is not a spherical joint at identity", c->label, k);
    rod_state r = rod_at(m, (int)k - 1);
    double base[3] = {(double)k - 1, 0, 0}, tip[3] = {(double)k, 0, 0};
    e = fmax(e, fmax(dist3(r.base, base), dist3(r.tip, tip)));
    if (k < n) CHECK(dist3(r.v, (double[3]){0, 0, 0}) == 0 && dist3(r.w, (double[3]){0, 0, 0}) == 0,
                     "%s: rod%ld is not at rest", c->label, k);
  }
  CHECK(e < 1e-12, "%s: the rods are %g away from [k-1, k] on the x axis", c->label, e);
  rod_state last = rod_at(m, (int)n - 1);
  double vtip[3], d[3] = {0.5 * last.dir[0], 0.5 * last.dir[1], 0.5 * last.dir[2]};
  point_velocity(vtip, &last, d);
  CHECK(dist3(vtip, (double[3]){0, 0, -0.5}) < 1e-14, "%s: the last tip moves at [%g %g %g], not 0.5 m/s along -z",
        c->label, vtip[0], vtip[1], vtip[2]);
}

/* Rope ladder: the ropes' rods join nodes k-1 and k of the helicoid
 * (k cos(0.1), -/+ 0.5 sin(0.2 k), -/+ 0.5 cos(0.2 k)), rung k joins node k of
 * the left rope to node k of the right, every joint spherical, all at rest,
 * and no plane holds it (ks_model_planar). */
static void check_ropeladder(const gen_case *c, const ks_scene *s, const ks_model *m) {
  long n = c->a;
  check_names(c->label, s, 0, 0, "left", 1, n);
  check_names(c->label, s, 0, (int)n, "right", 1, n);
  check_names(c->label, s, 0, (int)(2 * n), "rung", 1, n);
  check_names(c->label, s, 1, 0, "lball", 1, n);
  check_names(c->label, s, 1, (int)n, "rball", 1, n);
  check_names(c->label, s, 1, (int)(2 * n), "lend", 1, n);
  check_names(c->label, s, 1, (int)(3 * n), "rend", 1, n);
  double e = 0, ev = 0;
  for (long k = 1; k <= n; k++)
    for (int side = -1; side <= 1; side += 2) {
      double a = 0.2 * (double)k, a0 = 0.2 * (double)(k - 1), d = cos(0.1);
      double node[3] = {(double)k * d, side * 0.5 * sin(a), side * 0.5 * cos(a)};
      double prev[3] = {(double)(k - 1) * d, side * 0.5 * sin(a0), side * 0.5 * cos(a0)};
      rod_state r = rod_at(m, (int)((side < 0 ? 0 : n) + k - 1));
      e = fmax(e, fmax(dist3(r.base, prev), dist3(r.tip, node)));
      ev = fmax(ev, fmax(dist3(r.v, (double[3]){0, 0, 0}), dist3(r.w, (double[3]){0, 0, 0})));
      if (side > 0) {
        double left[3] = {node[0], -node[1], -node[2]};
        rod_state g = rod_at(m, (int)(2 * n + k - 1));
        e = fmax(e, fmax(dist3(g.base, left), dist3(g.tip, node)));
      }
    }
  for (int j = 0; j < s->njoint; j++)
    CHECK(s->joints[j].type == KS_JOINT_SPHERICAL, "%s: joint %s is not spherical", c->label, s->joints[j].name);
  CHECK(e < 1e-12, "%s: the rods are %g away from the helicoid's nodes", c->label, e);
  CHECK(ev == 0, "%s: not at rest (%g)", c->label, ev);
  char why[256];
  CHECK(!ks_model_planar(m, why, sizeof why), "%s: taken as planar", c->label);
}

/* Every case: load, compile, counts, guesses, layout. */
static void test_cases(void) {
  for (size_t i = 0; i < NCASE; i++) {
    const gen_case *c = &cases[i];
    char *text = gen_text(c->fn, c->a, c->b);
    if (!text) continue;
    ks_scene *s;
    ks_model *m;
    if (!load_compile(c->label, text, &s, &m)) {
      check_counts(c, m);
      check_body_guesses(c->label, s, m);
      if (c->fn == call_tree) check_tree(c, s, m);
      else if (c->fn == call_ladder) check_ladder(c, s, m);
      else if (c->fn == call_fourbars) check_fourbars(c, s, m);
      else if (c->fn == call_rope) check_rope(c, s, m);
      else check_ropeladder(c, s, m);
      CHECK(s->gravity[1] == -9.81 && s->gravity[0] == 0 && s->gravity[2] == 0, "%s: gravity is not 9.81 in -y",
            c->label);
    }
    ks_model_free(&m);
    ks_scene_free(&s);
    free(text);
  }
}

/* ---- limits and errors ------------------------------------------------ */

/* Sizes out of range are KS_ERR_ARGUMENT; the tree's size saturates; write
 * errors are KS_ERR_IO. */
static void test_limits(void) {
  long n = -1;
  CHECK(ks_gen_tree_size(1, 1, &n) == 0 && n == 1, "tree 1x1: %ld rods", n);
  CHECK(ks_gen_tree_size(KS_GEN_MAX, 1, &n) == 0 && n == KS_GEN_MAX, "tree 10^6 x 1: %ld rods", n);
  CHECK(ks_gen_tree_size(2, KS_GEN_MAX - 1, &n) == 0 && n == KS_GEN_MAX, "tree 2 x (10^6-1): %ld rods", n);
  CHECK(ks_gen_tree_size(19, 2, &n) == 0 && n == 524287, "tree 19x2: %ld rods", n);
  CHECK(ks_gen_tree_size(20, 2, &n) == KS_ERR_ARGUMENT && n == KS_GEN_MAX + 1, "tree 20x2: %ld rods", n);
  CHECK(ks_gen_tree_size(3, 1000, &n) == KS_ERR_ARGUMENT, "tree 3x1000 accepted (%ld rods)", n);
  CHECK(ks_gen_tree_size(KS_GEN_MAX, KS_GEN_MAX, &n) == KS_ERR_ARGUMENT && n == KS_GEN_MAX + 1,
        "tree 10^6 x 10^6: %ld rods", n);
  CHECK(ks_gen_tree_size(2, LONG_MAX, &n) == KS_ERR_ARGUMENT && n == KS_GEN_MAX + 1,
        "tree 2 x LONG_MAX: %ld rods (overflow)", n);
  CHECK(ks_gen_tree_size(0, 2, &n) == KS_ERR_ARGUMENT, "tree depth 0 accepted");
  CHECK(ks_gen_tree_size(2, 0, &n) == KS_ERR_ARGUMENT, "tree branching 0 accepted");

  FILE *sink = fopen("/dev/null", "w");
  CHECK(sink != NULL, "cannot open /dev/null");
  if (!sink) return;
  CHECK(ks_gen_tree_write(sink, 20, 2) == KS_ERR_ARGUMENT, "tree 20x2 written");
  CHECK(ks_gen_tree_write(sink, 0, 1) == KS_ERR_ARGUMENT, "tree depth 0 written");
  CHECK(ks_gen_tree_write(NULL, 2, 2) == KS_ERR_ARGUMENT, "tree to NULL written");
  int (*sized[4])(FILE *, long) = {ks_gen_ladder_write, ks_gen_fourbars_write, ks_gen_rope_write,
                                   ks_gen_ropeladder_write};
  for (int g = 0; g < 4; g++) {
    CHECK(sized[g](sink, 0) == KS_ERR_ARGUMENT, "generator %d: n = 0 written", g);
    CHECK(sized[g](sink, -5) == KS_ERR_ARGUMENT, "generator %d: n = -5 written", g);
    CHECK(sized[g](sink, g == 3 ? KS_GEN_MAX / 3 + 1 : KS_GEN_MAX + 1) == KS_ERR_ARGUMENT,
          "generator %d: n over its limit written", g);
    CHECK(sized[g](NULL, 3) == KS_ERR_ARGUMENT, "generator %d: NULL stream written", g);
  }
  fclose(sink);
  FILE *ro = fopen("/dev/null", "r"); /* writes fail */
  CHECK(ro != NULL, "cannot open /dev/null for reading");
  if (!ro) return;
  CHECK(ks_gen_tree_write(ro, 3, 2) == KS_ERR_IO, "tree: a write error not reported");
  for (int g = 0; g < 4; g++) {
    clearerr(ro);
    CHECK(sized[g](ro, 3) == KS_ERR_IO, "generator %d: a write error not reported", g);
  }
  fclose(ro);
}

/* ---- large sizes ---------------------------------------------------------- */

/* Seconds since an arbitrary start. */
static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Each generator at size n through a file: load_file, compile, counts. */
static void test_large(long n, const char *dir) {
  long depth = 1, size = 1, tree_n = 1; /* the deepest binary tree within n rods */
  while (tree_n + 2 * size <= n) size *= 2, tree_n += size, depth++;
  const gen_case big[] = {
      {"tree", call_tree, depth, 2, (int)tree_n, (int)tree_n, 0, 0, (int)tree_n},
      {"ladder", call_ladder, n, 0, (int)(3 * n), (int)(4 * n), 1, (int)(3 * n), (int)n},
      {"fourbars", call_fourbars, n, 0, (int)(2 * n + 1), (int)(3 * n + 1), 1, (int)(3 * n), 1},
      {"rope", call_rope, n, 0, (int)n, (int)n, 0, 0, (int)(3 * n)},
      {"ropeladder", call_ropeladder, n / 3, 0, (int)(3 * (n / 3)), (int)(4 * (n / 3)), 1, 0, (int)(6 * (n / 3))},
  };
  char path[1024];
  for (size_t i = 0; i < sizeof big / sizeof big[0]; i++) {
    const gen_case *c = &big[i];
    snprintf(path, sizeof path, "%s/test_gen_%s_%ld.json", dir, c->label, n);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL, "cannot write %s", path);
    if (!f) continue;
    double t0 = now();
    int rc = c->fn(f, c->a, c->b);
    long bytes = ftell(f);
    fclose(f);
    double t1 = now();
    CHECK(rc == 0, "%s %ld: returned %d", c->label, n, rc);
    ks_scene *s = NULL;
    ks_model *m = NULL;
    ks_error err = {0, ""};
    rc = ks_scene_load_file(path, &s, &err);
    double t2 = now();
    CHECK(rc == 0, "%s %ld: %s", c->label, n, err.text);
    if (!rc) {
      CHECK(s->nbody == c->nbody && s->njoint == c->njoint, "%s %ld: %d bodies, %d joints, expected %d, %d",
            c->label, n, s->nbody, s->njoint, c->nbody, c->njoint);
      CHECK(s->nwarning == 0, "%s %ld: %d warnings", c->label, n, s->nwarning);
    }
    /* the compiler's loop-block rank grows as the cube of a block's rows:
     * compile only the scenes without loops at this size */
    if (!rc && c->nblock == 0) rc = ks_model_compile(s, &m, &err);
    double t3 = now();
    CHECK(rc == 0, "%s %ld: %s", c->label, n, err.text);
    if (m) check_counts(c, m);
    printf("gen=%s n=%ld bodies=%d bytes=%ld gen_s=%.3f load_s=%.3f compile_s=%.3f\n", c->label,
           c->fn == call_tree ? tree_n : n, s ? s->nbody : -1, bytes, t1 - t0, t2 - t1, t3 - t2);
    ks_model_free(&m);
    ks_scene_free(&s);
    remove(path);
  }
}

int main(int argc, char **argv) {
  if (argc >= 3 && !strcmp(argv[1], "--large")) {
    test_large(atol(argv[2]), argc >= 4 ? argv[3] : ".");
    return tu_result("test_gen --large");
  }
  test_cases();
  test_limits();
  return tu_result("test_gen");
}
