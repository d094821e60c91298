/* The planar model: body coordinates, in-plane rows and applied forces. */
#include "engine/planar/planar_rows.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/joint_rows.h"
#include "model/kinematics.h"
#include "base/spatial.h"

/* In-plane components of a world vector. */
static void proj(const ks_plane *pl, const double a[3], double out[2]) {
  out[0] = ks_vec3_dot(a, pl->e1);
  out[1] = ks_vec3_dot(a, pl->e2);
}

/* In-plane offset at θ = 0 of a body-axes (or, for the ground, world) point s on body b. */
static void offset(const ks_model *m, const ks_plane *pl, const double *xmat, int b, const double s[3],
                   double out[2]) {
  double w[3];
  if (b < 0) {
    proj(pl, s, out);
    return;
  }
  ks_mat3_mulvec(w, xmat + 9 * b, s);
  proj(pl, w, out);
  (void)m;
}

/* Coordinates (x, y, θ) of body b in q: loc[0..2], -1 where absent. */
static void body_loc(const ks_pmodel *p, int b, int loc[3]) {
  loc[0] = loc[1] = loc[2] = -1;
  if (b < 0) return;
  loc[0] = p->padr[b];
  loc[1] = p->padr[b] + 1;
  if (!p->m->body_particle[b]) loc[2] = p->padr[b] + 2;
}

/* Append row (kind) of joint j; returns the new count. */
static int add_row(ks_pmodel *p, int n, int kind, int j, const double sc[2], const double sp[2],
                   const double e[2], double L) {
  if (p->rows) {
    ks_prow *r = p->rows + n;
    const ks_model *m = p->m;
    r->kind = kind;
    r->joint = j;
    body_loc(p, m->joint_child[j], r->loc);
    body_loc(p, m->joint_parent[j], r->loc + 3);
    memcpy(r->sc, sc, sizeof r->sc);
    memcpy(r->sp, sp, sizeof r->sp);
    r->e[0] = e ? e[0] : 0;
    r->e[1] = e ? e[1] : 0;
    r->L = L;
  }
  return n + 1;
}

/* Count (p->rows NULL) or fill the in-plane rows of every joint. */
static int build_rows(ks_pmodel *p, const double *xpos, const double *xmat) {
  const ks_model *m = p->m;
  const ks_plane *pl = &p->pl;
  int n = 0;
  static const double ex[2] = {1, 0}, ey[2] = {0, 1};
  for (int j = 0; j < m->njoint; j++) {
    int a = m->joint_parent[j], b = m->joint_child[j];
    double sc[2], sp[2], pP[3], FP[9], pC[3], FC[9];
    offset(m, pl, xmat, b, m->joint_cpos + 3 * j, sc);
    offset(m, pl, xmat, a, m->joint_ppos + 3 * j, sp);
    ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
    ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
    int rot = (a >= 0 && !m->body_particle[a]) || (b >= 0 && !m->body_particle[b]);
    switch (m->joint_type[j]) {
      case KS_JOINT_REVOLUTE:
        n = add_row(p, n, KS_PROW_TRANS, j, sc, sp, ex, 0);
        n = add_row(p, n, KS_PROW_TRANS, j, sc, sp, ey, 0);
        break;
      case KS_JOINT_FIXED:
        n = add_row(p, n, KS_PROW_TRANS, j, sc, sp, ex, 0);
        n = add_row(p, n, KS_PROW_TRANS, j, sc, sp, ey, 0);
        if (rot) n = add_row(p, n, KS_PROW_ANGLE, j, sc, sp, NULL, 0);
        break;
      case KS_JOINT_PRISMATIC: {
        double z[3] = {FP[2], FP[5], FP[8]}, w3[3], w[2];
        ks_vec3_cross(w3, pl->n, z);
        proj(pl, w3, w);
        double s = hypot(w[0], w[1]);
        w[0] /= s; w[1] /= s;
        n = add_row(p, n, a >= 0 && !m->body_particle[a] ? KS_PROW_PERP : KS_PROW_TRANS, j, sc, sp, w, 0);
        if (rot) n = add_row(p, n, KS_PROW_ANGLE, j, sc, sp, NULL, 0);
        break;
      }
      case KS_JOINT_DISTANCE: {
        double d[3];
        ks_vec3_sub(d, pC, pP);
        double dn = ks_vec3_dot(d, pl->n), L = m->joint_length[j];
        n = add_row(p, n, KS_PROW_DIST, j, sc, sp, NULL, sqrt(fmax(L * L - dn * dn, 0)));
        break;
      }
      default: break; /* planar, free: no in-plane rows */
    }
  }
  return n;
}

/* Build the planar model. */
int ks_pmodel_init(ks_pmodel *p, const ks_model *m, const ks_plane *pl) {
  memset(p, 0, sizeof *p);
  p->m = m;
  p->pl = *pl;
  size_t nb = (size_t)m->nbody + 1;
  p->padr = malloc(sizeof(int) * nb);
  p->hn = malloc(sizeof(double) * nb);
  p->nbody = malloc(sizeof(double) * 3 * nb);
  p->quat0 = malloc(sizeof(double) * 4 * nb);
  double *xpos = malloc(sizeof(double) * 3 * nb), *xmat = malloc(sizeof(double) * 9 * nb);
  if (!p->padr || !p->hn || !p->nbody || !p->quat0 || !xpos || !xmat) goto oom;
  ks_body_poses(m, m->q0, xpos, xmat);
  for (int b = 0; b < m->nbody; b++) {
    p->padr[b] = p->np;
    p->np += m->body_particle[b] ? 2 : 3;
    p->hn[b] = ks_vec3_dot(xpos + 3 * b, pl->n);
    ks_mat3_tmulvec(p->nbody + 3 * b, xmat + 9 * b, pl->n);
    if (!m->body_particle[b]) memcpy(p->quat0 + 4 * b, m->q0 + m->body_qadr[b] + 3, 4 * sizeof(double));
  }
  p->mdiag = malloc(sizeof(double) * ((size_t)p->np + 1));
  p->fconst = calloc((size_t)p->np + 1, sizeof(double));
  if (!p->mdiag || !p->fconst) goto oom;
  for (int b = 0; b < m->nbody; b++) {
    int o = p->padr[b];
    double g2[2];
    proj(pl, m->gravity, g2);
    p->mdiag[o] = p->mdiag[o + 1] = m->body_mass[b];
    p->fconst[o] = m->body_mass[b] * g2[0];
    p->fconst[o + 1] = m->body_mass[b] * g2[1];
    if (m->body_particle[b]) continue;
    double In[3];
    ks_mat3_mulvec(In, m->body_inertia + 9 * b, p->nbody + 3 * b);
    p->mdiag[o + 2] = ks_vec3_dot(In, p->nbody + 3 * b);
  }
  p->nrow = build_rows(p, xpos, xmat);
  p->rows = malloc(sizeof(ks_prow) * ((size_t)p->nrow + 1));
  if (!p->rows) goto oom;
  build_rows(p, xpos, xmat);
  /* forces: revolute torques are constant; springs and prismatic / planar-joint
   * forces depend on the state */
  p->force_elem = malloc(sizeof(int) * ((size_t)m->nforce + 1));
  p->force_loc = malloc(sizeof(int) * 6 * ((size_t)m->nforce + 1));
  p->force_s = malloc(sizeof(double) * 4 * ((size_t)m->nforce + 1));
  if (!p->force_elem || !p->force_loc || !p->force_s) goto oom;
  for (int k = 0; k < m->nforce; k++) {
    int *loc = p->force_loc + 6 * p->nforce;
    double *s = p->force_s + 4 * p->nforce;
    if (m->force_type[k] == KS_FORCE_JOINT_TORQUE) {
      int j = m->force_joint[k], a = m->joint_parent[j], b = m->joint_child[j];
      double pP[3], FP[9];
      ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
      if (m->joint_type[j] == KS_JOINT_REVOLUTE) {
        double sz = FP[2] * pl->n[0] + FP[5] * pl->n[1] + FP[8] * pl->n[2];
        double tau = m->force_value[k] * (sz > 0 ? 1 : -1);
        if (b >= 0 && !m->body_particle[b]) p->fconst[p->padr[b] + 2] += tau;
        if (a >= 0 && !m->body_particle[a]) p->fconst[p->padr[a] + 2] -= tau;
        continue;
      }
      int axis = m->joint_type[j] == KS_JOINT_PLANAR ? 0 : 2;
      double ax[3] = {FP[axis], FP[3 + axis], FP[6 + axis]};
      body_loc(p, b, loc);
      body_loc(p, a, loc + 3);
      /* the child frame origin pC: offset on the child (the force acts there on both bodies) */
      offset(m, pl, xmat, b, m->joint_cpos + 3 * j, s);
      proj(pl, ax, s + 2);
    } else {
      int b1 = m->force_body[2 * k], b2 = m->force_body[2 * k + 1];
      body_loc(p, b1, loc);
      body_loc(p, b2, loc + 3);
      offset(m, pl, xmat, b1, m->force_point + 6 * k, s);
      offset(m, pl, xmat, b2, m->force_point + 6 * k + 3, s + 2);
    }
    p->force_elem[p->nforce++] = k;
  }
  free(xpos);
  free(xmat);
  return 0;
oom:
  free(xpos);
  free(xmat);
  ks_pmodel_free(p);
  return KS_ERR_MEMORY;
}

/* Free the planar model. */
void ks_pmodel_free(ks_pmodel *p) {
  free(p->padr); free(p->mdiag); free(p->hn); free(p->nbody); free(p->quat0); free(p->rows);
  free(p->force_elem); free(p->force_loc); free(p->force_s); free(p->fconst);
  memset(p, 0, sizeof *p);
}

/* Planar state of a maximal one (angles measured from the initial orientation). */
void ks_pmodel_from_maximal(const ks_pmodel *p, const double *qm, const double *vm, double *q, double *v) {
  const ks_model *m = p->m;
  for (int b = 0; b < m->nbody; b++) {
    int o = p->padr[b];
    const double *r = qm + m->body_qadr[b], *vb = vm + m->body_vadr[b];
    proj(&p->pl, r, q + o);
    proj(&p->pl, vb, v + o);
    if (m->body_particle[b]) continue;
    /* θ from quat = Rot(n, θ) ⊗ quat0: Rot = quat ⊗ conj(quat0) */
    double c[4], rq[4];
    ks_quat_conj(c, p->quat0 + 4 * b);
    ks_quat_mul(rq, r + 3, c);
    double s = rq[1] * p->pl.n[0] + rq[2] * p->pl.n[1] + rq[3] * p->pl.n[2];
    q[o + 2] = 2 * atan2(s, rq[0]);
    v[o + 2] = ks_vec3_dot(vb + 3, p->nbody + 3 * b);
  }
}

/* Maximal state of a planar one. */
void ks_pmodel_to_maximal(const ks_pmodel *p, const double *q, const double *v, double *qm, double *vm) {
  const ks_model *m = p->m;
  const ks_plane *pl = &p->pl;
  for (int b = 0; b < m->nbody; b++) {
    int o = p->padr[b];
    double *r = qm + m->body_qadr[b], *vb = vm + m->body_vadr[b];
    for (int i = 0; i < 3; i++) {
      r[i] = p->hn[b] * pl->n[i] + q[o] * pl->e1[i] + q[o + 1] * pl->e2[i];
      vb[i] = v[o] * pl->e1[i] + v[o + 1] * pl->e2[i];
    }
    if (m->body_particle[b]) continue;
    double rot[4];
    ks_quat_from_axis_angle(rot, pl->n, q[o + 2]);
    ks_quat_mul(r + 3, rot, p->quat0 + 4 * b);
    for (int i = 0; i < 3; i++) vb[3 + i] = v[o + 2] * p->nbody[3 * b + i];
  }
}

/* Maximal accelerations (v̇ world, ω̇ body axes) of the planar ones: ω stays
 * along n, constant in body axes, so ω̇ = θ̈ n_body. */
void ks_pmodel_accel_to_maximal(const ks_pmodel *p, const double *a, double *vdot) {
  const ks_model *m = p->m;
  const ks_plane *pl = &p->pl;
  for (int b = 0; b < m->nbody; b++) {
    int o = p->padr[b];
    double *ab = vdot + m->body_vadr[b];
    for (int i = 0; i < 3; i++) ab[i] = a[o] * pl->e1[i] + a[o + 1] * pl->e2[i];
    if (m->body_particle[b]) continue;
    for (int i = 0; i < 3; i++) ab[3 + i] = a[o + 2] * p->nbody[3 * b + i];
  }
}

/* Rot(θ) s. */
static void rot2(double out[2], double th, const double s[2]) {
  double c = cos(th), sn = sin(th);
  out[0] = c * s[0] - sn * s[1];
  out[1] = sn * s[0] + c * s[1];
}

/* Position, angle of the body at loc (x, y, θ; ground or particle: zeros) and ρ = Rot(θ) s. */
static void side(const int loc[3], const double *q, const double s[2], double P[2], double rho[2]) {
  double th = loc[2] >= 0 ? q[loc[2]] : 0;
  rot2(rho, th, s);
  P[0] = rho[0] + (loc[0] >= 0 ? q[loc[0]] : 0);
  P[1] = rho[1] + (loc[1] >= 0 ? q[loc[1]] : 0);
}

static double dot2(const double a[2], const double b[2]) { return a[0] * b[0] + a[1] * b[1]; }

/* Row value, gradient and Hessian. Derivatives of d = P_c − P_p over
 * z = (x_c, y_c, θ_c, x_p, y_p, θ_p): ∂d/∂θ_c = ρ_c⊥, ∂²d/∂θ_c² = −ρ_c,
 * ∂d/∂θ_p = −ρ_p⊥, ∂²d/∂θ_p² = ρ_p (a⊥ = (−a_y, a_x)). */
void ks_prow_eval(const ks_prow *r, const double *q, double *phi, double g[6], double H[36]) {
  double Pc[2], Pp[2], rc[2], rp[2], d[2];
  memset(g, 0, 6 * sizeof(double));
  if (H) memset(H, 0, 36 * sizeof(double));
  if (r->kind == KS_PROW_ANGLE) {
    double tc = r->loc[2] >= 0 ? q[r->loc[2]] : 0, tp = r->loc[5] >= 0 ? q[r->loc[5]] : 0;
    *phi = tc - tp;
    g[2] = 1;
    g[5] = -1;
    return;
  }
  side(r->loc, q, r->sc, Pc, rc);
  side(r->loc + 3, q, r->sp, Pp, rp);
  d[0] = Pc[0] - Pp[0];
  d[1] = Pc[1] - Pp[1];
  double Dd[6][2] = {{1, 0}, {0, 1}, {-rc[1], rc[0]}, {-1, 0}, {0, -1}, {rp[1], -rp[0]}};
  if (r->kind == KS_PROW_DIST) {
    double L = r->L;
    *phi = (dot2(d, d) - L * L) / (2 * L);
    for (int z = 0; z < 6; z++) g[z] = dot2(d, Dd[z]) / L;
    if (!H) return;
    for (int z = 0; z < 6; z++)
      for (int zz = 0; zz < 6; zz++) H[6 * z + zz] = dot2(Dd[z], Dd[zz]) / L;
    H[6 * 2 + 2] -= dot2(d, rc) / L;
    H[6 * 5 + 5] += dot2(d, rp) / L;
    return;
  }
  double w[2], Dw5[2];
  if (r->kind == KS_PROW_PERP) {
    rot2(w, r->loc[5] >= 0 ? q[r->loc[5]] : 0, r->e);
  } else {
    w[0] = r->e[0];
    w[1] = r->e[1];
  }
  Dw5[0] = -w[1];
  Dw5[1] = w[0];
  *phi = dot2(d, w);
  for (int z = 0; z < 6; z++) g[z] = dot2(Dd[z], w);
  if (r->kind == KS_PROW_PERP) g[5] += dot2(d, Dw5);
  if (!H) return;
  H[6 * 2 + 2] = -dot2(rc, w);
  H[6 * 5 + 5] = dot2(rp, w);
  if (r->kind == KS_PROW_PERP) {
    for (int z = 0; z < 6; z++) {
      double c = dot2(Dd[z], Dw5);
      H[6 * z + 5] += c;
      H[6 * 5 + z] += c;
    }
    H[6 * 5 + 5] -= dot2(d, w);
  }
}

/* Whether g[z] of row r can be nonzero: an angle row acts on the angles only, a
 * row along a fixed world axis not on the other axis' coordinates. */
int ks_prow_grad_mask(const ks_prow *r, int z) {
  if (r->loc[z] < 0) return 0;
  switch (r->kind) {
    case KS_PROW_ANGLE: return z % 3 == 2;
    case KS_PROW_TRANS: return z % 3 == 2 || r->e[z % 3] != 0;
    default: return 1;
  }
}

/* Structural nonzeros of a row kind's Hessian. */
int ks_prow_hess_mask(int kind, int z, int zz) {
  switch (kind) {
    case KS_PROW_TRANS: return (z == 2 && zz == 2) || (z == 5 && zz == 5);
    case KS_PROW_PERP: return (z == 2 && zz == 2) || z == 5 || zz == 5;
    case KS_PROW_DIST: return 1;
    default: return 0;
  }
}

/* Generalised force of state-dependent element k over its 6 local coordinates. */
void ks_pforce_eval(const ks_pmodel *p, int k, const double *q, const double *v, double out[6]) {
  const ks_model *m = p->m;
  int e = p->force_elem[k];
  const int *loc = p->force_loc + 6 * k;
  const double *s = p->force_s + 4 * k;
  memset(out, 0, 6 * sizeof(double));
  double P1[2], rho1[2], P2[2], rho2[2], F[2];
  if (m->force_type[e] == KS_FORCE_JOINT_TORQUE) {
    /* F = value × the joint axis (turning with the parent) at the child frame origin */
    side(loc, q, s, P1, rho1);
    double ax[2];
    rot2(ax, loc[5] >= 0 ? q[loc[5]] : 0, s + 2);
    F[0] = m->force_value[e] * ax[0];
    F[1] = m->force_value[e] * ax[1];
    double rp[2] = {P1[0] - (loc[3] >= 0 ? q[loc[3]] : 0), P1[1] - (loc[4] >= 0 ? q[loc[4]] : 0)};
    out[0] = F[0]; out[1] = F[1]; out[2] = rho1[0] * F[1] - rho1[1] * F[0];
    out[3] = -F[0]; out[4] = -F[1]; out[5] = -(rp[0] * F[1] - rp[1] * F[0]);
    return;
  }
  side(loc, q, s, P1, rho1);
  side(loc + 3, q, s + 2, P2, rho2);
  double w1 = loc[2] >= 0 ? v[loc[2]] : 0, w2 = loc[5] >= 0 ? v[loc[5]] : 0;
  double v1[2] = {(loc[0] >= 0 ? v[loc[0]] : 0) - w1 * rho1[1], (loc[1] >= 0 ? v[loc[1]] : 0) + w1 * rho1[0]};
  double v2[2] = {(loc[3] >= 0 ? v[loc[3]] : 0) - w2 * rho2[1], (loc[4] >= 0 ? v[loc[4]] : 0) + w2 * rho2[0]};
  double d[2] = {P2[0] - P1[0], P2[1] - P1[1]}, dv[2] = {v2[0] - v1[0], v2[1] - v1[1]};
  double len = hypot(d[0], d[1]);
  if (len <= 0) return;
  double ks = m->force_spring[3 * e], cs = m->force_spring[3 * e + 1], l0 = m->force_spring[3 * e + 2];
  double tension = ks * (len - l0) + cs * dot2(d, dv) / len;
  F[0] = d[0] * tension / len;
  F[1] = d[1] * tension / len;
  out[0] = F[0]; out[1] = F[1]; out[2] = rho1[0] * F[1] - rho1[1] * F[0];
  out[3] = -F[0]; out[4] = -F[1]; out[5] = -(rho2[0] * F[1] - rho2[1] * F[0]);
}

/* Generalised forces at (q, v). */
void ks_pmodel_forces(const ks_pmodel *p, const double *q, const double *v, double *f) {
  memcpy(f, p->fconst, sizeof(double) * (size_t)p->np);
  for (int k = 0; k < p->nforce; k++) {
    double out[6];
    ks_pforce_eval(p, k, q, v, out);
    const int *loc = p->force_loc + 6 * k;
    for (int i = 0; i < 6; i++)
      if (loc[i] >= 0) f[loc[i]] += out[i];
  }
}
