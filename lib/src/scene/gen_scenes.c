/* Scene generators for scaling studies (`kanesim gen tree|ladder|fourbars|rope|ropeladder`),
 * streamed as JSON like ks_gen_chain_write: one body or joint a line, numbers
 * as %.17g, no whole-scene buffer.
 *
 * Every rod is the chain's rod: 1 kg, 1 m along its body x axis, mass centre
 * at its middle, inertia [1e-4, 1/12, 1/12] kg m². Every scene is consistent
 * at q0/u0 (each loop closes exactly, up to rounding of sin and cos), and
 * every body also carries its initial pose (and velocity when moving) as the
 * guess the contract allows, equal to what the joints give.
 *
 * Layouts (world axes, gravity 9.81 in -y):
 *
 *   tree D B   a full tree of D levels with B children a rod (N = 1 + B + ... +
 *              B^(D-1) rods), planar in the x-y plane, revolute joints about z.
 *              rod1 is pinned to ground at the origin and lies along +x; the B
 *              children of a rod are pinned at its tip (+x end). The children of
 *              a level-l rod (the root is level 1) sit at relative angles
 *              (i - (B-1)/2) * (pi/2) / B^l, i = 0..B-1 (their pins' q0), so the
 *              absolute angle of a rod is a base-B number: rods of one level all
 *              point different ways, siblings never coincide, every rod stays
 *              within 45 degrees of +x. B = 1 is the chain of D rods. Names rod1..rodN,
 *              pin1..pinN breadth-first (pin k joins rod k to its parent).
 *   ladder N   two horizontal rails in the x-y plane along +x, lower1..lowerN
 *              on [k-1, k] x {0} and upper1..upperN on [k-1, k] x {1}, each rail
 *              pinned to ground at its start ((0,0,0) and (0,1,0)) and end to
 *              end; N vertical rungs rung1..rungN, rung k from (k,0) to (k,1)
 *              pinned to the tips of lower k and upper k. N closed loops (N
 *              parallelograms, the first closed by the ground: a cantilever
 *              pinned to a wall at x = 0 that shears under gravity), N dof.
 *              Joints lpin1..N, upin1..N (rails), foot1..N (lower k - rung k),
 *              head1..N (upper k - rung k), all revolute about z, at rest.
 *   fourbars N a row of N parallelogram four-bars sharing cranks: cranks
 *              crank0..crankN pinned to ground at (k,0,0) (joints
 *              ground0..groundN, q0 = pi/2) pointing up (+y); couplers
 *              coupler1..couplerN, coupler k from the tip of crank k-1 to the
 *              tip of crank k (joints left1..leftN and right1..rightN, q0 =
 *              -pi/2): a row of unit squares standing on the ground line. Every
 *              crank turns at -1 rad/s (tips at +1 m/s along x), the couplers
 *              translate (left/right u0 = +1): exactly consistent. It falls
 *              through the all-horizontal configuration, which is singular.
 *              N loops, 1 dof.
 *   rope N     N rods rod1..rodN on spherical joints ball1..ballN, end to end
 *              along +x from the origin like the chain, q0 identity; at rest
 *              except the last rod, flicked sideways: ballN's u0 = [0, 0.5, 0]
 *              (rad/s about the rod's body y, vertical at the start), so its tip
 *              starts at 0.5 m/s along -z and the rope moves in 3-D. 3N dof.
 *   ropeladder N  a twisted rope ladder hanging from a wall at x = 0: two ropes
 *              left1..leftN and right1..rightN of rods on spherical joints,
 *              joined by N rungs rung1..rungN with a spherical joint at each
 *              end, at rest. Node k of the left (right) rope is
 *              (k d, -/+ 0.5 sin(k a), -/+ 0.5 cos(k a)) with a = ROPELADDER_TWIST
 *              rad a rung and d = cos(a / 2), so every rod (ropes and rungs) is
 *              1 m long and each rung turns by a about the x axis from the one
 *              before: a helicoid, never flat (`check` says planar=0), and it
 *              falls under gravity in 3-D. Joints lball1..N, rball1..N (ropes:
 *              ground anchors at (0, 0, -+0.5), then end to end), lend1..N
 *              (left k's tip - rung k's -x end), rend1..N (right k's tip - rung
 *              k's +x end). N loops in one block, 6N dof (3N of them the rods'
 *              spins about their own axes). */
#include "kanesim/scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Constants shared with gen_chain.c (the contract's rod and scene). */
#define ROD_MASS 1.0
#define ROD_LENGTH 1.0
#define GEN_GRAVITY 9.81
#define GEN_T_END 1.0
#define GEN_DT_OUT 0.01
#define HALF_PI 1.5707963267948966

/* The rope's sideways flick of the last rod (rad/s about its body y). */
#define ROPE_FLICK 0.5
/* The rope ladder's twist between consecutive rungs (rad about x). */
#define ROPELADDER_TWIST 0.2
/* The fourbars' crank rate (rad/s about z): crank tips at +1 m/s along x. */
#define FOURBARS_RATE (-1.0)

/* ---- writing helpers ----------------------------------------------------- */

/* Open the scene object: name, gravity, and the start of the bodies array. */
static void put_head(FILE *f, const char *title) {
  fprintf(f, "{\n  \"name\": \"%s\",\n  \"gravity\": [0, %.17g, 0],\n  \"bodies\": [\n", title, -GEN_GRAVITY);
}

/* Close the joints array and the scene; flush. 0 or KS_ERR_IO. */
static int put_tail(FILE *f) {
  fprintf(f, "  ],\n  \"forces\": [],\n  \"simulation\": {\"t_end\": %.17g, \"dt_out\": %.17g}\n}\n", GEN_T_END,
          GEN_DT_OUT);
  if (fflush(f) != 0 || ferror(f)) return KS_ERR_IO;
  return KS_OK;
}

/* One rod body line: name PREFIXk, mass centre r (world), rotated by angle
 * about world z (omitted when 0), optional velocity v and angular velocity w
 * (world; NULL: at rest); more: a comma follows. */
static void put_rod(FILE *f, const char *prefix, long k, const double r[3], double angle, const double *v,
                    const double *w, int more) {
  const double mass = ROD_MASS, len = ROD_LENGTH;
  fprintf(f, "    {\"name\": \"%s%ld\", \"mass\": %.17g, \"inertia\": [%.17g, %.17g, %.17g], "
             "\"position\": [%.17g, %.17g, %.17g]",
          prefix, k, mass, 1e-4 * mass * len * len, mass * len * len / 12.0, mass * len * len / 12.0, r[0], r[1],
          r[2]);
  if (angle != 0) fprintf(f, ", \"rotation\": [%.17g, 0, 0, %.17g]", cos(0.5 * angle), sin(0.5 * angle));
  if (v) fprintf(f, ", \"velocity\": [%.17g, %.17g, %.17g]", v[0], v[1], v[2]);
  if (w) fprintf(f, ", \"angular_velocity\": [%.17g, %.17g, %.17g]", w[0], w[1], w[2]);
  fputs(more ? "},\n" : "}\n", f);
}

/* One joint line, frames unrotated: name NAMEk, parent and child body names
 * as given, frame origins px (parent, with py along y: ground pins) and cx
 * along the bodies' x, q0 and u0 as JSON text; more: a comma follows. */
static void put_joint(FILE *f, const char *name, long k, const char *type, const char *parent, const char *child,
                      double px, double py, double cx, const char *q0, const char *u0, int more) {
  fprintf(f, "    {\"name\": \"%s%ld\", \"type\": \"%s\", \"parent\": \"%s\", \"child\": \"%s\", "
             "\"parent_frame\": {\"position\": [%.17g, %.17g, 0]}, \"child_frame\": {\"position\": [%.17g, 0, 0]}, "
             "\"q0\": %s, \"u0\": %s}%s\n",
          name, k, type, parent, child, px, py, cx, q0, u0, more ? "," : "");
}

/* "PREFIXk" into buf (size 32). */
static const char *body_name(char buf[32], const char *prefix, long k) {
  snprintf(buf, 32, "%s%ld", prefix, k);
  return buf;
}

/* ---- tree ------------------------------------------------------------------ */

/* Number of rods of the full tree with depth levels and branching children a
 * rod, saturated at KS_GEN_MAX + 1. 0, or KS_ERR_ARGUMENT when depth or
 * branching is below 1 or the tree has more than KS_GEN_MAX rods. */
int ks_gen_tree_size(long depth, long branching, long *nrod) {
  long total = 0, level = 1;
  if (nrod) *nrod = 0;
  if (depth < 1 || branching < 1) return KS_ERR_ARGUMENT;
  for (long l = 1; l <= depth && total <= KS_GEN_MAX; l++) {
    total += level;
    if (level > KS_GEN_MAX / branching) level = KS_GEN_MAX + 1; /* no overflow */
    else level *= branching;
  }
  if (total > KS_GEN_MAX) total = KS_GEN_MAX + 1;
  if (nrod) *nrod = total;
  return total > KS_GEN_MAX ? KS_ERR_ARGUMENT : KS_OK;
}

/* Breadth-first walk of the tree: rod k, its parent (0 = ground), its index
 * among its siblings and its pin's q0. */
typedef struct {
  long branching;
  long k;          /* current rod, 1-based */
  long parent;     /* its parent rod, 0: ground */
  long child;      /* its index among the parent's children, 0..branching-1 */
  long level_last; /* last rod of the parent's level */
  double delta;    /* angle step between the parent's children */
  double theta;    /* the rod's angle relative to its parent (its pin's q0) */
} tree_walk;

/* Start at the root rod. */
static void tree_walk_start(tree_walk *w, long branching) {
  w->branching = branching;
  w->k = 1;
  w->parent = 0;
  w->child = branching - 1; /* the next step starts the root's children */
  w->level_last = 1;
  w->delta = HALF_PI / (double)branching;
  w->theta = 0;
}

/* Step to the next rod breadth-first. */
static void tree_walk_next(tree_walk *w) {
  w->k++;
  if (++w->child == w->branching) {
    w->child = 0;
    if (++w->parent > w->level_last) { /* the parent starts a new level */
      w->level_last = w->k - 1;
      w->delta /= (double)w->branching;
    }
  }
  w->theta = ((double)w->child - 0.5 * (double)(w->branching - 1)) * w->delta;
}

/* Write the tree scene (layout above). Returns 0, KS_ERR_ARGUMENT when the
 * tree is empty or has more than KS_GEN_MAX rods, KS_ERR_MEMORY, KS_ERR_IO. */
int ks_gen_tree_write(FILE *f, long depth, long branching) {
  long n;
  if (!f || ks_gen_tree_size(depth, branching, &n)) return KS_ERR_ARGUMENT;
  /* tip position and absolute angle of every rod, index 0 the ground */
  double *tip = malloc((size_t)(n + 1) * 2 * sizeof(double));
  double *phi = malloc((size_t)(n + 1) * sizeof(double));
  if (!tip || !phi) {
    free(tip);
    free(phi);
    return KS_ERR_MEMORY;
  }
  char title[96], pname[32], cname[32], q0[32];
  snprintf(title, sizeof title, "tree of %ld rods (depth %ld, branching %ld)", n, depth, branching);
  put_head(f, title);
  tip[0] = tip[1] = phi[0] = 0;
  tree_walk w;
  tree_walk_start(&w, branching);
  for (long k = 1; k <= n; k++, tree_walk_next(&w)) {
    double a = phi[w.parent] + w.theta, c = cos(a), s = sin(a);
    const double *base = tip + 2 * w.parent;
    double r[3] = {base[0] + 0.5 * ROD_LENGTH * c, base[1] + 0.5 * ROD_LENGTH * s, 0};
    phi[k] = a;
    tip[2 * k] = base[0] + ROD_LENGTH * c;
    tip[2 * k + 1] = base[1] + ROD_LENGTH * s;
    put_rod(f, "rod", k, r, a, NULL, NULL, k < n);
  }
  free(tip);
  free(phi);
  fputs("  ],\n  \"joints\": [\n", f);
  tree_walk_start(&w, branching);
  for (long k = 1; k <= n; k++, tree_walk_next(&w)) {
    snprintf(q0, sizeof q0, "%.17g", w.theta);
    put_joint(f, "pin", k, "revolute", w.parent ? body_name(pname, "rod", w.parent) : "ground",
              body_name(cname, "rod", k), w.parent ? 0.5 * ROD_LENGTH : 0, 0, -0.5 * ROD_LENGTH, q0, "0", k < n);
  }
  return put_tail(f);
}

/* ---- ladder ---------------------------------------------------------------- */

/* Write the ladder scene (layout above). 0, KS_ERR_ARGUMENT for n outside
 * 1..KS_GEN_MAX, KS_ERR_IO. */
int ks_gen_ladder_write(FILE *f, long n) {
  if (!f || n < 1 || n > KS_GEN_MAX) return KS_ERR_ARGUMENT;
  const double len = ROD_LENGTH, half = 0.5 * ROD_LENGTH;
  char title[64], pname[32], cname[32], q0[32];
  snprintf(title, sizeof title, "ladder of %ld rungs", n);
  put_head(f, title);
  for (long k = 1; k <= n; k++) {
    double r[3] = {((double)k - 0.5) * len, 0, 0};
    put_rod(f, "lower", k, r, 0, NULL, NULL, 1);
  }
  for (long k = 1; k <= n; k++) {
    double r[3] = {((double)k - 0.5) * len, len, 0};
    put_rod(f, "upper", k, r, 0, NULL, NULL, 1);
  }
  for (long k = 1; k <= n; k++) {
    double r[3] = {(double)k * len, half, 0};
    put_rod(f, "rung", k, r, HALF_PI, NULL, NULL, k < n);
  }
  fputs("  ],\n  \"joints\": [\n", f);
  /* the rails: ground pins at (0,0,0) and (0,1,0), then end to end */
  for (int rail = 0; rail < 2; rail++) {
    const char *prefix = rail ? "upper" : "lower";
    for (long k = 1; k <= n; k++)
      put_joint(f, rail ? "upin" : "lpin", k, "revolute", k > 1 ? body_name(pname, prefix, k - 1) : "ground",
                body_name(cname, prefix, k), k > 1 ? half : 0, k > 1 ? 0 : rail * len, -half, "0", "0", 1);
  }
  /* the rungs: their -x end at the lower rail, their +x end at the upper */
  snprintf(q0, sizeof q0, "%.17g", HALF_PI);
  for (long k = 1; k <= n; k++)
    put_joint(f, "foot", k, "revolute", body_name(pname, "lower", k), body_name(cname, "rung", k), half, 0, -half,
              q0, "0", 1);
  for (long k = 1; k <= n; k++)
    put_joint(f, "head", k, "revolute", body_name(pname, "upper", k), body_name(cname, "rung", k), half, 0, half,
              q0, "0", k < n);
  return put_tail(f);
}

/* ---- fourbars ------------------------------------------------------------- */

/* Write the row of four-bars (layout above). 0, KS_ERR_ARGUMENT for n
 * outside 1..KS_GEN_MAX, KS_ERR_IO. */
int ks_gen_fourbars_write(FILE *f, long n) {
  if (!f || n < 1 || n > KS_GEN_MAX) return KS_ERR_ARGUMENT;
  const double len = ROD_LENGTH, half = 0.5 * ROD_LENGTH, rate = FOURBARS_RATE;
  char title[64], pname[32], cname[32], q0[32], u0[32];
  snprintf(title, sizeof title, "row of %ld four-bars", n);
  put_head(f, title);
  /* cranks turn at rate about z; their mass centres at (k, L/2) move at -rate L/2 along x */
  const double w_crank[3] = {0, 0, rate}, v_crank[3] = {-rate * half, 0, 0}, v_coupler[3] = {-rate * len, 0, 0};
  for (long k = 0; k <= n; k++) {
    double r[3] = {(double)k * len, half, 0};
    put_rod(f, "crank", k, r, HALF_PI, v_crank, w_crank, 1);
  }
  for (long k = 1; k <= n; k++) {
    double r[3] = {((double)k - 0.5) * len, len, 0};
    put_rod(f, "coupler", k, r, 0, v_coupler, NULL, k < n);
  }
  fputs("  ],\n  \"joints\": [\n", f);
  snprintf(q0, sizeof q0, "%.17g", HALF_PI);
  snprintf(u0, sizeof u0, "%.17g", rate);
  for (long k = 0; k <= n; k++)
    put_joint(f, "ground", k, "revolute", "ground", body_name(cname, "crank", k), (double)k * len, 0, -half, q0, u0,
              1);
  /* coupler k relative to its cranks: -pi/2, turning at -rate (it translates) */
  snprintf(q0, sizeof q0, "%.17g", -HALF_PI);
  snprintf(u0, sizeof u0, "%.17g", -rate);
  for (long k = 1; k <= n; k++)
    put_joint(f, "left", k, "revolute", body_name(pname, "crank", k - 1), body_name(cname, "coupler", k), half, 0,
              -half, q0, u0, 1);
  for (long k = 1; k <= n; k++)
    put_joint(f, "right", k, "revolute", body_name(pname, "crank", k), body_name(cname, "coupler", k), half, 0, half,
              q0, u0, k < n);
  return put_tail(f);
}

/* ---- rope ------------------------------------------------------------------ */

/* Write the rope (layout above). 0, KS_ERR_ARGUMENT for n outside
 * 1..KS_GEN_MAX, KS_ERR_IO. */
int ks_gen_rope_write(FILE *f, long n) {
  if (!f || n < 1 || n > KS_GEN_MAX) return KS_ERR_ARGUMENT;
  const double len = ROD_LENGTH, half = 0.5 * ROD_LENGTH, flick = ROPE_FLICK;
  char title[64], pname[32], cname[32], u0[96];
  snprintf(title, sizeof title, "rope of %ld rods", n);
  put_head(f, title);
  /* the last rod turns at flick about y through its base at (n-1, 0, 0) */
  const double w_last[3] = {0, flick, 0}, v_last[3] = {0, 0, -flick * half};
  for (long k = 1; k <= n; k++) {
    double r[3] = {((double)k - 0.5) * len, 0, 0};
    put_rod(f, "rod", k, r, 0, k == n ? v_last : NULL, k == n ? w_last : NULL, k < n);
  }
  fputs("  ],\n  \"joints\": [\n", f);
  snprintf(u0, sizeof u0, "[0, %.17g, 0]", flick);
  for (long k = 1; k <= n; k++)
    put_joint(f, "ball", k, "spherical", k > 1 ? body_name(pname, "rod", k - 1) : "ground", body_name(cname, "rod", k),
              k > 1 ? half : 0, 0, -half, "[1, 0, 0, 0]", k == n ? u0 : "[0, 0, 0]", k < n);
  return put_tail(f);
}

/* ---- ropeladder ------------------------------------------------------------ */

/* The rope ladder's node k (0: the wall anchor) of the left (side -1) or right (+1) rope. */
static void ropeladder_node(long k, int side, double p[3]) {
  double a = ROPELADDER_TWIST * (double)k;
  p[0] = (double)k * cos(0.5 * ROPELADDER_TWIST) * ROD_LENGTH;
  p[1] = side * 0.5 * ROD_LENGTH * sin(a);
  p[2] = side * 0.5 * ROD_LENGTH * cos(a);
}

/* The rod from a to b (1 m apart): mass centre r, and the quaternion q turning
 * the body x axis onto b - a by the shortest rotation (b - a never along -x). */
static void rod_between(const double a[3], const double b[3], double r[3], double q[4]) {
  double u[3];
  for (int i = 0; i < 3; i++) u[i] = (b[i] - a[i]) / ROD_LENGTH, r[i] = 0.5 * (a[i] + b[i]);
  double w[4] = {1 + u[0], 0, -u[2], u[1]}, n = sqrt(w[0] * w[0] + w[2] * w[2] + w[3] * w[3]);
  for (int i = 0; i < 4; i++) q[i] = w[i] / n;
}

/* One rod body line at rest with mass centre r and orientation q; more: a comma follows. */
static void put_rod_q(FILE *f, const char *prefix, long k, const double r[3], const double q[4], int more) {
  const double mass = ROD_MASS, len = ROD_LENGTH;
  fprintf(f, "    {\"name\": \"%s%ld\", \"mass\": %.17g, \"inertia\": [%.17g, %.17g, %.17g], "
             "\"position\": [%.17g, %.17g, %.17g], \"rotation\": [%.17g, %.17g, %.17g, %.17g]}%s\n",
          prefix, k, mass, 1e-4 * mass * len * len, mass * len * len / 12.0, mass * len * len / 12.0, r[0], r[1],
          r[2], q[0], q[1], q[2], q[3], more ? "," : "");
}

/* qc = conj(qa) qb: the rotation of frame b relative to frame a. */
static void quat_relative(const double qa[4], const double qb[4], double qc[4]) {
  double w = qa[0], x = -qa[1], y = -qa[2], z = -qa[3];
  qc[0] = w * qb[0] - x * qb[1] - y * qb[2] - z * qb[3];
  qc[1] = w * qb[1] + x * qb[0] + y * qb[3] - z * qb[2];
  qc[2] = w * qb[2] - x * qb[3] + y * qb[0] + z * qb[1];
  qc[3] = w * qb[3] + x * qb[2] - y * qb[1] + z * qb[0];
}

/* One spherical joint line: frames along the bodies' axes (parent frame at
 * pp in the parent's axes, or world for the ground; child frame at cx along
 * the child's x), q0 the child's orientation relative to the parent's. */
static void put_ball(FILE *f, const char *name, long k, const char *parent, const char *child, const double pp[3],
                     double cx, const double q0[4], int more) {
  fprintf(f, "    {\"name\": \"%s%ld\", \"type\": \"spherical\", \"parent\": \"%s\", \"child\": \"%s\", "
             "\"parent_frame\": {\"position\": [%.17g, %.17g, %.17g]}, \"child_frame\": {\"position\": [%.17g, 0, 0]}, "
             "\"q0\": [%.17g, %.17g, %.17g, %.17g], \"u0\": [0, 0, 0]}%s\n",
          name, k, parent, child, pp[0], pp[1], pp[2], cx, q0[0], q0[1], q0[2], q0[3], more ? "," : "");
}

/* Write the rope ladder (layout above). 0, KS_ERR_ARGUMENT for n outside
 * 1..KS_GEN_MAX / 3 (3n bodies), KS_ERR_IO. */
int ks_gen_ropeladder_write(FILE *f, long n) {
  if (!f || n < 1 || n > KS_GEN_MAX / 3) return KS_ERR_ARGUMENT;
  const double half = 0.5 * ROD_LENGTH, identity[4] = {1, 0, 0, 0};
  char title[64], pname[32], cname[32];
  snprintf(title, sizeof title, "rope ladder of %ld rungs", n);
  put_head(f, title);
  static const char *rope[2] = {"left", "right"};
  for (int side = 0; side < 2; side++)
    for (long k = 1; k <= n; k++) {
      double a[3], b[3], r[3], q[4];
      ropeladder_node(k - 1, side ? 1 : -1, a);
      ropeladder_node(k, side ? 1 : -1, b);
      rod_between(a, b, r, q);
      put_rod_q(f, rope[side], k, r, q, 1);
    }
  for (long k = 1; k <= n; k++) {
    double a[3], b[3], r[3], q[4];
    ropeladder_node(k, -1, a);
    ropeladder_node(k, 1, b);
    rod_between(a, b, r, q);
    put_rod_q(f, "rung", k, r, q, k < n);
  }
  fputs("  ],\n  \"joints\": [\n", f);
  static const char *ball[2] = {"lball", "rball"}, *end[2] = {"lend", "rend"};
  const double tip[3] = {half, 0, 0};
  for (int side = 0; side < 2; side++)
    for (long k = 1; k <= n; k++) { /* rope joints: the wall anchor, then tip of rod k-1 to base of rod k */
      double a[3], b[3], r[3], qp[4], qc[4], q0[4];
      ropeladder_node(k - 1, side ? 1 : -1, a);
      ropeladder_node(k, side ? 1 : -1, b);
      rod_between(a, b, r, qc);
      if (k > 1) {
        double a0[3];
        ropeladder_node(k - 2, side ? 1 : -1, a0);
        rod_between(a0, a, r, qp);
      } else {
        memcpy(qp, identity, sizeof qp);
      }
      quat_relative(qp, qc, q0);
      put_ball(f, ball[side], k, k > 1 ? body_name(pname, rope[side], k - 1) : "ground",
               body_name(cname, rope[side], k), k > 1 ? tip : a, -half, q0, 1);
    }
  for (int side = 0; side < 2; side++)
    for (long k = 1; k <= n; k++) { /* rung ends: tip of rope rod k to the rung's -x (left) or +x (right) end */
      double a[3], b[3], l[3], rr[3], r[3], qp[4], qc[4], q0[4];
      ropeladder_node(k - 1, side ? 1 : -1, a);
      ropeladder_node(k, side ? 1 : -1, b);
      rod_between(a, b, r, qp);
      ropeladder_node(k, -1, l);
      ropeladder_node(k, 1, rr);
      rod_between(l, rr, r, qc);
      quat_relative(qp, qc, q0);
      put_ball(f, end[side], k, body_name(pname, rope[side], k), body_name(cname, "rung", k), tip,
               side ? half : -half, q0, side == 0 || k < n);
    }
  return put_tail(f);
}
