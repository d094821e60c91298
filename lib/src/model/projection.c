/* Projection of a state onto the enforced constraints. */
#include "model/projection.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/spatial.h"
#include "kanesim/scene.h"
#include "model/kinematics.h"

/* Largest |φ| over the enforced rows (angular rows times the length scale). */
static double violation(const ks_maximal *e) {
  const ks_model *m = e->m;
  double worst = 0;
  for (int a = 0; a < m->nrow_active; a++) {
    if (!e->row_on[a]) continue;
    double s = m->row_kind[m->active_row[a]] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
    worst = fmax(worst, fabs(e->phi[a]) * s);
  }
  return worst;
}

/* Zero the Jacobian rows that are switched off. */
static void mask_rows(ks_maximal *e) {
  for (int a = 0; a < e->m->nrow_active; a++)
    if (!e->row_on[a]) {
      memset(e->rowJ + 12 * a, 0, 12 * sizeof(double));
      e->phi[a] = 0;
    }
}

/* J v of active row a. */
static double row_velocity(const ks_maximal *e, int a, const double *v) {
  const ks_model *m = e->m;
  int j = m->row_joint[m->active_row[a]];
  double jv = 0;
  for (int t = 0; t < 2; t++) {
    int b = t ? m->joint_child[j] : m->joint_parent[j];
    if (b < 0) continue;
    int nb = m->body_particle[b] ? 3 : 6;
    for (int c = 0; c < nb; c++) jv += e->rowJ[12 * a + 6 * t + c] * v[m->body_vadr[b] + c];
  }
  return jv;
}

/* The attainable |φ|: 1e-13 of the length scale, or where the mechanism
 * reaches far from the origin, 8 ulps of its largest mass-centre coordinate
 * (a rope ladder of 2000 rungs reaches x = 2000 m: φ's round-off there is
 * 2e-13 m, and Gauss-Newton never reached 1e-13). */
static double attainable(const ks_model *m, const double *q) {
  double X = 0;
  for (int b = 0; b < m->nbody; b++)
    for (int c = 0; c < 3; c++) X = fmax(X, fabs(q[m->body_qadr[b] + c]));
  return fmax(1e-13 * m->length_scale, 8 * DBL_EPSILON * X);
}

/* ---- held joints ("hold": true, assembly only) ----
 *
 * A held joint's coordinates are extra equations of the least-change step,
 * not a weight: min |dx|_W subject to J dx = -φ and H dx = -r, where the rows
 * H (one per joint rate) map the body speeds to the joint's rates and r is
 * the held coordinates' distance from q0 (in rate space: rotation vectors for
 * quaternions). A weight would only make the held joint stiff, never keep
 * q0 to round-off, and a weight of 1e12 would ruin the KKT's conditioning;
 * the bordered solve keeps q0 exactly and reuses the KKT factorisation as it
 * is (the pattern of the model's rows, built once): with K z0 = [0; -φ] and
 * K Z = [Hᵀ; 0] (one solve per held rate, each column kept only as its
 * column of S = H Z: h x h, H P Hᵀ for the W-orthogonal projector P onto J's
 * null space) and S λ = H z0 + r, the step is z0 - Z λ = z0 - K⁻¹ [Hᵀ λ; 0]
 * (one more solve). Memory h², time h + 1 solves a step: meant for a few
 * held joints. S singular means the held rates are not free once the loops
 * are closed: the joint whose pivot vanishes is named. */

/* One held rate: joint and component (0..nu-1). */
typedef struct {
  int joint, comp;
} hold_row;

/* Workspace of the held rows. */
typedef struct {
  int nh;          /* held rates */
  hold_row *row;   /* (nh) */
  double *H;       /* (nh x 12) rate rows on the parent's and the child's speeds */
  double *r;       /* (nh) position residual (then the velocity target's) */
  double *S;       /* (nh x nh) */
  double *lam;     /* (nh) */
  double *vt;      /* (nv) unit speeds, zero between uses */
  int bad_joint;   /* a held joint whose rates are not free, -1 */
} hold_work;

/* 1 when component i of joint type t's rates is a rotation. */
static int rate_is_angular(int t, int i) {
  switch (t) {
    case KS_JOINT_PRISMATIC: return 0;
    case KS_JOINT_CYLINDRICAL: return i == 1;
    case KS_JOINT_PLANAR: return i == 2;
    case KS_JOINT_FREE: return i >= 3;
    default: return 1; /* revolute, universal, spherical */
  }
}

/* Free the held rows' workspace. */
static void hold_free(hold_work *h) {
  free(h->row); free(h->H); free(h->r); free(h->S); free(h->lam); free(h->vt);
  memset(h, 0, sizeof *h);
  h->bad_joint = -1;
}

/* List the held rates of m's scene and allocate; 0 or KS_ERR_MEMORY. */
static int hold_init(hold_work *h, const ks_model *m) {
  memset(h, 0, sizeof *h);
  h->bad_joint = -1;
  const ks_scene *s = m->scene;
  for (int j = 0; s && j < m->njoint; j++)
    if (s->joints[j].hold) h->nh += s->joints[j].nu;
  if (!h->nh) return 0;
  size_t nh = (size_t)h->nh, nv = (size_t)m->nv + 1;
  h->row = malloc(nh * sizeof *h->row);
  h->H = calloc(nh * 12, sizeof(double));
  h->r = calloc(nh, sizeof(double));
  h->S = calloc(nh * nh, sizeof(double));
  h->lam = calloc(nh, sizeof(double));
  h->vt = calloc(nv, sizeof(double));
  if (!h->row || !h->H || !h->r || !h->S || !h->lam || !h->vt) {
    hold_free(h);
    return KS_ERR_MEMORY;
  }
  int k = 0;
  for (int j = 0; j < m->njoint; j++)
    if (s->joints[j].hold)
      for (int i = 0; i < s->joints[j].nu; i++) h->row[k++] = (hold_row){j, i};
  return 0;
}

/* 2 vec(conj(a) b) with the sign of a positive scalar part: the rotation
 * vector (small angles) from quaternion a to b, in a's rotated axes. */
static void quat_error(double out[3], const double a[4], const double b[4]) {
  double ac[4] = {a[0], -a[1], -a[2], -a[3]}, e[4];
  ks_quat_mul(e, ac, b);
  double sg = e[0] < 0 ? -2.0 : 2.0;
  for (int i = 0; i < 3; i++) out[i] = sg * e[1 + i];
}

/* The held rows H at q, and r: the position residual (v NULL; rate space,
 * angles times the length scale in *worst) or the velocity target u0 - u(v).
 * Returns the largest scaled |r|. */
static double hold_eval(hold_work *h, const ks_model *m, const double *q, const double *v) {
  const ks_scene *s = m->scene;
  double worst = 0, qj[7], uj[6], err[6];
  for (int k = 0; k < h->nh;) {
    int j = h->row[k].joint, nu = s->joints[j].nu, type = m->joint_type[j];
    const double *q0 = s->joints[j].q0;
    ks_joint_state(m, j, q, v, q0, qj, v ? uj : NULL);
    if (!v) {
      for (int i = 0; i < nu; i++) err[i] = qj[i] - q0[i];
      if (type == KS_JOINT_SPHERICAL) quat_error(err, q0, qj);
      if (type == KS_JOINT_FREE) quat_error(err + 3, q0 + 3, qj + 3);
    } else {
      for (int i = 0; i < nu; i++) err[i] = s->joints[j].u0[i] - uj[i];
    }
    for (int i = 0; i < nu; i++) {
      h->r[k + i] = err[i];
      worst = fmax(worst, fabs(err[i]) * (rate_is_angular(type, i) ? m->length_scale : 1.0));
      memset(h->H + 12 * (k + i), 0, 12 * sizeof(double));
    }
    /* rates are linear in the speeds: one unit speed at a time gives H's columns */
    for (int t = 0; t < 2; t++) {
      int b = t ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      int nb = m->body_particle[b] ? 3 : 6;
      for (int c = 0; c < nb; c++) {
        double *vt = h->vt + m->body_vadr[b] + c;
        *vt = 1;
        ks_joint_state(m, j, q, h->vt, q0, qj, uj);
        *vt = 0;
        for (int i = 0; i < nu; i++) h->H[12 * (k + i) + 6 * t + c] = uj[i];
      }
    }
    k += nu;
  }
  return worst;
}

/* H_k x for the speeds x (nv). */
static double hold_dot(const hold_work *h, const ks_model *m, int k, const double *x) {
  int j = h->row[k].joint;
  double d = 0;
  for (int t = 0; t < 2; t++) {
    int b = t ? m->joint_child[j] : m->joint_parent[j];
    if (b < 0) continue;
    int nb = m->body_particle[b] ? 3 : 6;
    for (int c = 0; c < nb; c++) d += h->H[12 * k + 6 * t + c] * x[m->body_vadr[b] + c];
  }
  return d;
}

/* z += c H_kᵀ (on the speeds of joint k's two bodies). */
static void hold_scatter(const hold_work *h, const ks_model *m, int k, double c, double *z) {
  int j = h->row[k].joint;
  for (int t = 0; t < 2; t++) {
    int b = t ? m->joint_child[j] : m->joint_parent[j];
    if (b < 0) continue;
    int nb = m->body_particle[b] ? 3 : 6;
    for (int i = 0; i < nb; i++) z[m->body_vadr[b] + i] += c * h->H[12 * k + 6 * t + i];
  }
}

/* Bend the step z0 (e->rhs, already K⁻¹ [0; g]) so that H x = target: the
 * bordered solve above (factorisation in e->kkt). target = sg r (position:
 * -r, velocity: +r). 0, KS_ERR_ASSEMBLY with h->bad_joint set, or a solve's error. */
static int hold_border(hold_work *h, ks_maximal *e, double sg) {
  const ks_model *m = e->m;
  int nh = h->nh;
  size_t n = (size_t)m->nv + (size_t)m->nrow_active;
  double *z = malloc(sizeof(double) * (n + 1));
  if (!z) return KS_ERR_MEMORY;
  for (int k = 0; k < nh; k++) h->lam[k] = hold_dot(h, m, k, e->rhs) - sg * h->r[k];
  for (int k = 0; k < nh; k++) { /* column k of S: H K⁻¹ [H_kᵀ; 0] */
    memset(z, 0, sizeof(double) * n);
    hold_scatter(h, m, k, 1.0, z);
    if (ks_kkt_solve(&e->kkt, z)) {
      free(z);
      return KS_ERR_ASSEMBLY;
    }
    for (int l = 0; l < nh; l++) h->S[l * nh + k] = hold_dot(h, m, l, z);
  }
  double L2 = m->length_scale * m->length_scale;
  /* Cholesky of S (symmetric positive semi-definite), a pivot below 1e-10 of
   * |H_k|²_W⁻¹ (the rate's freedom without any loop) marks a held rate that
   * the closures and the other held rates already fix */
  for (int k = 0; k < nh; k++) {
    int j = h->row[k].joint;
    double ref = 0;
    for (int t = 0; t < 2; t++)
      for (int c = 0; c < 6; c++) ref += h->H[12 * k + 6 * t + c] * h->H[12 * k + 6 * t + c] / (c >= 3 ? L2 : 1.0);
    double d = h->S[k * nh + k];
    for (int p = 0; p < k; p++) d -= h->S[k * nh + p] * h->S[k * nh + p];
    if (!(d > 1e-10 * ref)) {
      h->bad_joint = j;
      free(z);
      return KS_ERR_ASSEMBLY;
    }
    d = sqrt(d);
    h->S[k * nh + k] = d;
    for (int i = k + 1; i < nh; i++) {
      double x = h->S[i * nh + k];
      for (int p = 0; p < k; p++) x -= h->S[i * nh + p] * h->S[k * nh + p];
      h->S[i * nh + k] = x / d;
    }
  }
  for (int k = 0; k < nh; k++) { /* L y = w, then Lᵀ λ = y */
    for (int p = 0; p < k; p++) h->lam[k] -= h->S[k * nh + p] * h->lam[p];
    h->lam[k] /= h->S[k * nh + k];
  }
  for (int k = nh - 1; k >= 0; k--) {
    for (int p = k + 1; p < nh; p++) h->lam[k] -= h->S[p * nh + k] * h->lam[p];
    h->lam[k] /= h->S[k * nh + k];
  }
  memset(z, 0, sizeof(double) * n); /* Z λ = K⁻¹ [Hᵀ λ; 0] */
  for (int l = 0; l < nh; l++) hold_scatter(h, m, l, h->lam[l], z);
  int rc = ks_kkt_solve(&e->kkt, z) ? KS_ERR_ASSEMBLY : 0;
  for (int i = 0; !rc && i < m->nv; i++) e->rhs[i] -= z[i];
  free(z);
  return rc;
}

/* Project q and v onto the enforced rows, the held joints (h->nh of them, may be 0) kept. */
static int project(ks_maximal *e, double *q, double *v, hold_work *h) {
  const ks_model *m = e->m;
  const double tol = attainable(m, q);
  int converged = 0, rc;
  for (int it = 0; it < 30; it++) {
    ks_maximal_kinematics(e, q, NULL);
    ks_maximal_rows(e);
    mask_rows(e);
    double held = h->nh ? hold_eval(h, m, q, NULL) : 0.0;
    if (violation(e) <= tol && held <= tol) {
      converged = 1;
      break;
    }
    if (ks_kkt_factor_rows(&e->kkt, m, e->rowJ, KS_KKT_METRIC, e->row_on)) return KS_ERR_ASSEMBLY;
    memset(e->rhs, 0, sizeof(double) * (size_t)m->nv);
    for (int a = 0; a < m->nrow_active; a++) e->rhs[m->nv + a] = -e->phi[a];
    ks_kkt_solve(&e->kkt, e->rhs);
    if (h->nh && (rc = hold_border(h, e, -1.0))) return rc;
    for (int b = 0; b < m->nbody; b++) {
      double *qb = q + m->body_qadr[b];
      const double *dx = e->rhs + m->body_vadr[b];
      ks_vec3_add(qb, qb, dx);
      if (m->body_particle[b]) continue;
      double dq[4] = {1, 0.5 * dx[3], 0.5 * dx[4], 0.5 * dx[5]}, p[4];
      ks_quat_mul(p, qb + 3, dq);
      ks_quat_normalize(p);
      memcpy(qb + 3, p, sizeof p);
    }
  }
  if (!converged) return KS_ERR_ASSEMBLY;
  /* velocities: no change, and no factorisation, where every row's J v is
   * zero within the round-off of the velocities themselves (16 ulps of the
   * largest speed, angular rows times the length scale) — a mechanism at rest,
   * or started on consistent rates whose zeros carry round-off (gen fourbars:
   * cos(π/2) u) — as the minimum-change correction cannot make it smaller */
  double V = 0;
  for (int b = 0; b < m->nbody; b++)
    for (int c = 0; c < (m->body_particle[b] ? 3 : 6); c++)
      V = fmax(V, fabs(v[m->body_vadr[b] + c]) * (c < 3 ? 1.0 : m->length_scale));
  int moving = 0;
  for (int a = 0; a < m->nrow_active; a++) {
    double s = m->row_kind[m->active_row[a]] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
    e->rhs[m->nv + a] = e->row_on[a] ? -row_velocity(e, a, v) : 0.0;
    if (fabs(e->rhs[m->nv + a]) * s > 16 * DBL_EPSILON * V) moving = 1;
  }
  if (h->nh) {
    hold_eval(h, m, q, v); /* r = u0 - u(v) */
    for (int k = 0; k < h->nh; k++)
      if (h->r[k] != 0.0) moving = 1;
  }
  if (!moving) return 0;
  if (ks_kkt_factor_rows(&e->kkt, m, e->rowJ, KS_KKT_METRIC, e->row_on)) return KS_ERR_ASSEMBLY;
  memset(e->rhs, 0, sizeof(double) * (size_t)m->nv);
  ks_kkt_solve(&e->kkt, e->rhs);
  if (h->nh && (rc = hold_border(h, e, 1.0))) return rc;
  for (int i = 0; i < m->nv; i++) v[i] += e->rhs[i];
  return 0;
}

/* Project q and v onto the enforced rows. */
int ks_project_state(ks_maximal *e, double *q, double *v) {
  hold_work h = {0};
  h.bad_joint = -1;
  return project(e, q, v, &h);
}

/* The same keeping the scene's held joints at their q0 / u0. */
int ks_project_state_held(ks_maximal *e, double *q, double *v, int *bad_joint) {
  hold_work h;
  *bad_joint = -1;
  if (hold_init(&h, e->m)) return KS_ERR_MEMORY;
  int rc = project(e, q, v, &h);
  *bad_joint = h.bad_joint;
  hold_free(&h);
  return rc;
}
