/* Projection of a state onto the enforced constraints. */
#include "model/projection.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "base/spatial.h"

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

/* Project q and v onto the enforced rows. */
int ks_project_state(ks_maximal *e, double *q, double *v) {
  const ks_model *m = e->m;
  const double tol = attainable(m, q);
  int converged = 0;
  for (int it = 0; it < 30; it++) {
    ks_maximal_kinematics(e, q, NULL);
    ks_maximal_rows(e);
    mask_rows(e);
    if (violation(e) <= tol) {
      converged = 1;
      break;
    }
    if (ks_kkt_factor_rows(&e->kkt, m, e->rowJ, KS_KKT_METRIC, e->row_on)) return KS_ERR_ASSEMBLY;
    memset(e->rhs, 0, sizeof(double) * (size_t)m->nv);
    for (int a = 0; a < m->nrow_active; a++) e->rhs[m->nv + a] = -e->phi[a];
    ks_kkt_solve(&e->kkt, e->rhs);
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
  /* velocities: J v exactly zero (a mechanism at rest) needs no change (the
   * solve would give exactly zero), and then no factorisation either */
  int moving = 0;
  for (int a = 0; a < m->nrow_active; a++) {
    e->rhs[m->nv + a] = e->row_on[a] ? -row_velocity(e, a, v) : 0.0;
    if (e->rhs[m->nv + a] != 0.0) moving = 1;
  }
  if (!moving) return 0;
  if (ks_kkt_factor_rows(&e->kkt, m, e->rowJ, KS_KKT_METRIC, e->row_on)) return KS_ERR_ASSEMBLY;
  memset(e->rhs, 0, sizeof(double) * (size_t)m->nv);
  ks_kkt_solve(&e->kkt, e->rhs);
  for (int i = 0; i < m->nv; i++) v[i] += e->rhs[i];
  return 0;
}
