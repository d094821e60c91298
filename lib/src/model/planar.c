/* Detection of planar scenes: one normal n for every joint, body and force. */
#include "model/planar.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/kinematics.h"
#include "base/spatial.h"

/* Relative tolerance of the parallel / perpendicular tests: round-off of a
 * scene written with 1e-15-accurate numbers, far below any physical tilt. */
#define PLANAR_TOL 1e-9

/* Write a reason into why (when given); returns 0 (not planar). */
static int reason(char *why, int nwhy, const char *fmt, ...) {
  if (why && nwhy > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, (size_t)nwhy, fmt, ap);
    va_end(ap);
  }
  return 0;
}

/* |a × n| <= tol |a|: a parallel to the unit vector n (zero counts as parallel). */
static int parallel(const double a[3], const double n[3], double tol) {
  double c[3];
  ks_vec3_cross(c, a, n);
  return ks_vec3_norm(c) <= tol * fmax(ks_vec3_norm(a), 1e-300) || ks_vec3_norm(a) == 0;
}

/* |a · n| <= tol * scale: a perpendicular to n. */
static int perpendicular(const double a[3], const double n[3], double scale) {
  return fabs(ks_vec3_dot(a, n)) <= PLANAR_TOL * scale;
}


/* All the planarity conditions for the candidate normal n (unit). */
static int check_normal(const ks_model *m, const double n[3], const double *xpos, const double *xmat,
                        char *why, int nwhy) {
  const ks_scene *sc = m->scene;
  double L = m->length_scale > 0 ? m->length_scale : 1.0;
  double g = ks_vec3_norm(m->gravity);
  if (!perpendicular(m->gravity, n, g)) return reason(why, nwhy, "gravity has a component along the normal");
  for (int j = 0; j < m->njoint; j++) {
    double pP[3], FP[9], pC[3], FC[9], z[3], d[3];
    ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
    ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
    z[0] = FP[2]; z[1] = FP[5]; z[2] = FP[8];
    const char *nm = sc->joints[j].name;
    switch (m->joint_type[j]) {
      case KS_JOINT_REVOLUTE:
        if (!parallel(z, n, PLANAR_TOL)) return reason(why, nwhy, "joint '%s': revolute axis not along the normal", nm);
        break;
      case KS_JOINT_PLANAR:
        if (!parallel(z, n, PLANAR_TOL)) return reason(why, nwhy, "joint '%s': planar joint normal not along the normal", nm);
        break;
      case KS_JOINT_PRISMATIC:
        if (!perpendicular(z, n, 1.0)) return reason(why, nwhy, "joint '%s': prismatic axis not in the plane", nm);
        break;
      case KS_JOINT_FIXED:
      case KS_JOINT_FREE:
        break;
      case KS_JOINT_DISTANCE:
        ks_vec3_sub(d, pC, pP);
        if (!perpendicular(d, n, L))
          return reason(why, nwhy, "joint '%s': distance link not in a plane normal to the others", nm);
        break;
      default:
        return reason(why, nwhy, "joint '%s' is %s", nm, ks_joint_type_name(m->joint_type[j]));
    }
  }
  for (int b = 0; b < m->nbody; b++) {
    const char *nm = sc->bodies[b].name;
    const double *v = m->v0 + m->body_vadr[b];
    if (!perpendicular(v, n, fmax(ks_vec3_norm(v), 1e-300)) && ks_vec3_norm(v) > 0)
      return reason(why, nwhy, "body '%s': initial velocity out of the plane", nm);
    if (m->body_particle[b]) continue;
    const double *R = xmat + 9 * b, *I = m->body_inertia + 9 * b;
    double w[3], nb[3], In[3];
    ks_mat3_mulvec(w, R, v + 3);
    if (!parallel(w, n, PLANAR_TOL)) return reason(why, nwhy, "body '%s': initial angular velocity not about the normal", nm);
    /* n must be a principal axis: I n ∥ n (body axes), else ω about n has an
     * out-of-plane gyroscopic moment */
    ks_mat3_tmulvec(nb, R, n);
    ks_mat3_mulvec(In, I, nb);
    double tr = fabs(I[0]) + fabs(I[4]) + fabs(I[8]);
    double c[3];
    ks_vec3_cross(c, In, nb);
    if (ks_vec3_norm(c) > PLANAR_TOL * tr)
      return reason(why, nwhy, "body '%s': the normal is not a principal axis of inertia", nm);
  }
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] == KS_FORCE_JOINT_TORQUE) {
      int t = m->joint_type[m->force_joint[k]];
      if (t != KS_JOINT_REVOLUTE && t != KS_JOINT_PRISMATIC && t != KS_JOINT_PLANAR)
        return reason(why, nwhy, "force %d: joint torque on a %s joint", k, ks_joint_type_name(t));
      continue;
    }
    double x1[3], x2[3], d[3];
    ks_body_point(xpos, xmat, m->force_body[2 * k], m->force_point + 6 * k, x1);
    ks_body_point(xpos, xmat, m->force_body[2 * k + 1], m->force_point + 6 * k + 3, x2);
    ks_vec3_sub(d, x2, x1);
    if (!perpendicular(d, n, L)) return reason(why, nwhy, "force %d: spring ends at different heights along the normal", k);
  }
  return 1;
}

/* In-plane axes for the unit normal n: e1 the world axis least along n made
 * perpendicular (x for n = z), e2 = n × e1. */
static void plane_axes(ks_plane *pl, const double n[3]) {
  memcpy(pl->n, n, 3 * sizeof(double));
  int k = 0;
  for (int i = 1; i < 3; i++)
    if (fabs(n[i]) < fabs(n[k])) k = i;
  double a[3] = {0, 0, 0};
  a[k] = 1;
  ks_vec3_addscl(a, n, -ks_vec3_dot(a, n));
  ks_vec3_scale(pl->e1, a, 1 / ks_vec3_norm(a));
  ks_vec3_cross(pl->e2, pl->n, pl->e1);
}

/* The compile's record of ks_planar_detect. */
int ks_model_planar(const ks_model *m, char *why, int nwhy) {
  if (why && nwhy > 0) snprintf(why, (size_t)nwhy, "%s", m->planar ? "" : m->planar_why);
  return m->planar;
}

/* Whether model m is planar, the plane, or why not. */
int ks_planar_detect(const ks_model *m, ks_plane *pl, char *why, int nwhy) {
  if (why && nwhy > 0) why[0] = 0;
  if (m->nbody == 0) return reason(why, nwhy, "no bodies");
  double *xpos = NULL, *xmat = NULL;
  size_t nb = (size_t)m->nbody + 1;
  xpos = malloc(sizeof(double) * 3 * nb);
  xmat = malloc(sizeof(double) * 9 * nb);
  if (!xpos || !xmat) {
    free(xpos); free(xmat);
    return reason(why, nwhy, "out of memory");
  }
  ks_body_poses(m, m->q0, xpos, xmat);
  /* candidates: the first revolute or planar axis; without one, the world
   * axes z, x, y */
  double cand[4][3] = {{0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
  int ncand = 0;
  for (int j = 0; j < m->njoint && !ncand; j++) {
    int t = m->joint_type[j];
    if (t != KS_JOINT_REVOLUTE && t != KS_JOINT_PLANAR) continue;
    double pP[3], FP[9];
    ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
    cand[0][0] = FP[2]; cand[0][1] = FP[5]; cand[0][2] = FP[8];
    double s = ks_vec3_norm(cand[0]);
    for (int i = 0; i < 3; i++) cand[0][i] /= s;
    ncand = 1;
  }
  int first = ncand ? 0 : 1, last = ncand ? 1 : 4, ok = 0;
  char first_why[256] = "";
  for (int c = first; c < last && !ok; c++) {
    ok = check_normal(m, cand[c], xpos, xmat, why, nwhy);
    if (ok && pl) plane_axes(pl, cand[c]);
    if (!ok && c == first && why) snprintf(first_why, sizeof first_why, "%s", why);
  }
  if (!ok && why && nwhy > 0) snprintf(why, (size_t)nwhy, "%s", first_why);
  if (ok && why && nwhy > 0) why[0] = 0;
  free(xpos);
  free(xmat);
  return ok;
}
