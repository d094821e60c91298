/* Numeric sanity of a scene (the thresholds and why: scene_check.h). Two
 * passes in file order (gravity, bodies, joints, forces): first every number
 * against its own range, then coordinates, what the rates reach, and the
 * forces, moments / L and accelerations the equations form from the numbers.
 * A product is formed directly (inf when it overflows, never NaN: its factors
 * are finite, masses and L positive); its value in a message from log10 sums.
 * Paths and labels are only formatted for a message (the check runs twice on
 * every scene, on chains of 10^6 rods too). */
#include "scene/scene_check.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "base/spatial.h"
#include "base/text.h"

#define PATH_LEN KS_PATH_LEN /* also a label's or a product's description */

/* State of one check. */
typedef struct {
  const ks_scene *s;
  const char *src;       /* file name for messages */
  ks_scene_warn_fn warn; /* NULL: no warnings */
  void *ctx;
  ks_error *err;
  double L;              /* length scale, m */
  double g;              /* |gravity| */
  char *fail_path;       /* (KS_PATH_LEN) the failing number's JSON path, NULL: not wanted */
} check_ctx;

/* Where a number is: the object, its field, the element. */
enum { OBJ_TOP, OBJ_BODY, OBJ_JOINT, OBJ_FORCE };
typedef struct {
  int obj;         /* OBJ_* */
  int index;       /* body, joint or force index */
  const char *key; /* field below the object ("mass", "parent_frame.position"); OBJ_TOP: the top-level key */
  int elem;        /* array element, -1: none */
} loc;

/* Coordinate and rate kinds. */
enum { KIND_ANGLE, KIND_LENGTH, KIND_QUAT }; /* q: rad, m, quaternion component */
enum { RATE_ANGLE, RATE_LENGTH, RATE_OMEGA }; /* u: of an angle, of a length, or ω (no angle of its own) */

/* A location. */
static loc at(int obj, int index, const char *key, int elem) {
  loc w = {obj, index, key, elem};
  return w;
}

/* log10 |x|; -inf for 0. */
static double lg(double x) { return log10(fabs(x)); }

/* A value given by its log10, as "1.23e+456" (never overflows). */
static const char *fmt_lg(char buf[32], double l) {
  if (!(l < 1e6)) {
    snprintf(buf, 32, "beyond the double range");
    return buf;
  }
  double e = floor(l), mant = pow(10, l - e);
  if (mant >= 9.995) mant /= 10, e += 1;
  snprintf(buf, 32, "%.3ge%+.0f", mant, e);
  return buf;
}

/* printf into a PATH_LEN buffer; a text cut short ends in "...". */
static const char *put(char out[PATH_LEN], const char *fmt, ...) KS_PRINTF(2, 3);
static const char *put(char out[PATH_LEN], const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(out, PATH_LEN, fmt, ap);
  va_end(ap);
  if (n >= PATH_LEN) memcpy(out + PATH_LEN - 4, "...", 4);
  return out;
}

/* "body 'NAME'" or "the ground". */
static const char *body_label(const ks_scene *s, int b, char buf[PATH_LEN]) {
  if (b < 0) return "the ground";
  return put(buf, "body '%s'", s->bodies[b].name);
}

/* The JSON path of w ("bodies[3].mass", "joints[1].q0[2]", "gravity[1]"). */
static const char *loc_path(char out[PATH_LEN], const loc *w) {
  static const char *const objs[4] = {"", "bodies", "joints", "forces"};
  char elem[24] = "";
  if (w->elem >= 0) snprintf(elem, sizeof elem, "[%d]", w->elem);
  if (w->obj == OBJ_TOP) return put(out, "%s%s", w->key, elem);
  return put(out, "%s[%d].%s%s", objs[w->obj], w->index, w->key, elem);
}

/* What w's object is, for messages: "gravity", "body 'a'", "joint 'p' (revolute)",
 * "joint_torque on joint 'p'", "spring between body 'a' and the ground". */
static const char *loc_label(const check_ctx *c, const loc *w, char out[PATH_LEN]) {
  const ks_scene *s = c->s;
  char a[PATH_LEN], b[PATH_LEN];
  switch (w->obj) {
    case OBJ_BODY: return body_label(s, w->index, out);
    case OBJ_JOINT:
      return put(out, "joint '%s' (%s)", s->joints[w->index].name, ks_joint_type_name(s->joints[w->index].type));
    case OBJ_FORCE: {
      const ks_scene_force *f = &s->forces[w->index];
      if (f->type == KS_FORCE_JOINT_TORQUE) return put(out, "joint_torque on joint '%s'", s->joints[f->joint].name);
      return put(out, "spring between %s and %s", body_label(s, f->body1, a), body_label(s, f->body2, b));
    }
    default: return put(out, "%s", w->key);
  }
}

/* Record the scene error "SOURCE: PATH: LABEL: text"; returns KS_ERR_SCENE. */
static int fail(check_ctx *c, const loc *w, const char *fmt, ...) KS_PRINTF(3, 4);
static int fail(check_ctx *c, const loc *w, const char *fmt, ...) {
  char msg[KS_ERROR_TEXT], path[PATH_LEN], label[PATH_LEN];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  loc_path(path, w);
  if (c->fail_path) memcpy(c->fail_path, path, PATH_LEN);
  return ks_error_set(c->err, KS_ERR_SCENE, "%s: %s: %s: %s", c->src, path, loc_label(c, w, label), msg);
}

/* Pass the warning "LABEL: text" at w's path on (nothing without a callback); 0 or its error. */
static int warn(check_ctx *c, const loc *w, const char *fmt, ...) KS_PRINTF(3, 4);
static int warn(check_ctx *c, const loc *w, const char *fmt, ...) {
  if (!c->warn) return KS_OK;
  char msg[KS_ERROR_TEXT], line[KS_ERROR_TEXT + PATH_LEN], path[PATH_LEN], label[PATH_LEN];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  snprintf(line, sizeof line, "%s: %s", loc_label(c, w, label), msg);
  return c->warn(c->ctx, loc_path(path, w), line);
}

/* What coordinate i of a joint of type t is (its unit in the joint type table). */
static int coord_kind(ks_joint_type t, int i) {
  const char *unit = ks_joint_coord_unit(t, 0, i);
  if (unit && !strcmp(unit, "m")) return KIND_LENGTH;
  return unit && !strcmp(unit, "quaternion") ? KIND_QUAT : KIND_ANGLE;
}

/* What rate i of a joint of type t is: the rate of coordinate i (RATE_ANGLE,
 * RATE_LENGTH, which carry that coordinate along), or RATE_OMEGA where the
 * coordinates are a quaternion's (spherical, the free joint's rotation). */
static int rate_kind(ks_joint_type t, int i) {
  int kind = coord_kind(t, i);
  return kind == KIND_QUAT ? RATE_OMEGA : kind == KIND_LENGTH ? RATE_LENGTH : RATE_ANGLE;
}

/* ---------------------------------------------------------------------------
 * Pass 1: each number on its own.
 * ------------------------------------------------------------------------- */

/* x finite and |x| <= KS_SANE_MAX; what names the field in the message. */
static int check_raw(check_ctx *c, loc w, const char *what, double x) {
  if (fabs(x) <= KS_SANE_MAX) return KS_OK;
  if (!isfinite(x)) return fail(c, &w, "%s is not a finite number", what);
  return fail(c, &w, "%s %.6g exceeds %g, the largest magnitude a scene may hold (the integrator's norms square it)",
              what, x, KS_SANE_MAX);
}

/* check_raw on x[0..n-1], elements of w's field. */
static int check_raw_n(check_ctx *c, loc w, const char *what, const double *x, int n) {
  for (w.elem = 0; w.elem < n; w.elem++) {
    int rc = check_raw(c, w, what, x[w.elem]);
    if (rc) return rc;
  }
  return KS_OK;
}

/* x[0..n-1] finite (coordinates, rates and states: their ranges are pass 2's). */
static int check_finite_n(check_ctx *c, loc w, const char *what, const double *x, int n, int elems) {
  for (int i = 0; i < n; i++)
    if (!isfinite(x[i])) {
      w.elem = elems ? i : -1;
      return fail(c, &w, "%s is not a finite number", what);
    }
  return KS_OK;
}

/* A rigid body's inertia: its inverse, which the engines form through the
 * determinant, must stay within KS_SANE_MAX. */
static int check_inverse_inertia(check_ctx *c, loc w, const double in[6]) {
  const double A[9] = {in[0], in[3], in[4], in[3], in[1], in[5], in[4], in[5], in[2]};
  const double cof[9] = {A[4] * A[8] - A[5] * A[7], A[5] * A[6] - A[3] * A[8], A[3] * A[7] - A[4] * A[6],
                         A[2] * A[7] - A[1] * A[8], A[0] * A[8] - A[2] * A[6], A[1] * A[6] - A[0] * A[7],
                         A[1] * A[5] - A[2] * A[4], A[2] * A[3] - A[0] * A[5], A[0] * A[4] - A[1] * A[3]};
  double det = A[0] * cof[0] + A[1] * cof[1] + A[2] * cof[2], big = 0;
  for (int k = 0; k < 9; k++) big = fmax(big, fabs(cof[k]));
  if (det >= DBL_MIN && big / det <= KS_SANE_MAX) return KS_OK;
  char b[32];
  return fail(c, &w,
              "inertia too small for double precision: its determinant is %.3g and its inverse, which the equations "
              "form, reaches %s, beyond %g",
              det, det > 0 ? fmt_lg(b, lg(big) - lg(det)) : "infinity", KS_SANE_MAX);
}

/* Every number of body b on its own. */
static int raw_body(check_ctx *c, int b) {
  const ks_scene_body *sb = &c->s->bodies[b];
  int rc;
  if ((rc = check_raw(c, at(OBJ_BODY, b, "mass", -1), "mass", sb->mass))) return rc;
  if (!(sb->mass >= KS_SANE_MIN_MASS)) {
    loc w = at(OBJ_BODY, b, "mass", -1);
    return fail(c, &w, "mass %.6g is below %g: its inverse, which the equations form, would exceed %g", sb->mass,
                KS_SANE_MIN_MASS, KS_SANE_MAX);
  }
  if ((rc = check_raw_n(c, at(OBJ_BODY, b, "inertia", -1), "inertia", sb->inertia, 6))) return rc;
  if (!sb->is_particle && (rc = check_inverse_inertia(c, at(OBJ_BODY, b, "inertia", -1), sb->inertia))) return rc;
  static const char *const keys[4] = {"position", "rotation", "velocity", "angular_velocity"};
  const double *vals[4] = {sb->position, sb->rotation, sb->velocity, sb->angular_velocity};
  for (int k = 0; k < 4; k++)
    if ((rc = check_finite_n(c, at(OBJ_BODY, b, keys[k], -1), keys[k], vals[k], k == 1 ? 4 : 3, 1))) return rc;
  return KS_OK;
}

/* Every number of joint j on its own. */
static int raw_joint(check_ctx *c, int j) {
  const ks_scene_joint *sj = &c->s->joints[j];
  int rc;
  if ((rc = check_raw_n(c, at(OBJ_JOINT, j, "parent_frame.position", -1), "frame position", sj->parent_pos, 3)) ||
      (rc = check_raw_n(c, at(OBJ_JOINT, j, "parent_frame.rotation", -1), "frame rotation", sj->parent_rot, 4)) ||
      (rc = check_raw_n(c, at(OBJ_JOINT, j, "child_frame.position", -1), "frame position", sj->child_pos, 3)) ||
      (rc = check_raw_n(c, at(OBJ_JOINT, j, "child_frame.rotation", -1), "frame rotation", sj->child_rot, 4)) ||
      (rc = check_finite_n(c, at(OBJ_JOINT, j, "q0", -1), "q0", sj->q0, sj->nq, sj->nq > 1)) ||
      (rc = check_finite_n(c, at(OBJ_JOINT, j, "u0", -1), "u0", sj->u0, sj->nu, sj->nu > 1)))
    return rc;
  if (sj->has_length && (rc = check_raw(c, at(OBJ_JOINT, j, "length", -1), "length", sj->length))) return rc;
  return KS_OK;
}

/* Every number of force k on its own. */
static int raw_force(check_ctx *c, int k) {
  const ks_scene_force *f = &c->s->forces[k];
  int rc;
  if (f->type == KS_FORCE_JOINT_TORQUE) return check_raw(c, at(OBJ_FORCE, k, "value", -1), "value", f->value);
  if ((rc = check_raw_n(c, at(OBJ_FORCE, k, "point1", -1), "point1", f->point1, 3)) ||
      (rc = check_raw_n(c, at(OBJ_FORCE, k, "point2", -1), "point2", f->point2, 3)) ||
      (rc = check_raw(c, at(OBJ_FORCE, k, "stiffness", -1), "stiffness", f->stiffness)) ||
      (rc = check_raw(c, at(OBJ_FORCE, k, "damping", -1), "damping", f->damping)))
    return rc;
  if (f->has_rest_length && (rc = check_raw(c, at(OBJ_FORCE, k, "rest_length", -1), "rest_length", f->rest_length)))
    return rc;
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * Pass 2: coordinates, what the rates reach, products.
 * ------------------------------------------------------------------------- */

/* 1 when a product v (inf if it overflowed) is beyond KS_SANE_MAX. */
static int too_big(double v) { return !(fabs(v) <= KS_SANE_MAX); }

/* The error for a product beyond KS_SANE_MAX: what says which product and of
 * what, l is its log10, unit its unit. */
static int fail_product(check_ctx *c, loc w, const char *what, double l, const char *unit) {
  char b[32];
  return fail(c, &w, "%s is %s %s, beyond %g (the integrator's norms square forces, moments / L and accelerations)",
              what, fmt_lg(b, l), unit, KS_SANE_MAX);
}

/* A coordinate or position x of kind KIND_ANGLE or KIND_LENGTH: an error
 * beyond KS_COORD_MAX (rad, or L) or, for lengths, KS_SANE_MAX; a warning
 * beyond KS_COORD_WARN. what names it ("angle", "position"). */
static int check_coordinate(check_ctx *c, loc w, const char *what, int kind, double x) {
  double ax = fabs(x), ro = ax * DBL_EPSILON;
  if (kind == KIND_ANGLE) {
    if (ax <= KS_COORD_WARN) return KS_OK;
    if (ax > KS_COORD_MAX)
      return fail(c, &w, "%s %.6g rad is meaningless: beyond %g rad an angle's round-off (here %.2g rad) exceeds %.2g rad",
                  what, x, KS_COORD_MAX, ro, KS_COORD_MAX * DBL_EPSILON);
    return warn(c, &w, "%s %.6g rad: its round-off, %.2g rad, exceeds the default atol 1e-08", what, x, ro);
  }
  if (ax <= fmin(KS_COORD_WARN * c->L, KS_SANE_MAX)) return KS_OK;
  int rc = check_raw(c, w, what, x);
  if (rc) return rc;
  if (ax > KS_COORD_MAX * c->L)
    return fail(c, &w,
                "%s %.6g m is meaningless at the mechanism's length scale L = %.6g m: beyond %g L = %.6g m its "
                "round-off (here %.2g m) exceeds %.2g L",
                what, x, c->L, KS_COORD_MAX, KS_COORD_MAX * c->L, ro, KS_COORD_MAX * DBL_EPSILON);
  return warn(c, &w, "%s %.6g m: its round-off, %.2g m, exceeds 1e-08 of the length scale L = %.6g m", what, x, ro,
              c->L);
}

/* Where rate u of a coordinate of kind KIND_ANGLE or KIND_LENGTH, now at x,
 * carries it within the scene's t_end: an error beyond KS_COORD_MAX (rad, or
 * L), a warning beyond KS_COORD_WARN. what names the coordinate. */
static int check_reach(check_ctx *c, loc w, const char *what, int kind, double x, double u) {
  int angle = kind == KIND_ANGLE;
  double unit = angle ? 1.0 : c->L, t = c->s->t_end, travel = fabs(u) * t;
  if (fabs(x) + travel <= KS_COORD_WARN * unit) return KS_OK;
  const char *un = angle ? "rad" : "m";
  char b[32];
  if (!(travel <= KS_COORD_MAX * unit))
    return fail(c, &w,
                "rate %.6g %s/s carries the %s %s %s within the scene's t_end %.6g s, beyond %g %s, where it is "
                "meaningless (round-off above %.2g %s)",
                u, un, what, fmt_lg(b, lg(u) + lg(t)), un, t, KS_COORD_MAX * unit, un, KS_COORD_MAX * DBL_EPSILON * unit,
                un);
  if (fabs(x) > KS_COORD_WARN * unit) return KS_OK; /* the coordinate's own warning says it */
  return warn(c, &w, "rate %.6g %s/s carries the %s to %.3g %s within the scene's t_end %.6g s, where its round-off exceeds %s",
              u, un, what, fabs(x) + travel, un, t, angle ? "the default atol 1e-08" : "1e-08 of the length scale");
}

/* A rate u within KS_SANE_MAX and its products: for an angular rate ω the
 * centripetal acceleration ω² L, the force m ω² L and the gyroscopic moment
 * I ω² (and over L); for a translation rate v, v² / L and m v² / L. m, I: the
 * largest mass and inertia trace that move with it (I = 0: none). */
static int check_rate_products(check_ctx *c, loc w, int angular, double u, double m, double I) {
  int rc = check_raw(c, w, "rate", u);
  if (rc) return rc;
  const char *un = angular ? "rad/s" : "m/s";
  double a = angular ? u * u * c->L : u * u / c->L, la = angular ? 2 * lg(u) + lg(c->L) : 2 * lg(u) - lg(c->L);
  char what[PATH_LEN];
  if (too_big(a)) {
    put(what, "the centripetal acceleration %s of its rate %.6g %s", angular ? "u^2 L" : "u^2 / L", u, un);
    return fail_product(c, w, what, la, "m/s^2");
  }
  if (too_big(m * a)) {
    put(what, "the centripetal force %s of its rate %.6g %s (m = %.6g kg)", angular ? "m u^2 L" : "m u^2 / L", u, un, m);
    return fail_product(c, w, what, la + lg(m), "N");
  }
  double M = I * u * u;
  if (angular && (too_big(M) || too_big(M / c->L))) {
    put(what, "the gyroscopic moment I u^2 (or over L) of its rate %.6g rad/s (I = %.6g kg m^2)", u, I);
    return fail_product(c, w, what, lg(I) + 2 * lg(u) + fmax(0, -lg(c->L)), "N m");
  }
  return KS_OK;
}

/* Inertia trace of body b (0 for particles and the ground). */
static double inertia_trace(const ks_scene *s, int b) {
  if (b < 0 || s->bodies[b].is_particle) return 0;
  const double *in = s->bodies[b].inertia;
  return fabs(in[0]) + fabs(in[1]) + fabs(in[2]);
}

/* Body b: weight and gravity moment, position, what its velocities reach and their products. */
static int products_body(check_ctx *c, int b) {
  const ks_scene_body *sb = &c->s->bodies[b];
  char what[PATH_LEN];
  int rc;
  double weight = sb->mass * c->g;
  if (too_big(weight) || too_big(weight * c->L)) {
    int moment = !too_big(weight);
    if (moment) put(what, "its gravity moment m |g| L (%.6g kg x %.6g m/s^2 x L = %.6g m)", sb->mass, c->g, c->L);
    else put(what, "its weight m |g| (%.6g kg x %.6g m/s^2)", sb->mass, c->g);
    return fail_product(c, at(OBJ_BODY, b, "mass", -1), what, lg(sb->mass) + lg(c->g) + (moment ? lg(c->L) : 0),
                        moment ? "N m" : "N");
  }
  for (int k = 0; k < 3; k++) {
    if ((rc = check_coordinate(c, at(OBJ_BODY, b, "position", k), "position", KIND_LENGTH, sb->position[k])) ||
        (rc = check_reach(c, at(OBJ_BODY, b, "velocity", k), "position", KIND_LENGTH, sb->position[k], sb->velocity[k])) ||
        (rc = check_rate_products(c, at(OBJ_BODY, b, "velocity", k), 0, sb->velocity[k], sb->mass, 0)))
      return rc;
  }
  if (sb->is_particle) return KS_OK;
  double I = inertia_trace(c->s, b);
  for (int k = 0; k < 3; k++)
    if ((rc = check_rate_products(c, at(OBJ_BODY, b, "angular_velocity", k), 1, sb->angular_velocity[k], sb->mass, I)))
      return rc;
  return KS_OK;
}

/* Masses on the two sides of a joint or spring (the ground excluded): the
 * lighter in *lo, the heavier in *hi. */
static void side_masses(const ks_scene *s, int b1, int b2, double *lo, double *hi) {
  double m1 = b1 >= 0 ? s->bodies[b1].mass : -1, m2 = b2 >= 0 ? s->bodies[b2].mass : -1;
  if (m1 < 0) m1 = m2;
  if (m2 < 0) m2 = m1;
  *lo = fmin(m1, m2);
  *hi = fmax(m1, m2);
}

/* Joint j: ground-side frame origins as positions, q0 against its type, what u0 reaches, u0's products. */
static int products_joint(check_ctx *c, int j) {
  const ks_scene *s = c->s;
  const ks_scene_joint *sj = &s->joints[j];
  int rc;
  for (int side = 0; side < 2; side++) {
    if ((side ? sj->child : sj->parent) >= 0) continue;
    for (int k = 0; k < 3; k++)
      if ((rc = check_coordinate(c, at(OBJ_JOINT, j, side ? "child_frame.position" : "parent_frame.position", k),
                                 "ground frame position", KIND_LENGTH, (side ? sj->child_pos : sj->parent_pos)[k])))
        return rc;
  }
  for (int i = 0; i < sj->nq; i++) {
    int kind = coord_kind(sj->type, i);
    if (kind != KIND_QUAT &&
        (rc = check_coordinate(c, at(OBJ_JOINT, j, "q0", sj->nq > 1 ? i : -1), kind == KIND_ANGLE ? "angle" : "translation",
                               kind, sj->q0[i])))
      return rc;
  }
  if (sj->nu == 0) return KS_OK;
  double mlo, mhi, I = fmax(inertia_trace(s, sj->parent), inertia_trace(s, sj->child));
  side_masses(s, sj->parent, sj->child, &mlo, &mhi);
  for (int i = 0; i < sj->nu; i++) {
    int kind = rate_kind(sj->type, i);
    loc w = at(OBJ_JOINT, j, "u0", sj->nu > 1 ? i : -1);
    if (kind != RATE_OMEGA &&
        (rc = check_reach(c, w, kind == RATE_ANGLE ? "angle" : "translation", kind == RATE_ANGLE ? KIND_ANGLE : KIND_LENGTH,
                          sj->q0[i], sj->u0[i])))
      return rc;
    if ((rc = check_rate_products(c, w, kind != RATE_LENGTH, sj->u0[i], mhi, I))) return rc;
  }
  return KS_OK;
}

/* Force k: a torque as a force (over L) and as an acceleration of the lighter
 * body; a spring's force k l and acceleration k l / m, l the larger of its
 * rest length and L; ground-side attachment points as positions. */
static int products_force(check_ctx *c, int k) {
  const ks_scene *s = c->s;
  const ks_scene_force *f = &s->forces[k];
  char what[PATH_LEN];
  double mlo, mhi;
  int rc;
  if (f->type == KS_FORCE_JOINT_TORQUE) {
    const ks_scene_joint *sj = &s->joints[f->joint];
    side_masses(s, sj->parent, sj->child, &mlo, &mhi);
    loc w = at(OBJ_FORCE, k, "value", -1);
    if (coord_kind(sj->type, 0) == KIND_LENGTH) {
      if (!too_big(f->value / mlo)) return KS_OK;
      put(what, "the acceleration F / m of its force %.6g N (m = %.6g kg)", f->value, mlo);
      return fail_product(c, w, what, lg(f->value) - lg(mlo), "m/s^2");
    }
    if (too_big(f->value / c->L)) {
      put(what, "its torque %.6g N m over the length scale L = %.6g m", f->value, c->L);
      return fail_product(c, w, what, lg(f->value) - lg(c->L), "N");
    }
    if (!too_big(f->value / mlo / c->L)) return KS_OK;
    put(what, "the acceleration T / (m L) of its torque %.6g N m (m = %.6g kg, L = %.6g m)", f->value, mlo, c->L);
    return fail_product(c, w, what, lg(f->value) - lg(mlo) - lg(c->L), "m/s^2");
  }
  for (int side = 0; side < 2; side++) {
    if ((side ? f->body2 : f->body1) >= 0) continue;
    for (int i = 0; i < 3; i++)
      if ((rc = check_coordinate(c, at(OBJ_FORCE, k, side ? "point2" : "point1", i), "ground point", KIND_LENGTH,
                                 (side ? f->point2 : f->point1)[i])))
        return rc;
  }
  side_masses(s, f->body1, f->body2, &mlo, &mhi);
  double l = fmax(f->has_rest_length ? f->rest_length : 0, c->L), force = f->stiffness * l;
  loc w = at(OBJ_FORCE, k, "stiffness", -1);
  if (too_big(force)) {
    put(what, "its force k l (stiffness %.6g N/m x l = %.6g m, the larger of rest_length and L)", f->stiffness, l);
    return fail_product(c, w, what, lg(f->stiffness) + lg(l), "N");
  }
  if (too_big(force / mlo)) {
    put(what, "its acceleration k l / m (stiffness %.6g N/m x l = %.6g m / m = %.6g kg)", f->stiffness, l, mlo);
    return fail_product(c, w, what, lg(f->stiffness) + lg(l) - lg(mlo), "m/s^2");
  }
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * Entry points.
 * ------------------------------------------------------------------------- */

/* RMS of the nonzero joint-frame offsets on bodies, else 1. */
double ks_scene_length_scale(const ks_scene *s) {
  double sum = 0;
  int n = 0;
  for (int j = 0; j < s->njoint; j++) {
    const ks_scene_joint *sj = &s->joints[j];
    if (sj->parent >= 0) {
      double l = ks_vec3_norm(sj->parent_pos);
      if (l > 0) { sum += l * l; n++; }
    }
    if (sj->child >= 0) {
      double l = ks_vec3_norm(sj->child_pos);
      if (l > 0) { sum += l * l; n++; }
    }
  }
  return n ? sqrt(sum / n) : 1.0;
}

/* Check every number of s (scene_check.h). */
int ks_scene_check_numbers(const ks_scene *s, ks_scene_warn_fn warn_fn, void *ctx, ks_error *err) {
  return ks_scene_check_numbers_at(s, warn_fn, ctx, err, NULL);
}

/* The same, the failing number's path into fail_path (scene_check.h). */
int ks_scene_check_numbers_at(const ks_scene *s, ks_scene_warn_fn warn_fn, void *ctx, ks_error *err,
                              char *fail_path) {
  check_ctx c = {s, s->source ? s->source : "<scene>", warn_fn, ctx, err, 1, 0, fail_path};
  int rc = check_raw_n(&c, at(OBJ_TOP, 0, "gravity", -1), "component", s->gravity, 3);
  for (int b = 0; b < s->nbody && !rc; b++) rc = raw_body(&c, b);
  for (int j = 0; j < s->njoint && !rc; j++) rc = raw_joint(&c, j);
  for (int k = 0; k < s->nforce && !rc; k++) rc = raw_force(&c, k);
  if (rc) return rc;
  c.L = ks_scene_length_scale(s);
  c.g = ks_vec3_norm(s->gravity);
  for (int b = 0; b < s->nbody && !rc; b++) rc = products_body(&c, b);
  for (int j = 0; j < s->njoint && !rc; j++) rc = products_joint(&c, j);
  for (int k = 0; k < s->nforce && !rc; k++) rc = products_force(&c, k);
  return rc;
}
