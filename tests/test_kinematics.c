/* Maximal-coordinate kinematics (lib/src kinematics.c) against finite
 * differences of positions along a motion. A hand-built model: a rigid
 * parent body (or the ground), a rigid child body placed by one joint of
 * each type with tilted, offset frames on both sides, and a particle. The
 * parent and the joint coordinates follow smooth paths (angles past π, a
 * spherical quaternion path), the child's maximal pose follows from them;
 * the maximal speeds and their derivatives come from fourth-order central
 * differences of the maximal positions. Checked:
 *   body poses, twists, frames against the path; point velocities and
 *   accelerations, world angular velocity and acceleration (ks_point_velocity,
 *   ks_point_motion) against differences of ks_body_point along the motion;
 *   ks_joint_state's coordinates against the path (angles continued past π
 *   through prev, quaternion sign from prev) and its rates against the path's
 *   analytic rates; ks_joint_relative_twist against differences of
 *   ks_joint_relative_pose; ks_joint_rates_accels' rates and accelerations
 *   against the analytic rates and their differences. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "kinematics.h"
#include "spatial.h"
#include "testutil.h"

#define H 1e-3 /* difference step (s) */

static double maxdiff(const double *a, const double *b, int n) {
  double d = 0;
  for (int i = 0; i < n; i++) d = fmax(d, fabs(a[i] - b[i]));
  return d;
}

/* Fourth-order central first and second differences of f (n values) at
 * stencil points f[k] = f(t + (k - 2) h), k = 0..4. */
static void d1(const double f[5][17], int n, double h, double *out) {
  for (int i = 0; i < n; i++) out[i] = (f[0][i] - 8 * f[1][i] + 8 * f[3][i] - f[4][i]) / (12 * h);
}
static void d2(const double f[5][17], int n, double h, double *out) {
  for (int i = 0; i < n; i++) out[i] = (-f[0][i] + 16 * f[1][i] - 30 * f[2][i] + 16 * f[3][i] - f[4][i]) / (12 * h * h);
}

/* a + b t + c sin(w t) and its rate. */
static double path(double t, double a, double b, double c, double w, double *rate) {
  if (rate) *rate = b + c * w * cos(w * t);
  return a + b * t + c * sin(w * t);
}

static void axis_quat(double q[4], double x, double y, double z, double angle) {
  double a[3] = {x, y, z};
  double n = ks_vec3_norm(a);
  ks_vec3_scale(a, a, 1 / n);
  ks_quat_from_axis_angle(q, a, angle);
}

/* A quaternion path Q0 ⊗ E(a, φ1) ⊗ E(b, φ2) and its body-axes angular velocity. */
static void quat_path(double t, double q[4], double w[3]) {
  static const double a[3] = {0.6, 0.0, 0.8}, b[3] = {0.0, 1.0, 0.0};
  double Q0[4], E1[4], E2[4], t1[4], r1, r2;
  axis_quat(Q0, 1, 2, -1, 0.7);
  double f1 = path(t, 0.4, 1.1, 0.3, 2.0, &r1), f2 = path(t, -0.2, 0.6, 0.5, 3.0, &r2);
  ks_quat_from_axis_angle(E1, a, f1);
  ks_quat_from_axis_angle(E2, b, f2);
  ks_quat_mul(t1, Q0, E1);
  ks_quat_mul(q, t1, E2);
  if (w) { /* R(E2)ᵀ a φ̇1 + b φ̇2 */
    double R2[9], ra[3];
    ks_quat_to_mat(R2, E2);
    ks_mat3_tmulvec(ra, R2, a);
    for (int i = 0; i < 3; i++) w[i] = ra[i] * r1 + b[i] * r2;
  }
}

/* Joint coordinates qj and analytic rates uj of each type at time t. */
static void joint_path(int type, double t, double *qj, double *uj) {
  double r[3];
  switch (type) {
    case KS_JOINT_REVOLUTE: qj[0] = path(t, 2.5, 1.5, 0.4, 2.0, &uj[0]); break; /* past π at t ≈ 0.4 */
    case KS_JOINT_PRISMATIC: qj[0] = path(t, 0.3, -0.4, 0.2, 5.0, &uj[0]); break;
    case KS_JOINT_SPHERICAL: quat_path(t, qj, uj); break;
    case KS_JOINT_UNIVERSAL:
      qj[0] = path(t, 2.8, 1.0, 0.3, 2.0, &uj[0]);
      qj[1] = path(t, -0.5, 0.8, 0.4, 3.0, &uj[1]);
      break;
    case KS_JOINT_CYLINDRICAL:
      qj[0] = path(t, -0.2, 0.3, 0.1, 4.0, &uj[0]);
      qj[1] = path(t, -2.9, -1.2, 0.2, 1.0, &uj[1]); /* past -π */
      break;
    case KS_JOINT_PLANAR:
      qj[0] = path(t, 0.1, 0.2, 0.3, 1.0, &uj[0]);
      qj[1] = path(t, -0.3, 0.5, 0.1, 2.0, &uj[1]);
      qj[2] = path(t, 3.0, 0.9, 0.2, 3.0, &uj[2]);
      break;
    case KS_JOINT_FREE:
      qj[0] = path(t, 0.5, 0.1, 0.2, 2.0, &r[0]);
      qj[1] = path(t, -0.1, 0.4, 0.3, 1.5, &r[1]);
      qj[2] = path(t, 0.2, -0.3, 0.1, 3.0, &r[2]);
      memcpy(uj, r, sizeof r);
      quat_path(t, qj + 3, uj + 3);
      break;
    default: break;
  }
}

/* The quaternion of the joint's relative rotation for coordinates qj. */
static void joint_quat(int type, const double *qj, double q[4]) {
  double a[4], b[4];
  switch (type) {
    case KS_JOINT_REVOLUTE: axis_quat(q, 0, 0, 1, qj[0]); break;
    case KS_JOINT_SPHERICAL: memcpy(q, qj, 4 * sizeof(double)); break;
    case KS_JOINT_UNIVERSAL:
      axis_quat(a, 0, 0, 1, qj[0]);
      axis_quat(b, 1, 0, 0, qj[1]);
      ks_quat_mul(q, a, b);
      break;
    case KS_JOINT_CYLINDRICAL: axis_quat(q, 0, 0, 1, qj[1]); break;
    case KS_JOINT_PLANAR: axis_quat(q, 0, 0, 1, qj[2]); break;
    case KS_JOINT_FREE: memcpy(q, qj + 3, 4 * sizeof(double)); break;
    default: q[0] = 1; q[1] = q[2] = q[3] = 0; break;
  }
}

static double joint_offset(int type, const double *qj, double p[3]) {
  p[0] = p[1] = p[2] = 0;
  if (type == KS_JOINT_PRISMATIC) p[2] = qj[0];
  if (type == KS_JOINT_CYLINDRICAL) p[2] = qj[0];
  if (type == KS_JOINT_PLANAR) { p[0] = qj[0]; p[1] = qj[1]; }
  if (type == KS_JOINT_FREE) memcpy(p, qj, 3 * sizeof(double));
  return 0;
}

/* The test model: bodies 0 (rigid), 1 (rigid, the joint's child), 2 (particle). */
typedef struct {
  ks_model m;
  int qadr[3], vadr[3], particle[3];
  int type, parent, child, nq, nu;
  double ppos[3], prot[9], cpos[3], crot[9], qP[4], qC[4];
} kmodel;

static void kmodel_init(kmodel *k, int type, int parent) {
  memset(k, 0, sizeof *k);
  static const int nq[KS_JOINT_NTYPES] = {1, 1, 4, 2, 2, 3, 0, 7, 0}, nu[KS_JOINT_NTYPES] = {1, 1, 3, 2, 2, 3, 0, 6, 0};
  k->qadr[0] = 0; k->qadr[1] = 7; k->qadr[2] = 14;
  k->vadr[0] = 0; k->vadr[1] = 6; k->vadr[2] = 12;
  k->particle[2] = 1;
  k->type = type;
  k->parent = parent;
  k->child = 1;
  k->nq = nq[type];
  k->nu = nu[type];
  const double pp[3] = {0.3, -0.2, 0.5}, cp[3] = {-0.4, 0.1, 0.25};
  memcpy(k->ppos, pp, sizeof pp);
  memcpy(k->cpos, cp, sizeof cp);
  axis_quat(k->qP, 1, -1, 2, 0.9);
  axis_quat(k->qC, -2, 1, 1, -0.6);
  ks_quat_to_mat(k->prot, k->qP);
  ks_quat_to_mat(k->crot, k->qC);
  ks_model *m = &k->m;
  m->nbody = 3;
  m->njoint = 1;
  m->nq = 17;
  m->nv = 15;
  m->body_qadr = k->qadr;
  m->body_vadr = k->vadr;
  m->body_particle = k->particle;
  m->joint_type = &k->type;
  m->joint_parent = &k->parent;
  m->joint_child = &k->child;
  m->joint_ppos = k->ppos;
  m->joint_prot = k->prot;
  m->joint_cpos = k->cpos;
  m->joint_crot = k->crot;
  m->joint_nq = &k->nq;
  m->joint_nu = &k->nu;
}

/* The maximal coordinates (17) at time t; qj (joint coordinates) too. */
static void maximal_at(const kmodel *k, double t, double *q, double *qj) {
  double uj[7], q0[4], E1[4], E2[4], tmp[4], tmp2[4];
  /* parent body 0 */
  q[0] = path(t, 0.1, 0.5, 0.2, 2.0, NULL);
  q[1] = path(t, -0.3, 0.2, 0.3, 1.0, NULL);
  q[2] = path(t, 0.7, -0.6, 0.1, 3.0, NULL);
  axis_quat(q0, 0.3, -0.5, 1, 0.4);
  axis_quat(E1, 1, 0.2, 0, path(t, 0.2, 0.8, 0.3, 2.5, NULL));
  axis_quat(E2, 0, 1, 1, path(t, -0.1, -0.5, 0.2, 1.5, NULL));
  ks_quat_mul(tmp, q0, E1);
  ks_quat_mul(q + 3, tmp, E2);
  /* child body 1: F_C = F_P R_rel, p_C = p_P + F_P p_rel; R_1 = F_C crotᵀ, r_1 = p_C - R_1 cpos */
  joint_path(k->type, t, qj, uj);
  double qa[4] = {1, 0, 0, 0}, ra[3] = {0, 0, 0}, Ra[9], qrel[4], prel[3], pP[3], FP[9], off[3], qc[4], q1[4], R1[9];
  if (k->parent >= 0) {
    memcpy(qa, q + 3, sizeof qa);
    memcpy(ra, q, sizeof ra);
  }
  ks_quat_to_mat(Ra, qa);
  ks_mat3_mulvec(off, Ra, k->ppos);
  ks_vec3_add(pP, ra, off);
  ks_mat3_mul(FP, Ra, k->prot);
  joint_quat(k->type, qj, qrel);
  joint_offset(k->type, qj, prel);
  ks_quat_mul(tmp, qa, k->qP);
  ks_quat_mul(tmp2, tmp, qrel);
  ks_quat_conj(qc, k->qC);
  ks_quat_mul(q1, tmp2, qc);
  ks_quat_normalize(q1);
  ks_quat_to_mat(R1, q1);
  double pC[3];
  ks_mat3_mulvec(off, FP, prel);
  ks_vec3_add(pC, pP, off);
  ks_mat3_mulvec(off, R1, k->cpos);
  ks_vec3_sub(q + 7, pC, off);
  memcpy(q + 10, q1, sizeof q1);
  /* particle */
  q[14] = path(t, 1.0, 0.3, 0.2, 2.0, NULL);
  q[15] = path(t, 0.0, -0.7, 0.4, 1.0, NULL);
  q[16] = path(t, -1.0, 0.2, 0.1, 4.0, NULL);
}

/* Maximal coordinates, speeds and speed derivatives at t by differences. */
static void state_at(const kmodel *k, double t, double *q, double *v, double *vd, double *qj) {
  double Q[5][17], D1[17], D2[17], tmp[7];
  for (int s = 0; s < 5; s++) maximal_at(k, t + (s - 2) * H, Q[s], tmp);
  maximal_at(k, t, q, qj);
  d1(Q, 17, H, D1);
  d2(Q, 17, H, D2);
  for (int b = 0; b < 3; b++) {
    const int qa = k->qadr[b], va = k->vadr[b];
    memcpy(v + va, D1 + qa, 3 * sizeof(double));
    memcpy(vd + va, D2 + qa, 3 * sizeof(double));
    if (k->particle[b]) continue;
    double G[12];
    ks_quat_gmat(G, q + qa + 3); /* ω = 2 G ṗ, ω̇ = 2 G p̈ (G(ṗ) ṗ = 0) */
    for (int r = 0; r < 3; r++) {
      v[va + 3 + r] = vd[va + 3 + r] = 0;
      for (int c = 0; c < 4; c++) {
        v[va + 3 + r] += 2 * G[4 * r + c] * D1[qa + 3 + c];
        vd[va + 3 + r] += 2 * G[4 * r + c] * D2[qa + 3 + c];
      }
    }
  }
}

static const char *tname(int type) {
  static const char *n[] = {"revolute", "prismatic", "spherical", "universal", "cylindrical", "planar", "fixed", "free", "distance"};
  return n[type];
}

/* Bodies: poses, twists, point motion against differences of body points. */
static void check_bodies(const kmodel *k, double t) {
  const ks_model *m = &k->m;
  double q[17], v[15], vd[15], qj[7];
  state_at(k, t, q, v, vd, qj);
  const double s[3] = {0.2, -0.35, 0.15};
  for (int b = -1; b < 3; b++) {
    double X[5][17], W[5][17], vfd[3], afd[3], alfd[3];
    for (int st = 0; st < 5; st++) {
      double qs[17], vs[15], vds[15], xpos[9], xmat[27], tmp[7], r[3], R[9], vel[3];
      state_at(k, t + (st - 2) * H, qs, vs, vds, tmp);
      ks_body_poses(m, qs, xpos, xmat);
      ks_body_point(xpos, xmat, b, s, X[st]);
      ks_body_twist(m, qs, vs, b, vel, W[st]);
      (void)r; (void)R;
    }
    d1(X, 3, H, vfd);
    d2(X, 3, H, afd);
    d1(W, 3, H, alfd);
    double r[3], R[9], vel[3], omw[3], pv[3], p[3], pvel[3], pacc[3], pomw[3], palw[3];
    ks_body_pose(m, q, b, r, R);
    if (b < 0) {
      const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, z[3] = {0, 0, 0};
      CHECK(maxdiff(R, I, 9) == 0 && maxdiff(r, z, 3) == 0, "ground pose");
    } else if (k->particle[b]) {
      const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      CHECK(maxdiff(R, I, 9) == 0 && maxdiff(r, q + k->qadr[b], 3) == 0, "particle pose");
    } else {
      double Rq[9];
      ks_quat_to_mat(Rq, q + k->qadr[b] + 3);
      CHECK(maxdiff(R, Rq, 9) == 0 && maxdiff(r, q + k->qadr[b], 3) == 0, "body %d pose", b);
    }
    ks_body_twist(m, q, v, b, vel, omw);
    ks_point_velocity(m, q, v, b, s, pv);
    ks_point_motion(m, q, v, vd, b, s, p, pvel, pacc, pomw, palw);
    double x[3], xpos[9], xmat[27];
    ks_body_poses(m, q, xpos, xmat);
    ks_body_point(xpos, xmat, b, s, x);
    CHECK(maxdiff(p, x, 3) < 1e-15, "%s t %g body %d: ks_point_motion position %g", tname(k->type), t, b, maxdiff(p, x, 3));
    CHECK(maxdiff(pv, vfd, 3) < 1e-9, "%s t %g body %d: point velocity vs differences: %g", tname(k->type), t, b,
          maxdiff(pv, vfd, 3));
    CHECK(maxdiff(pvel, vfd, 3) < 1e-9, "%s t %g body %d: ks_point_motion velocity: %g", tname(k->type), t, b,
          maxdiff(pvel, vfd, 3));
    CHECK(maxdiff(pacc, afd, 3) < 1e-7, "%s t %g body %d: point acceleration vs differences: %g", tname(k->type), t,
          b, maxdiff(pacc, afd, 3));
    CHECK(maxdiff(pomw, omw, 3) < 1e-15, "%s t %g body %d: ω world", tname(k->type), t, b);
    CHECK(maxdiff(palw, alfd, 3) < 1e-7, "%s t %g body %d: α world vs differences of ω: %g", tname(k->type), t, b,
          maxdiff(palw, alfd, 3));
    if (b >= 0 && !k->particle[b]) { /* ω world = R ω body, and against R's differences: Ṙ Rᵀ = [ω]x */
      double Rs[5][17], dR[17], S[9];
      for (int st = 0; st < 5; st++) {
        double qs[17], tmp[7], rr[3];
        maximal_at(k, t + (st - 2) * H, qs, tmp);
        ks_body_pose(m, qs, b, rr, Rs[st]);
      }
      d1(Rs, 9, H, dR);
      for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
          S[3 * i + j] = 0;
          for (int c = 0; c < 3; c++) S[3 * i + j] += dR[3 * i + c] * R[3 * j + c];
        }
      double w[3] = {S[7], S[2], S[3]};
      CHECK(maxdiff(w, omw, 3) < 1e-9, "%s t %g body %d: ω world vs Ṙ Rᵀ: %g", tname(k->type), t, b, maxdiff(w, omw, 3));
    }
  }
}

/* The joint: frames, coordinates and rates, relative twist, accelerations. */
static void check_joint(const kmodel *k, double t) {
  const ks_model *m = &k->m;
  const int type = k->type, nq = k->nq, nu = k->nu;
  const char *tn = tname(type);
  double q[17], v[15], vd[15], qj[7], uj[7], xpos[9], xmat[27];
  state_at(k, t, q, v, vd, qj);
  joint_path(type, t, qj, uj);
  ks_body_poses(m, q, xpos, xmat);

  /* frames: the child frame is the parent frame moved by the joint */
  double pP[3], FP[9], pC[3], FC[9], prel[3], Rrel[9], want[9], off[3];
  ks_joint_frame(m, 0, 0, xpos, xmat, pP, FP);
  ks_joint_frame(m, 0, 1, xpos, xmat, pC, FC);
  ks_joint_relative_pose(type, qj, prel, Rrel);
  ks_mat3_mul(want, FP, Rrel);
  CHECK(maxdiff(FC, want, 9) < 1e-14, "%s t %g: child frame axes F_P R_rel: %g", tn, t, maxdiff(FC, want, 9));
  ks_mat3_mulvec(off, FP, prel);
  ks_vec3_add(off, off, pP);
  CHECK(maxdiff(pC, off, 3) < 1e-14, "%s t %g: child frame origin: %g", tn, t, maxdiff(pC, off, 3));
  if (k->parent < 0)
    CHECK(maxdiff(pP, k->ppos, 3) == 0 && maxdiff(FP, k->prot, 9) == 0, "%s: ground frame", tn);

  /* coordinates and rates read back */
  double gq[7], gu[7], gq0[7], ga[7];
  ks_joint_state(m, 0, q, v, qj, gq, gu);
  CHECK(maxdiff(gq, qj, nq) < 1e-13, "%s t %g: coordinates with prev: %g", tn, t, maxdiff(gq, qj, nq));
  CHECK(maxdiff(gu, uj, nu) < 1e-9, "%s t %g: rates: %g", tn, t, maxdiff(gu, uj, nu));
  ks_joint_state(m, 0, q, v, NULL, gq0, NULL);
  for (int i = 0; i < nq; i++) {
    int quat = (type == KS_JOINT_SPHERICAL) || (type == KS_JOINT_FREE && i >= 3);
    double d = gq0[i] - qj[i];
    if (quat) { /* w >= 0 without prev */
      int qi = type == KS_JOINT_FREE ? 3 : 0;
      double sgn = qj[qi] < 0 ? -1 : 1;
      d = gq0[i] - sgn * qj[i];
    } else if (type == KS_JOINT_REVOLUTE || (type == KS_JOINT_UNIVERSAL) || (type == KS_JOINT_CYLINDRICAL && i == 1) ||
               (type == KS_JOINT_PLANAR && i == 2)) { /* an angle: in (-π, π] */
      CHECK(gq0[i] > -KS_PI - 1e-12 && gq0[i] <= KS_PI + 1e-12, "%s: angle %g outside (-π, π]", tn, gq0[i]);
      d = remainder(d, 2 * KS_PI);
    }
    CHECK(fabs(d) < 1e-13, "%s t %g: coordinate %d without prev %.15g, path %.15g", tn, t, i, gq0[i], qj[i]);
  }
  if (type == KS_JOINT_SPHERICAL) { /* prev of the opposite sign: -q */
    double neg[4] = {-qj[0], -qj[1], -qj[2], -qj[3]}, gn[4];
    ks_joint_state(m, 0, q, v, neg, gn, NULL);
    CHECK(maxdiff(gn, neg, 4) < 1e-13, "spherical: sign from prev");
  }

  /* relative twist against differences of the relative pose along the path */
  double P[5][17], Rr[5][17], vfd[3], dR[17], vr[3], wr[3];
  for (int st = 0; st < 5; st++) {
    double qs[7], us[7];
    joint_path(type, t + (st - 2) * H, qs, us);
    ks_joint_relative_pose(type, qs, P[st], Rr[st]);
  }
  d1(P, 3, H, vfd);
  d1(Rr, 9, H, dR);
  double S[9]; /* Ṙ Rᵀ = [w_rel]x */
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      S[3 * i + j] = 0;
      for (int c = 0; c < 3; c++) S[3 * i + j] += dR[3 * i + c] * Rrel[3 * j + c];
    }
  double wfd[3] = {S[7], S[2], S[3]};
  ks_joint_relative_twist(type, qj, uj, vr, wr);
  CHECK(maxdiff(vr, vfd, 3) < 1e-9, "%s t %g: relative velocity vs differences: %g", tn, t, maxdiff(vr, vfd, 3));
  CHECK(maxdiff(wr, wfd, 3) < 1e-9, "%s t %g: relative ω vs differences: %g", tn, t, maxdiff(wr, wfd, 3));

  /* rates and accelerations: accelerations against differences of the path's rates */
  double U[5][17], afd[7];
  for (int st = 0; st < 5; st++) {
    double qs[7];
    joint_path(type, t + (st - 2) * H, qs, U[st]);
  }
  d1(U, nu, H, afd);
  ks_joint_rates_accels(m, 0, q, v, vd, gu, ga);
  CHECK(maxdiff(gu, uj, nu) < 1e-9, "%s t %g: rates (rates_accels): %g", tn, t, maxdiff(gu, uj, nu));
  CHECK(maxdiff(ga, afd, nu) < 1e-7, "%s t %g: accelerations vs differences: %g", tn, t, maxdiff(ga, afd, nu));
}

int main(void) {
  const int types[] = {KS_JOINT_REVOLUTE, KS_JOINT_PRISMATIC, KS_JOINT_SPHERICAL, KS_JOINT_UNIVERSAL,
                       KS_JOINT_CYLINDRICAL, KS_JOINT_PLANAR, KS_JOINT_FREE};
  const double times[] = {0.0, 0.37, 1.3};
  for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
    for (int parent = -1; parent <= 0; parent++) {
      kmodel k;
      kmodel_init(&k, types[i], parent);
      for (int n = 0; n < 3; n++) {
        if (i == 0 && parent == 0) check_bodies(&k, times[n]);
        check_joint(&k, times[n]);
      }
    }
  return tu_result("kinematics");
}
