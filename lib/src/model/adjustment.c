/* The assembly's adjustment report: which joint coordinate and which joint
 * rate moved most from the scene's q0 / u0, by how much, in which unit
 * (quaternions as one rotation angle), and the warning the CLI and the
 * Python module print. */
#include "model/adjustment.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/spatial.h"
#include "model/kinematics.h"

/* Changes at or below this (lengths: this many length scales) are round-off. */
#define ADJUSTMENT_TOL 1e-10

/* Angle (rad, in [0, pi]) of the rotation between unit quaternions a and b. */
static double quat_angle(const double a[4], const double b[4]) {
  double ac[4], r[4];
  ks_quat_conj(ac, a);
  ks_quat_mul(r, ac, b);
  return 2 * atan2(sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]), fabs(r[0]));
}

/* Keep (joint j, coordinate i, ncoord, unit) in *a when its change d beats a's
 * by the comparison measure d / scale. */
static void consider(ks_adjustment *a, double *best, double d, double scale, int j, int i, int ncoord,
                     const char *unit) {
  if (d / scale <= *best) return;
  *best = d / scale;
  a->amount = d;
  a->joint = j;
  a->coord = i;
  a->ncoord = ncoord;
  a->unit = unit;
}

/* An empty adjustment. */
static void adjustment_clear(ks_adjustment *a) {
  a->amount = 0;
  a->joint = -1;
  a->coord = 0;
  a->ncoord = 1;
  a->unit = "";
}

/* Largest changes against the scene's q0/u0 (adjustment.h). Without loop
 * closures (every joint in the spanning tree; distance joints never are)
 * tree_kinematics satisfies every joint's rows by construction, and what
 * differs is the round-off of the round trip through maximal coordinates
 * (1.2e-10 at q0 or u0 = 1e6 on a double pendulum), not an adjustment:
 * nothing is reported. */
void ks_adjustment_measure(ks_model *m) {
  const ks_scene *s = m->scene;
  m->max_adjustment = 0;
  m->adjust_joint = -1;
  adjustment_clear(&m->assembly_q);
  adjustment_clear(&m->assembly_u);
  int closures = 0;
  for (int j = 0; j < m->njoint; j++) closures += !m->joint_in_tree[j];
  if (!closures) return;
  double L = m->length_scale > 0 ? m->length_scale : 1.0;
  double bestq = ADJUSTMENT_TOL, bestu = ADJUSTMENT_TOL;
  for (int j = 0; j < m->njoint; j++) {
    const ks_scene_joint *sj = &s->joints[j];
    if (sj->nq == 0) continue;
    double qj[7], uj[6];
    ks_joint_state(m, j, m->q0, m->v0, sj->q0, qj, uj);
    for (int i = 0; i < sj->nq; i++) {
      double d = fabs(qj[i] - sj->q0[i]);
      if (d > m->max_adjustment) m->max_adjustment = d, m->adjust_joint = j;
    }
    for (int i = 0; i < sj->nu; i++) {
      double d = fabs(uj[i] - sj->u0[i]);
      if (d > m->max_adjustment) m->max_adjustment = d, m->adjust_joint = j;
    }
    for (int i = 0; i < sj->nq; i++) {
      const char *unit = ks_joint_coord_unit(sj->type, 0, i);
      if (!strcmp(unit, "quaternion")) {
        consider(&m->assembly_q, &bestq, quat_angle(sj->q0 + i, qj + i), 1.0, j, i, 4, "rad");
        i += 3;
      } else {
        int len = !strcmp(unit, "m");
        consider(&m->assembly_q, &bestq, fabs(qj[i] - sj->q0[i]), len ? L : 1.0, j, i, 1, unit);
      }
    }
    for (int i = 0; i < sj->nu; i++) {
      const char *unit = ks_joint_coord_unit(sj->type, 1, i);
      consider(&m->assembly_u, &bestu, fabs(uj[i] - sj->u0[i]), strcmp(unit, "m/s") ? 1.0 : L, j, i, 1, unit);
    }
  }
}

/* Name of a's coordinate as the output columns write it (model.h). */
const char *ks_adjustment_coord_name(const ks_model *m, const ks_adjustment *a, int rate, char *buf, int n) {
  if (n <= 0) return buf;
  buf[0] = '\0';
  if (!a || a->joint < 0 || a->joint >= m->njoint) return buf;
  const ks_scene_joint *sj = &m->scene->joints[a->joint];
  char c = rate ? 'u' : 'q';
  if ((rate ? sj->nu : sj->nq) == 1)
    snprintf(buf, (size_t)n, "%s.%c", sj->name, c);
  else if (a->ncoord > 1)
    snprintf(buf, (size_t)n, "%s.%c%d..%c%d", sj->name, c, a->coord + 1, c, a->coord + a->ncoord);
  else
    snprintf(buf, (size_t)n, "%s.%c%d", sj->name, c, a->coord + 1);
  return buf;
}

/* "largest q change 0.747 rad at joint 'crank' (crank.q)" or "q kept" into buf. */
static void describe(const ks_model *m, const ks_adjustment *a, int rate, char *buf, size_t n) {
  char name[160];
  if (a->joint < 0) {
    snprintf(buf, n, "%c kept", rate ? 'u' : 'q');
    return;
  }
  ks_adjustment_coord_name(m, a, rate, name, sizeof name);
  snprintf(buf, n, "largest %c change %.3g %s%s at joint '%s' (%s)", rate ? 'u' : 'q', a->amount, a->unit,
           a->ncoord > 1 ? " (rotation angle)" : "", m->scene->joints[a->joint].name, name);
}

/* The assembly's warning line (model.h). */
int ks_model_adjustment_text(const ks_model *m, char *buf, int n) {
  if (n <= 0) return 0;
  buf[0] = '\0';
  if (m->assembly_q.joint < 0 && m->assembly_u.joint < 0) return 0;
  char q[320], u[320];
  describe(m, &m->assembly_q, 0, q, sizeof q);
  describe(m, &m->assembly_u, 1, u, sizeof u);
  snprintf(buf, (size_t)n,
           "%s: the initial state was not consistent with the loop closures; assembled with the least change: "
           "%s, %s",
           m->scene->source, q, u);
  return 1;
}
