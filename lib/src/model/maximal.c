/* The maximal-coordinate engine: Kane's equations with multipliers, GGL form. */
#include "model/maximal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/joint_rows.h"
#include "model/kinematics.h"
#include "base/spatial.h"

/* Allocate the workspaces. */
int ks_maximal_init(ks_maximal *e, const ks_model *m) {
  memset(e, 0, sizeof *e);
  e->m = m;
  e->off_v = m->nq;
  e->off_lam = m->nq + m->nv;
  e->off_mu = e->off_lam + m->nrow_active;
  e->ny = e->off_mu + m->nrow_active + m->nquat;
  size_t nb = (size_t)m->nbody + 1, na = (size_t)m->nrow_active + 1;
  e->xpos = malloc(sizeof(double) * 3 * nb);
  e->xmat = malloc(sizeof(double) * 9 * nb);
  e->xvel = malloc(sizeof(double) * 3 * nb);
  e->xomw = malloc(sizeof(double) * 3 * nb);
  e->phi = malloc(sizeof(double) * na);
  e->rowJ = malloc(sizeof(double) * 12 * na);
  e->gamma = malloc(sizeof(double) * na);
  e->force = malloc(sizeof(double) * ((size_t)m->nv + 1));
  e->rhs = malloc(sizeof(double) * ((size_t)m->nv + na));
  e->row_on = malloc(sizeof(int) * na);
  if (e->row_on)
    for (int a = 0; a < m->nrow_active; a++) e->row_on[a] = 1;
  if (!e->row_on || !e->xpos || !e->xmat || !e->xvel || !e->xomw || !e->phi || !e->rowJ || !e->gamma ||
      !e->force || !e->rhs)
    return KS_ERR_MEMORY;
  return 0; /* e->kkt (zeroed) is built on its first factorisation: the joint path never needs it */
}

/* Free the workspaces. */
void ks_maximal_free(ks_maximal *e) {
  free(e->xpos); free(e->xmat); free(e->xvel); free(e->xomw);
  free(e->phi); free(e->rowJ); free(e->gamma); free(e->force); free(e->rhs); free(e->row_on);
  ks_kkt_free(&e->kkt);
  memset(e, 0, sizeof *e);
}

/* Poses and twists of all bodies. */
void ks_maximal_kinematics(ks_maximal *e, const double *q, const double *v) {
  const ks_model *m = e->m;
  ks_body_poses(m, q, e->xpos, e->xmat);
  if (!v) return;
  for (int b = 0; b < m->nbody; b++) {
    const double *vb = v + m->body_vadr[b];
    memcpy(e->xvel + 3 * b, vb, 3 * sizeof(double));
    if (m->body_particle[b])
      memset(e->xomw + 3 * b, 0, 3 * sizeof(double));
    else
      ks_mat3_mulvec(e->xomw + 3 * b, e->xmat + 9 * b, vb + 3);
  }
}

/* Active rows: values and Jacobians. */
void ks_maximal_rows(ks_maximal *e) {
  const ks_model *m = e->m;
  for (int a = 0; a < m->nrow_active; a++)
    ks_row_eval(m, m->active_row[a], e->xpos, e->xmat, e->phi + a, e->rowJ + 12 * a,
                e->rowJ + 12 * a + 6);
}

/* World velocity of frame origin p on body b and the body's ω (world). */
static void frame_motion(const ks_maximal *e, int b, const double p[3], double vel[3], double w[3],
                         double rho[3]) {
  if (b < 0) {
    for (int i = 0; i < 3; i++) vel[i] = w[i] = rho[i] = 0;
    return;
  }
  double t[3];
  ks_vec3_sub(rho, p, e->xpos + 3 * b);
  memcpy(w, e->xomw + 3 * b, 3 * sizeof(double));
  ks_vec3_cross(t, w, rho);
  ks_vec3_add(vel, e->xvel + 3 * b, t);
}

/* ω × (ω × x) */
static void centripetal(double r[3], const double w[3], const double x[3]) {
  double t[3];
  ks_vec3_cross(t, w, x);
  ks_vec3_cross(r, w, t);
}

/* J̇ v of the active rows (analytic, per primitive). */
void ks_maximal_gamma(ks_maximal *e) {
  const ks_model *m = e->m;
  for (int a = 0; a < m->nrow_active; a++) {
    int r = m->active_row[a], j = m->row_joint[r];
    int pa = m->joint_parent[j], ch = m->joint_child[j];
    double pP[3], FP[9], pC[3], FC[9], d[3], dd[3];
    ks_joint_frame(m, j, 0, e->xpos, e->xmat, pP, FP);
    ks_joint_frame(m, j, 1, e->xpos, e->xmat, pC, FC);
    double vP[3], wP[3], rhoP[3], vC[3], wC[3], rhoC[3], cP[3], cC[3];
    frame_motion(e, pa, pP, vP, wP, rhoP);
    frame_motion(e, ch, pC, vC, wC, rhoC);
    ks_vec3_sub(d, pC, pP);
    ks_vec3_sub(dd, vC, vP);
    centripetal(cP, wP, rhoP);
    centripetal(cC, wC, rhoC);
    double g = 0, t[3], t2[3];
    switch (m->row_kind[r]) {
      case KS_ROW_TRANSLATION: {
        int i = m->row_axis[2 * r];
        double ax[3] = {FP[i], FP[3 + i], FP[6 + i]};
        ks_vec3_sub(t, cC, cP);
        g = ks_vec3_dot(ax, t);
        ks_vec3_cross(t, wP, ax);
        g += 2 * ks_vec3_dot(dd, t);
        centripetal(t2, wP, ax);
        g += ks_vec3_dot(d, t2);
        break;
      }
      case KS_ROW_ANGULAR: {
        int i = m->row_axis[2 * r], k = m->row_axis[2 * r + 1];
        double ax[3] = {FP[i], FP[3 + i], FP[6 + i]}, bx[3] = {FC[k], FC[3 + k], FC[6 + k]};
        centripetal(t, wP, ax);
        g = ks_vec3_dot(t, bx);
        centripetal(t, wC, bx);
        g += ks_vec3_dot(ax, t);
        ks_vec3_cross(t, wP, ax);
        ks_vec3_cross(t2, wC, bx);
        g += 2 * ks_vec3_dot(t, t2);
        break;
      }
      default: {
        double L = m->joint_length[j];
        ks_vec3_sub(t, cC, cP);
        g = (ks_vec3_dot(dd, dd) + ks_vec3_dot(d, t)) / L;
        break;
      }
    }
    e->gamma[a] = g;
  }
}

/* Add force F (world) at world point x and moment M (world) to body b's generalised force. */
static void add_wrench(const ks_maximal *e, int b, const double F[3], const double x[3],
                       const double M[3]) {
  const ks_model *m = e->m;
  if (b < 0) return;
  double *f = e->force + m->body_vadr[b];
  ks_vec3_add(f, f, F);
  if (m->body_particle[b]) return;
  double rho[3], mom[3], mb[3];
  ks_vec3_sub(rho, x, e->xpos + 3 * b);
  ks_vec3_cross(mom, rho, F);
  if (M) ks_vec3_add(mom, mom, M);
  ks_mat3_tmulvec(mb, e->xmat + 9 * b, mom);
  ks_vec3_add(f + 3, f + 3, mb);
}


/* Axis and kind of joint torque k (see maximal.h). */
int ks_joint_torque_axis(const ks_model *m, int k, const double FP[9], double ax[3]) {
  int type = m->joint_type[m->force_joint[k]];
  int axis = type == KS_JOINT_PLANAR ? 0 : 2;
  ax[0] = FP[axis]; ax[1] = FP[3 + axis]; ax[2] = FP[6 + axis];
  return type == KS_JOINT_PRISMATIC || type == KS_JOINT_CYLINDRICAL || type == KS_JOINT_PLANAR;
}

/* Joint torque k's wrenches on the joint's parent and child (see maximal.h). */
void ks_joint_torque_wrench(const ks_model *m, int k, const double FP[9], double F[2][3], double M[2][3]) {
  double ax[3], val = m->force_value[k];
  int is_force = ks_joint_torque_axis(m, k, FP, ax);
  for (int i = 0; i < 3; i++) {
    F[1][i] = is_force ? val * ax[i] : 0;
    M[1][i] = is_force ? 0 : val * ax[i];
    F[0][i] = -F[1][i];
    M[0][i] = -M[1][i];
  }
}

/* Applied generalised forces: gravity, joint torques/forces, springs. */
void ks_maximal_forces(ks_maximal *e, double t, const double *q, const double *v) {
  const ks_model *m = e->m;
  memset(e->force, 0, sizeof(double) * (size_t)m->nv);
  for (int b = 0; b < m->nbody; b++)
    for (int i = 0; i < 3; i++) e->force[m->body_vadr[b] + i] = m->body_mass[b] * m->gravity[i];
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] == KS_FORCE_JOINT_TORQUE) {
      int j = m->force_joint[k];
      double pP[3], FP[9], pC[3], FC[9], F[2][3], M[2][3];
      ks_joint_frame(m, j, 0, e->xpos, e->xmat, pP, FP);
      ks_joint_frame(m, j, 1, e->xpos, e->xmat, pC, FC);
      ks_joint_torque_wrench(m, k, FP, F, M);
      add_wrench(e, m->joint_child[j], F[1], pC, M[1]);
      add_wrench(e, m->joint_parent[j], F[0], pC, M[0]);
    } else {
      int b1 = m->force_body[2 * k], b2 = m->force_body[2 * k + 1];
      double x1[3], x2[3], v1[3], v2[3], d[3], dv[3], F[3], negF[3];
      ks_body_point(e->xpos, e->xmat, b1, m->force_point + 6 * k, x1);
      ks_body_point(e->xpos, e->xmat, b2, m->force_point + 6 * k + 3, x2);
      ks_point_velocity(m, q, v, b1, m->force_point + 6 * k, v1);
      ks_point_velocity(m, q, v, b2, m->force_point + 6 * k + 3, v2);
      ks_vec3_sub(d, x2, x1);
      ks_vec3_sub(dv, v2, v1);
      double len = ks_vec3_norm(d);
      if (len <= 0) continue; /* coincident points: no direction, no force */
      double k_s = m->force_spring[3 * k], c_s = m->force_spring[3 * k + 1];
      double l0 = m->force_spring[3 * k + 2];
      double tension = k_s * (len - l0) + c_s * ks_vec3_dot(d, dv) / len;
      ks_vec3_scale(F, d, tension / len);
      ks_vec3_scale(negF, F, -1);
      add_wrench(e, b1, F, x1, NULL);
      add_wrench(e, b2, negF, x2, NULL);
    }
  }
  (void)t;
}

/* Gyroscopic term ω × I ω of rigid body b (body axes). */
static void gyroscopic(const ks_model *m, int b, const double w[3], double g[3]) {
  double Iw[3];
  ks_mat3_mulvec(Iw, m->body_inertia + 9 * b, w);
  ks_vec3_cross(g, w, Iw);
}

/* Accelerations and multipliers of the acceleration-level system. */
int ks_maximal_accelerations(ks_maximal *e, double t, const double *q, const double *v, double *vdot,
                             double *lambda) {
  const ks_model *m = e->m;
  ks_maximal_kinematics(e, q, v);
  ks_maximal_rows(e);
  ks_maximal_gamma(e);
  ks_maximal_forces(e, t, q, v);
  memcpy(e->rhs, e->force, sizeof(double) * (size_t)m->nv);
  for (int b = 0; b < m->nbody; b++) {
    if (m->body_particle[b]) continue;
    double g[3];
    int o = m->body_vadr[b];
    gyroscopic(m, b, v + o + 3, g);
    for (int i = 0; i < 3; i++) e->rhs[o + 3 + i] -= g[i];
  }
  for (int a = 0; a < m->nrow_active; a++) {
    e->rhs[m->nv + a] = e->row_on[a] ? -e->gamma[a] : 0.0;
    if (!e->row_on[a]) memset(e->rowJ + 12 * a, 0, 12 * sizeof(double));
  }
  int rc = ks_kkt_factor_rows(&e->kkt, m, e->rowJ, KS_KKT_MASS, e->row_on);
  if (!rc) rc = ks_kkt_solve(&e->kkt, e->rhs);
  if (rc) return rc;
  e->nkkt++;
  memcpy(vdot, e->rhs, sizeof(double) * (size_t)m->nv);
  if (lambda)
    for (int a = 0; a < m->nrow_active; a++) lambda[a] = -e->rhs[m->nv + a];
  return 0;
}

/* GGL residual. */
void ks_maximal_residual(ks_maximal *e, double t, const double *y, const double *yp, double *F) {
  const ks_model *m = e->m;
  const double *q = y, *v = y + e->off_v, *lam = y + e->off_lam, *mu = y + e->off_mu;
  const double *qp = yp, *vp = yp + e->off_v;
  double *Fq = F, *Fv = F + e->off_v, *Flam = F + e->off_lam, *Fmu = F + e->off_mu;
  ks_maximal_kinematics(e, q, v);
  ks_maximal_rows(e);
  ks_maximal_forces(e, t, q, v);
  /* Jᵀλ into the force balance, Jᵀμ (in speed space, mapped below) into the kinematics */
  for (int64_t i = 0; i < m->nv; i++) Fv[i] = -e->force[i];
  double *tmu = e->rhs; /* nv scratch: Jᵀ μ in speed coordinates */
  memset(tmu, 0, sizeof(double) * (size_t)m->nv);
  for (int a = 0; a < m->nrow_active; a++) {
    int r = m->active_row[a], j = m->row_joint[r];
    const double *J = e->rowJ + 12 * a;
    double vel = 0;
    if (!e->row_on[a]) { /* switched off near a rank change: λ = μ = 0 */
      Flam[a] = lam[a];
      Fmu[a] = mu[a];
      continue;
    }
    for (int side = 0; side < 2; side++) {
      int b = side ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      int o = m->body_vadr[b], nb = m->body_particle[b] ? 3 : 6;
      for (int k = 0; k < nb; k++) {
        double c = J[6 * side + k];
        vel += c * v[o + k];
        Fv[o + k] -= c * lam[a];
        tmu[o + k] += c * mu[a];
      }
    }
    Flam[a] = vel;
    Fmu[a] = e->phi[a];
  }
  for (int b = 0; b < m->nbody; b++) {
    int oq = m->body_qadr[b], ov = m->body_vadr[b];
    double mass = m->body_mass[b];
    for (int i = 0; i < 3; i++) {
      Fq[oq + i] = qp[oq + i] - v[ov + i] - tmu[ov + i];
      Fv[ov + i] += mass * vp[ov + i];
    }
    if (m->body_particle[b]) continue;
    const double *p = q + oq + 3, *w = v + ov + 3;
    double G[12], Iwd[3], g[3];
    ks_quat_gmat(G, p);
    double muq = mu[m->nrow_active + m->body_quatrow[b]];
    for (int i = 0; i < 4; i++) {
      double kin = 0, stab = 0;
      for (int k = 0; k < 3; k++) {
        kin += G[4 * k + i] * w[k];
        stab += G[4 * k + i] * tmu[ov + 3 + k];
      }
      Fq[oq + 3 + i] = qp[oq + 3 + i] - 0.5 * kin - 2 * stab - 2 * p[i] * muq;
    }
    ks_mat3_mulvec(Iwd, m->body_inertia + 9 * b, vp + ov + 3);
    gyroscopic(m, b, w, g);
    for (int i = 0; i < 3; i++) Fv[ov + 3 + i] += Iwd[i] + g[i];
    Fmu[m->nrow_active + m->body_quatrow[b]] =
        p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3] - 1;
  }
}

/* Kinetic and potential energy. */
void ks_maximal_energy(ks_maximal *e, const double *q, const double *v, double *kinetic,
                       double *potential) {
  const ks_model *m = e->m;
  ks_maximal_kinematics(e, q, v);
  double T = 0, V = 0;
  for (int b = 0; b < m->nbody; b++) {
    const double *vb = v + m->body_vadr[b];
    T += 0.5 * m->body_mass[b] * ks_vec3_dot(vb, vb);
    V -= m->body_mass[b] * ks_vec3_dot(m->gravity, q + m->body_qadr[b]);
    if (!m->body_particle[b]) {
      double Iw[3];
      ks_mat3_mulvec(Iw, m->body_inertia + 9 * b, vb + 3);
      T += 0.5 * ks_vec3_dot(vb + 3, Iw);
    }
  }
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] != KS_FORCE_SPRING) continue;
    double x1[3], x2[3], d[3];
    ks_body_point(e->xpos, e->xmat, m->force_body[2 * k], m->force_point + 6 * k, x1);
    ks_body_point(e->xpos, e->xmat, m->force_body[2 * k + 1], m->force_point + 6 * k + 3, x2);
    ks_vec3_sub(d, x2, x1);
    double ext = ks_vec3_norm(d) - m->force_spring[3 * k + 2];
    V += 0.5 * m->force_spring[3 * k] * ext * ext;
  }
  *kinetic = T;
  *potential = V;
}

/* Largest position and velocity violation over all rows. */
void ks_maximal_violation(ks_maximal *e, const double *q, const double *v, double *pos, double *vel) {
  const ks_model *m = e->m;
  ks_maximal_kinematics(e, q, v);
  double P = 0, V = 0;
  for (int r = 0; r < m->nrow; r++) {
    double phi, Jp[6], Jc[6];
    ks_row_eval(m, r, e->xpos, e->xmat, &phi, Jp, Jc);
    int j = m->row_joint[r];
    double scale = m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
    double jv = 0;
    for (int side = 0; side < 2; side++) {
      int b = side ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      int nb = m->body_particle[b] ? 3 : 6;
      for (int k = 0; k < nb; k++) jv += (side ? Jc : Jp)[k] * v[m->body_vadr[b] + k];
    }
    if (fabs(phi) * scale > P) P = fabs(phi) * scale;
    if (fabs(jv) * scale > V) V = fabs(jv) * scale;
  }
  *pos = P;
  *vel = V;
}
