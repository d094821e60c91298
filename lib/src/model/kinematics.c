/* Rigid-body and joint kinematics in maximal coordinates. */
#include "model/kinematics.h"

#include <math.h>
#include <string.h>

#include "base/spatial.h"

static const double identity9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

/* Rotation about z by a (row-major). */
static void rot_z(double R[9], double a) {
  double c = cos(a), s = sin(a);
  double Rz[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
  memcpy(R, Rz, sizeof Rz);
}

/* Rotation about x by a (row-major). */
static void rot_x(double R[9], double a) {
  double c = cos(a), s = sin(a);
  double Rx[9] = {1, 0, 0, 0, c, -s, 0, s, c};
  memcpy(R, Rx, sizeof Rx);
}

/* World pose of body b from q. */
void ks_body_pose(const ks_model *m, const double *q, int b, double r[3], double R[9]) {
  if (b < 0) {
    r[0] = r[1] = r[2] = 0;
    memcpy(R, identity9, sizeof identity9);
    return;
  }
  const double *qb = q + m->body_qadr[b];
  memcpy(r, qb, 3 * sizeof(double));
  if (m->body_particle[b])
    memcpy(R, identity9, sizeof identity9);
  else
    ks_quat_to_mat(R, qb + 3);
}

/* World velocity of body b: mass-centre velocity and angular velocity (world). */
void ks_body_twist(const ks_model *m, const double *q, const double *v, int b, double vel[3],
                   double omw[3]) {
  if (b < 0) {
    vel[0] = vel[1] = vel[2] = 0;
    omw[0] = omw[1] = omw[2] = 0;
    return;
  }
  const double *vb = v + m->body_vadr[b];
  memcpy(vel, vb, 3 * sizeof(double));
  if (m->body_particle[b]) {
    omw[0] = omw[1] = omw[2] = 0;
  } else {
    double r[3], R[9];
    ks_body_pose(m, q, b, r, R);
    ks_mat3_mulvec(omw, R, vb + 3);
  }
}

/* World position of a point on body b. */
void ks_body_point(const double *xpos, const double *xmat, int b, const double s[3], double x[3]) {
  if (b < 0) {
    memcpy(x, s, 3 * sizeof(double));
    return;
  }
  ks_mat3_mulvec(x, xmat + 9 * b, s);
  ks_vec3_add(x, x, xpos + 3 * b);
}

/* Poses of all bodies. */
void ks_body_poses(const ks_model *m, const double *q, double *xpos, double *xmat) {
  for (int b = 0; b < m->nbody; b++) ks_body_pose(m, q, b, xpos + 3 * b, xmat + 9 * b);
}

/* Side (0 parent, 1 child) of joint j: its body (-1 the ground), the frame's
 * origin s and axes Rs in that body. */
static int joint_side(const ks_model *m, int j, int side, const double **s, const double **Rs) {
  *s = side ? m->joint_cpos + 3 * j : m->joint_ppos + 3 * j;
  *Rs = side ? m->joint_crot + 9 * j : m->joint_prot + 9 * j;
  return side ? m->joint_child[j] : m->joint_parent[j];
}

/* World pose p, F of the frame at origin s, axes Rs on a body at pose r, R. */
static void frame_on_body(const double r[3], const double R[9], const double s[3], const double Rs[9],
                          double p[3], double F[9]) {
  double off[3];
  ks_mat3_mulvec(off, R, s);
  ks_vec3_add(p, r, off);
  ks_mat3_mul(F, R, Rs);
}

/* World pose of a joint frame (side 0 parent, 1 child). */
void ks_joint_frame(const ks_model *m, int j, int side, const double *xpos, const double *xmat,
                    double p[3], double F[9]) {
  const double *s, *Rs;
  int b = joint_side(m, j, side, &s, &Rs);
  if (b < 0) {
    memcpy(p, s, 3 * sizeof(double));
    memcpy(F, Rs, 9 * sizeof(double));
    return;
  }
  frame_on_body(xpos + 3 * b, xmat + 9 * b, s, Rs, p, F);
}

/* World pose of a joint frame from the coordinates q. */
void ks_joint_frame_q(const ks_model *m, const double *q, int j, int side, double p[3], double F[9]) {
  const double *s, *Rs;
  int b = joint_side(m, j, side, &s, &Rs);
  double r[3], R[9];
  ks_body_pose(m, q, b, r, R);
  frame_on_body(r, R, s, Rs, p, F);
}

/* World velocity of a joint frame's origin and its body's angular velocity. */
void ks_joint_frame_twist(const ks_model *m, const double *q, const double *v, int j, int side,
                          double vel[3], double omw[3]) {
  const double *s, *Rs;
  int b = joint_side(m, j, side, &s, &Rs);
  double vb[3];
  ks_point_velocity(m, q, v, b, s, vel);
  ks_body_twist(m, q, v, b, vb, omw);
}

/* Child frame relative to the parent frame for coordinates qj. */
void ks_joint_relative_pose(int type, const double *qj, double p_rel[3], double R_rel[9]) {
  p_rel[0] = p_rel[1] = p_rel[2] = 0;
  memcpy(R_rel, identity9, sizeof identity9);
  switch (type) {
    case KS_JOINT_REVOLUTE: rot_z(R_rel, qj[0]); break;
    case KS_JOINT_PRISMATIC: p_rel[2] = qj[0]; break;
    case KS_JOINT_SPHERICAL: ks_quat_to_mat(R_rel, qj); break;
    case KS_JOINT_UNIVERSAL: {
      double A[9], B[9];
      rot_z(A, qj[0]);
      rot_x(B, qj[1]);
      ks_mat3_mul(R_rel, A, B);
      break;
    }
    case KS_JOINT_CYLINDRICAL: p_rel[2] = qj[0]; rot_z(R_rel, qj[1]); break;
    case KS_JOINT_PLANAR: p_rel[0] = qj[0]; p_rel[1] = qj[1]; rot_z(R_rel, qj[2]); break;
    case KS_JOINT_FREE:
      memcpy(p_rel, qj, 3 * sizeof(double));
      ks_quat_to_mat(R_rel, qj + 3);
      break;
    default: break; /* fixed, distance: frames coincide / no coordinates */
  }
}

/* Relative twist (parent-frame axes) for coordinates qj and rates uj. */
void ks_joint_relative_twist(int type, const double *qj, const double *uj, double v_rel[3],
                             double w_rel[3]) {
  v_rel[0] = v_rel[1] = v_rel[2] = 0;
  w_rel[0] = w_rel[1] = w_rel[2] = 0;
  switch (type) {
    case KS_JOINT_REVOLUTE: w_rel[2] = uj[0]; break;
    case KS_JOINT_PRISMATIC: v_rel[2] = uj[0]; break;
    case KS_JOINT_SPHERICAL: ks_quat_rotate(w_rel, qj, uj); break;
    case KS_JOINT_UNIVERSAL:
      w_rel[0] = uj[1] * cos(qj[0]);
      w_rel[1] = uj[1] * sin(qj[0]);
      w_rel[2] = uj[0];
      break;
    case KS_JOINT_CYLINDRICAL: v_rel[2] = uj[0]; w_rel[2] = uj[1]; break;
    case KS_JOINT_PLANAR: v_rel[0] = uj[0]; v_rel[1] = uj[1]; w_rel[2] = uj[2]; break;
    case KS_JOINT_FREE:
      memcpy(v_rel, uj, 3 * sizeof(double));
      ks_quat_rotate(w_rel, qj + 3, uj + 3);
      break;
    default: break;
  }
}

/* Angle a shifted by multiples of 2π to lie nearest prev. */
static double unwrap(double a, const double *prev) {
  if (!prev) return a;
  double k = round((*prev - a) / (2 * KS_PI));
  return a + 2 * KS_PI * k;
}

/* Quaternion of R with the sign nearest prev (w >= 0 without prev). */
static void quat_continuous(double q[4], const double R[9], const double *prev) {
  ks_mat_to_quat(q, R);
  if (prev && q[0] * prev[0] + q[1] * prev[1] + q[2] * prev[2] + q[3] * prev[3] < 0)
    for (int i = 0; i < 4; i++) q[i] = -q[i];
}

/* Joint coordinates from the two frame poses. */
void ks_joint_coords_from_frames(int type, const double pP[3], const double FP[9], const double pC[3],
                                 const double FC[9], const double *prev, double *qj) {
  double d[3], p[3], R[9];
  ks_vec3_sub(d, pC, pP);
  ks_mat3_tmulvec(p, FP, d);
  ks_mat3_tmul(R, FP, FC);
  switch (type) {
    case KS_JOINT_REVOLUTE: qj[0] = unwrap(atan2(R[3], R[0]), prev); break;
    case KS_JOINT_PRISMATIC: qj[0] = p[2]; break;
    case KS_JOINT_SPHERICAL: quat_continuous(qj, R, prev); break;
    case KS_JOINT_UNIVERSAL:
      qj[0] = unwrap(atan2(R[3], R[0]), prev);
      qj[1] = unwrap(atan2(R[7], R[8]), prev ? prev + 1 : NULL);
      break;
    case KS_JOINT_CYLINDRICAL:
      qj[0] = p[2];
      qj[1] = unwrap(atan2(R[3], R[0]), prev ? prev + 1 : NULL);
      break;
    case KS_JOINT_PLANAR:
      qj[0] = p[0];
      qj[1] = p[1];
      qj[2] = unwrap(atan2(R[3], R[0]), prev ? prev + 2 : NULL);
      break;
    case KS_JOINT_FREE:
      memcpy(qj, p, 3 * sizeof(double));
      quat_continuous(qj + 3, R, prev ? prev + 3 : NULL);
      break;
    default: break;
  }
}

/* Joint rates from frame poses and twists. */
void ks_joint_rates_from_frames(int type, const double pP[3], const double FP[9], const double vP[3],
                                const double wP[3], const double pC[3], const double FC[9],
                                const double vC[3], const double wC[3], double *uj) {
  double d[3], dd[3], t[3], vrel[3], wrel[3], R[9];
  ks_vec3_sub(d, pC, pP);
  ks_vec3_sub(dd, vC, vP);
  ks_vec3_cross(t, wP, d);
  ks_vec3_sub(dd, dd, t);
  ks_mat3_tmulvec(vrel, FP, dd);
  ks_vec3_sub(t, wC, wP);
  ks_mat3_tmulvec(wrel, FP, t);
  ks_mat3_tmul(R, FP, FC);
  switch (type) {
    case KS_JOINT_REVOLUTE: uj[0] = wrel[2]; break;
    case KS_JOINT_PRISMATIC: uj[0] = vrel[2]; break;
    case KS_JOINT_SPHERICAL: ks_mat3_tmulvec(uj, R, wrel); break;
    case KS_JOINT_UNIVERSAL: {
      double a = atan2(R[3], R[0]);
      uj[0] = wrel[2];
      uj[1] = wrel[0] * cos(a) + wrel[1] * sin(a);
      break;
    }
    case KS_JOINT_CYLINDRICAL: uj[0] = vrel[2]; uj[1] = wrel[2]; break;
    case KS_JOINT_PLANAR: uj[0] = vrel[0]; uj[1] = vrel[1]; uj[2] = wrel[2]; break;
    case KS_JOINT_FREE:
      memcpy(uj, vrel, 3 * sizeof(double));
      ks_mat3_tmulvec(uj + 3, R, wrel);
      break;
    default: break;
  }
}

/* Velocity in world of the point at body-axes offset s on body b. */
void ks_point_velocity(const ks_model *m, const double *q, const double *v, int b, const double s[3],
                       double vel[3]) {
  double r[3], R[9], omw[3], off[3], t[3];
  ks_body_twist(m, q, v, b, vel, omw);
  if (b < 0) return;
  ks_body_pose(m, q, b, r, R);
  ks_mat3_mulvec(off, R, s);
  ks_vec3_cross(t, omw, off);
  ks_vec3_add(vel, vel, t);
}

/* Joint j's coordinates and rates from the maximal state. */
void ks_joint_state(const ks_model *m, int j, const double *q, const double *v, const double *prev,
                    double *qj, double *uj) {
  double pP[3], FP[9], pC[3], FC[9];
  ks_joint_frame_q(m, q, j, 0, pP, FP);
  ks_joint_frame_q(m, q, j, 1, pC, FC);
  ks_joint_coords_from_frames(m->joint_type[j], pP, FP, pC, FC, prev, qj);
  if (uj) {
    double vP[3], wP[3], vC[3], wC[3];
    ks_joint_frame_twist(m, q, v, j, 0, vP, wP);
    ks_joint_frame_twist(m, q, v, j, 1, vC, wC);
    ks_joint_rates_from_frames(m->joint_type[j], pP, FP, vP, wP, pC, FC, vC, wC, uj);
  }
}

/* World position, velocity, acceleration of a body point; body ω and α (world). */
void ks_point_motion(const ks_model *m, const double *q, const double *v, const double *vdot, int b,
                     const double s[3], double p[3], double vel[3], double acc[3], double omw[3],
                     double alw[3]) {
  if (b < 0) {
    memcpy(p, s, 3 * sizeof(double));
    for (int i = 0; i < 3; i++) vel[i] = acc[i] = omw[i] = alw[i] = 0;
    return;
  }
  double r[3], R[9], rho[3], t[3], t2[3];
  ks_body_pose(m, q, b, r, R);
  ks_mat3_mulvec(rho, R, s);
  ks_vec3_add(p, r, rho);
  const double *vb = v + m->body_vadr[b], *ab = vdot + m->body_vadr[b];
  if (m->body_particle[b]) {
    for (int i = 0; i < 3; i++) {
      vel[i] = vb[i];
      acc[i] = ab[i];
      omw[i] = alw[i] = 0;
    }
    return;
  }
  ks_mat3_mulvec(omw, R, vb + 3);
  ks_mat3_mulvec(alw, R, ab + 3);
  ks_vec3_cross(t, omw, rho);
  ks_vec3_add(vel, vb, t);
  ks_vec3_cross(t2, omw, t);
  ks_vec3_cross(t, alw, rho);
  for (int i = 0; i < 3; i++) acc[i] = ab[i] + t[i] + t2[i];
}

/* Joint rates and accelerations from the maximal state and speed derivatives. */
void ks_joint_rates_accels(const ks_model *m, int j, const double *q, const double *v,
                           const double *vdot, double *uj, double *aj) {
  int a = m->joint_parent[j], b = m->joint_child[j];
  double pP[3], vP[3], aP[3], wP[3], alP[3], pC[3], vC[3], aC[3], wC[3], alC[3];
  ks_point_motion(m, q, v, vdot, a, m->joint_ppos + 3 * j, pP, vP, aP, wP, alP);
  ks_point_motion(m, q, v, vdot, b, m->joint_cpos + 3 * j, pC, vC, aC, wC, alC);
  double ra[3], Ra[9], rb[3], Rb[9], FP[9], FC[9], R[9];
  ks_body_pose(m, q, a, ra, Ra);
  ks_body_pose(m, q, b, rb, Rb);
  ks_mat3_mul(FP, Ra, m->joint_prot + 9 * j);
  ks_mat3_mul(FC, Rb, m->joint_crot + 9 * j);
  ks_mat3_tmul(R, FP, FC);
  /* relative motion in world axes, then parent-frame axes */
  double d[3], dd[3], ddd[3], w[3], wd[3], t[3], t2[3];
  ks_vec3_sub(d, pC, pP);
  ks_vec3_sub(dd, vC, vP);
  ks_vec3_sub(ddd, aC, aP);
  ks_vec3_sub(w, wC, wP);
  ks_vec3_sub(wd, alC, alP);
  double vrel_w[3], vreld_w[3], wreld_w[3];
  ks_vec3_cross(t, wP, d);
  ks_vec3_sub(vrel_w, dd, t); /* R_P v_rel */
  /* d/dt(R_P v_rel) = d̈ - α_P×d - ω_P×ḋ ; then R_P v̇_rel = that - ω_P × (R_P v_rel) */
  ks_vec3_cross(t, alP, d);
  ks_vec3_cross(t2, wP, dd);
  for (int i = 0; i < 3; i++) vreld_w[i] = ddd[i] - t[i] - t2[i];
  ks_vec3_cross(t, wP, vrel_w);
  ks_vec3_sub(vreld_w, vreld_w, t);
  ks_vec3_cross(t, wP, w);
  ks_vec3_sub(wreld_w, wd, t); /* R_P ẇ_rel */
  double vrel[3], vreld[3], wrel[3], wreld[3];
  ks_mat3_tmulvec(vrel, FP, vrel_w);
  ks_mat3_tmulvec(vreld, FP, vreld_w);
  ks_mat3_tmulvec(wrel, FP, w);
  ks_mat3_tmulvec(wreld, FP, wreld_w);
  switch (m->joint_type[j]) {
    case KS_JOINT_REVOLUTE: uj[0] = wrel[2]; aj[0] = wreld[2]; break;
    case KS_JOINT_PRISMATIC: uj[0] = vrel[2]; aj[0] = vreld[2]; break;
    case KS_JOINT_SPHERICAL:
      ks_mat3_tmulvec(uj, R, wrel);
      ks_mat3_tmulvec(aj, R, wreld);
      break;
    case KS_JOINT_UNIVERSAL: {
      double ang = atan2(R[3], R[0]), c = cos(ang), s = sin(ang);
      uj[0] = wrel[2];
      aj[0] = wreld[2];
      uj[1] = wrel[0] * c + wrel[1] * s;
      aj[1] = wreld[0] * c + wreld[1] * s + (-wrel[0] * s + wrel[1] * c) * uj[0];
      break;
    }
    case KS_JOINT_CYLINDRICAL:
      uj[0] = vrel[2]; aj[0] = vreld[2];
      uj[1] = wrel[2]; aj[1] = wreld[2];
      break;
    case KS_JOINT_PLANAR:
      uj[0] = vrel[0]; aj[0] = vreld[0];
      uj[1] = vrel[1]; aj[1] = vreld[1];
      uj[2] = wrel[2]; aj[2] = wreld[2];
      break;
    case KS_JOINT_FREE:
      memcpy(uj, vrel, 3 * sizeof(double));
      memcpy(aj, vreld, 3 * sizeof(double));
      ks_mat3_tmulvec(uj + 3, R, wrel);
      ks_mat3_tmulvec(aj + 3, R, wreld);
      break;
    default: break;
  }
}
