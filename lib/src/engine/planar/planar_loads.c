/* Joint loads of a flat planar scene from its in-plane multipliers. */
#include "engine/planar/planar_loads.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/joint_rows.h"
#include "model/kinematics.h"
#include "base/spatial.h"
#include "model/joint_load.h"

/* Relative tolerance of the flatness tests: round-off of exactly planar
 * numbers. An out-of-plane offset or tilt of this size changes a load by that
 * fraction, within the ~1e-12 the two paths agree to. */
#define FLAT_TOL 1e-13


/* Point x at the height (along n) of rigid body b's mass centre; true for the
 * ground and particles (no moment about their centre). */
static int at_body_height(const ks_model *m, const double *xpos, const double n[3], int b, const double x[3]) {
  if (b < 0 || m->body_particle[b]) return 1;
  double d[3];
  ks_vec3_sub(d, x, xpos + 3 * b);
  return fabs(ks_vec3_dot(d, n)) <= FLAT_TOL * m->length_scale;
}

/* 3-D row r acts purely in the plane or purely out of it: its gradient over
 * each body's (v world, ω world / length scale) splits into the in-plane
 * components (v·e1, v·e2, ω·n) and the others, and one part is round-off. */
static int row_pure(const ks_model *m, const ks_plane *pl, const double *xmat, int r, const double *xpos) {
  double phi, J[12], in = 0, out = 0;
  ks_row_eval(m, r, xpos, xmat, &phi, J, J + 6);
  int j = m->row_joint[r];
  for (int t = 0; t < 2; t++) {
    int b = t ? m->joint_child[j] : m->joint_parent[j];
    if (b < 0) continue;
    const double *Jv = J + 6 * t;
    double w[3] = {0, 0, 0};
    if (!m->body_particle[b]) ks_mat3_mulvec(w, xmat + 9 * b, J + 6 * t + 3);
    ks_vec3_scale(w, w, 1.0 / m->length_scale);
    double a = ks_vec3_dot(Jv, pl->e1), c = ks_vec3_dot(Jv, pl->e2), d = ks_vec3_dot(w, pl->n);
    double e = ks_vec3_dot(Jv, pl->n), f = ks_vec3_dot(w, pl->e1), g = ks_vec3_dot(w, pl->e2);
    in += a * a + c * c + d * d;
    out += e * e + f * f + g * g;
  }
  return sqrt(fmin(in, out)) <= FLAT_TOL * sqrt(fmax(in, out));
}

/* Applied force element k acts in the plane at its bodies' heights. */
static int force_flat(const ks_model *m, const ks_plane *pl, const double *xpos, const double *xmat, int k) {
  const double *n = pl->n;
  double L = m->length_scale;
  if (m->force_type[k] == KS_FORCE_JOINT_TORQUE) {
    int j = m->force_joint[k], type = m->joint_type[j];
    double pP[3], FP[9], pC[3], FC[9], c[3];
    ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
    ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
    int axis = type == KS_JOINT_PLANAR ? 0 : 2;
    double ax[3] = {FP[axis], FP[3 + axis], FP[6 + axis]};
    if (type == KS_JOINT_REVOLUTE) { /* a moment: along n */
      ks_vec3_cross(c, ax, n);
      return ks_vec3_norm(c) <= FLAT_TOL * ks_vec3_norm(ax);
    }
    /* a force along the axis at the child frame origin, on both bodies */
    return fabs(ks_vec3_dot(ax, n)) <= FLAT_TOL * ks_vec3_norm(ax) &&
           at_body_height(m, xpos, n, m->joint_child[j], pC) && at_body_height(m, xpos, n, m->joint_parent[j], pC);
  }
  int b1 = m->force_body[2 * k], b2 = m->force_body[2 * k + 1];
  double x1[3], x2[3], d[3];
  ks_body_point(xpos, xmat, b1, m->force_point + 6 * k, x1);
  ks_body_point(xpos, xmat, b2, m->force_point + 6 * k + 3, x2);
  ks_vec3_sub(d, x2, x1);
  return fabs(ks_vec3_dot(d, n)) <= FLAT_TOL * L && at_body_height(m, xpos, n, b1, x1) &&
         at_body_height(m, xpos, n, b2, x2);
}

/* Whether the scene is flat (planar_loads.h), at its initial state. */
int ks_planar_loads_in_plane(const ks_pmodel *p) {
  const ks_model *m = p->m;
  const ks_plane *pl = &p->pl;
  if (!(m->length_scale > 0)) return 0;
  if (fabs(ks_vec3_dot(m->gravity, pl->n)) > FLAT_TOL * ks_vec3_norm(m->gravity)) return 0;
  size_t nb = (size_t)m->nbody + 1;
  double *xpos = malloc(sizeof(double) * 3 * nb), *xmat = malloc(sizeof(double) * 9 * nb);
  int flat = xpos && xmat;
  if (flat) ks_body_poses(m, m->q0, xpos, xmat);
  for (int b = 0; b < m->nbody && flat; b++) { /* n a principal axis: no gyroscopic moment out of the plane */
    if (m->body_particle[b]) continue;
    const double *I = m->body_inertia + 9 * b, *nb3 = p->nbody + 3 * b;
    double In[3], c[3];
    ks_mat3_mulvec(In, I, nb3);
    ks_vec3_cross(c, In, nb3);
    flat = ks_vec3_norm(c) <= FLAT_TOL * (fabs(I[0]) + fabs(I[4]) + fabs(I[8]));
  }
  for (int r = 0; r < m->nrow && flat; r++) flat = row_pure(m, pl, xmat, r, xpos);
  for (int k = 0; k < m->nforce && flat; k++) flat = force_flat(m, pl, xpos, xmat, k);
  free(xpos);
  free(xmat);
  return flat;
}

/* Each joint's load from the in-plane multipliers (as output.c's joint_load:
 * the rows' force f and moment about the mass centre on the child, or minus
 * those on the parent when the child is the ground, moved to the child frame
 * origin). */
void ks_planar_joint_loads(const ks_pmodel *p, const int *act, int na, const double *q, const double *lam,
                           const double *xpos, const double *xmat, double *out) {
  const ks_model *m = p->m;
  const ks_plane *pl = &p->pl;
  memset(out, 0, sizeof(double) * 6 * (size_t)m->njoint);
  for (int a = 0; a < na; a++) { /* generalised force (x, y, θ) of the rows on the side body */
    const ks_prow *r = p->rows + act[a];
    int o = m->joint_child[r->joint] >= 0 ? 0 : 3;
    double phi, g[6], *G = out + 6 * r->joint;
    ks_prow_eval(r, q, &phi, g, NULL);
    for (int z = 0; z < 3; z++)
      if (r->loc[o + z] >= 0) G[z] += g[o + z] * lam[a];
  }
  for (int j = 0; j < m->njoint; j++) {
    double *G = out + 6 * j, f[3], mw[3], F[3], M[3];
    int b = m->joint_child[j], body = b >= 0 ? b : m->joint_parent[j];
    for (int i = 0; i < 3; i++) {
      f[i] = G[0] * pl->e1[i] + G[1] * pl->e2[i];
      mw[i] = body >= 0 && !m->body_particle[body] ? G[2] * pl->n[i] : 0.0;
    }
    ks_joint_load_at_child(m, j, xpos, xmat, f, mw, F, M);
    for (int i = 0; i < 3; i++) { /* + 0.0: an exact zero prints as 0, not -0 */
      G[i] = F[i] + 0.0;
      G[3 + i] = M[i] + 0.0;
    }
  }
}
