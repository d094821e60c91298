/* The joint-coordinate engine on IDA (DESIGN.md §2b): the spanning-tree
 * recursions of joint_tree.c as the residual, the O(N) Newton solver of
 * joint_linsol.c, output rows and loads in the columns of ks_sim.
 *
 * IDA unknowns y = [q (nq) | u (nu) | μ (nquat)] (layout in joint_tree.h and
 * joint_linsol.h). Quaternions (spherical, free, floating roots) keep their
 * norm through an algebraic row |p|² − 1 = 0 with its own multiplier μ in the
 * kinematic rows (q̇ − K u − 2 p μ = 0), the GGL treatment of the maximal path
 * applied to the norm alone; μ is algebraic and out of the error test.
 *
 * Loop closures (joint_loops.h): the active rows of the cut joints add
 * unknowns λ (nc, their loads) and μ_c (nc), y = [q | u | μ | λ | μ_c], and the
 * GGL rows, in the K-weighted variant (the correction acts on the speeds, so
 * quaternions need no ∂φ/∂p):
 *   q̇ − K(q) (u + J_cᵀ μ_c) − 2 p μ = 0,   M u̇ + C − f − J_cᵀ λ = 0,
 *   J_c u = 0,   φ_c(q) = 0;
 * λ and μ_c algebraic, out of the error test, with their own absolute
 * tolerances (set_tolerances).
 *
 * Singular configurations of the loops (issue #5; gen fourbars passing through
 * every bar horizontal, where the cut joints' x-rows become dependent): the
 * rows' conditioning ρ from the Newton refresh's Schur complement
 * (joint_rank.h) scales λ's weights and sets a noise floor on all of them
 * (error_weights_cb), and a stall there raises the floor and restarts. Before,
 * gen fourbars --n 40 failed at rtol 1e-10 (t = 1.24 s) and 1e-11 (0.71 s).
 *
 * Explicit integration (issue 16; integrate/erk_driver.h): the right-hand side
 * of the differential unknowns [q | u] alone, q̇ = K(q) u and u̇ from the same
 * acceleration-level system (the tree's forward dynamics and the closure
 * rows' Schur complement), and after each accepted step a projection onto the
 * constraints: quaternions renormalised, positions by Gauss–Newton on the
 * closure rows in the M⁻¹ metric, speeds onto J_c u = 0 by the M-orthogonal
 * correction (project). */
#include "engine/joint/joint_engine.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>

#include "integrate/ida_driver.h"
#include "engine/joint/joint_elim.h"
#include "engine/joint/joint_linsol.h"
#include "engine/joint/joint_loops.h"
#include "engine/joint/joint_rank.h"
#include "engine/joint/joint_tree.h"
#include "model/kinematics.h"
#include "model/structure.h"
#include "solver/parallel.h"
#include "base/spatial.h"

/* LAPACK LU solve. */
void dgesv_(const int *n, const int *nrhs, double *a, const int *lda, int *ipiv, double *b, const int *ldb,
            int *info);

struct ks_joint_engine {
  const ks_model *m;
  ks_sim_options opt;
  ks_jtree T;
  ks_jlinsol ls;
  ks_jloops L;
  int reduced;           /* formulation reduced: the closures eliminated (joint_elim.h), no dense J_c */
  ks_jelim E, EI;        /* their elimination in the metrics M (dynamics, projections) and I (Newton's μ_c rows) */
  long ny;
  int off_u, off_mu, off_lam, off_muc, nc;
  ks_maximal_output out; /* the minimum-norm loads of scenes with dependent rows (maximal_output.h) */
  double *ud;            /* (nu) accelerations at the output state */
  double *qbody;         /* (nbody x 4) last quaternions of maximal_state */
  double *lam;           /* (nc) closure loads at the output state */
  double *Z, *S;         /* (nu x nc), (nc x nc): M⁻¹ J_cᵀ and J_c M⁻¹ J_cᵀ of the output solve */
  int *piv;              /* (nc) */
  double *acc;           /* (nc) row accelerations */
  double *wu;            /* (nu) residual scratch */
  double *qmax, *vmax, *vdot; /* (nq), (nv), (nv) maximal state for the closure joints' columns */
  double *qprev;         /* (njoint x 7) last coordinates of each closure joint (angle branch) */
  double max_pos, max_vel; /* largest closure violation seen at the output rows */
  ks_tuning tune;        /* experiment knobs (tuning.h), read at create */
  double noise_k;        /* factor of the noise floor near singular configurations (error_weights_cb) */
  double x_scale;        /* largest |mass-centre coordinate| at the start over the length scale */
  long naccel;           /* forward-dynamics solves for output */
  /* explicit integration (project) */
  ks_jrank prk;          /* rank decisions of the projection's Schur complement */
  long nsingular;        /* projections at a singular configuration (a row's ρ below KS_JOINT_RHO_SINGULAR) */
  double *s0;            /* (nc) free-body mobilities of the rows */
  double *pdu;           /* (nu) a correction in speed space */
  double *pdq;           /* (nq) its coordinate increment K(q) δ */
  double *pb;            /* (nc) right-hand side of the projection's solves */
  long nproject;         /* projections */
};

/* ρ_min (joint_rank.h) below which the loops count as at a singular configuration:
 * 1e-3, a flat four-bar within θ ~ 0.02 rad; Bricard's linkage stays above 2.7e-3,
 * Andrews' squeezer above 1.7e-2. */
#define KS_JOINT_RHO_SINGULAR 1e-3

/* Whether the engine can simulate m with its closures eliminated (formulation reduced). */
static int reduced_supports(const ks_model *m, char *why, int nwhy) {
  char w[192];
  int ok = ks_model_reduced_path(m, w, sizeof w);
  if (why && nwhy > 0) snprintf(why, (size_t)nwhy, "%s", w);
  return ok;
}

/* Whether the engine can simulate m (the compile's record, model/structure.h); why not into why. */
int ks_joint_engine_supports(const ks_model *m, char *why, int nwhy) {
  if (why && nwhy > 0) snprintf(why, (size_t)nwhy, "%s", m->joint_path ? "" : m->joint_path_why);
  return m->joint_path;
}

/* The residual [q̇ − K (u + J_cᵀ μ_c) − 2 p μ ; M u̇ + C − f − J_cᵀ λ ; |p|² − 1 ; J_c u ; φ_c]. */
static int residual(void *data, double t, const double *y, const double *yp, double *F) {
  ks_joint_engine *je = data;
  ks_jtree *T = &je->T;
  const double *q = y, *u = y + je->off_u, *mu = y + je->off_mu;
  ks_jtree_positions(T, q);
  if (je->nc) ks_jloops_rows(&je->L);
  ks_jtree_velocities(T, q, u);
  ks_jtree_applied(T, t);
  if (je->nc) ks_jloops_add_forces(&je->L, y + je->off_lam);
  ks_jtree_inverse_dynamics(T, q, u, yp + je->off_u, F + je->off_u);
  if (je->nc) {
    double *w = je->wu; /* u + J_cᵀ μ_c */
    memcpy(w, u, sizeof(double) * (size_t)T->nu);
    ks_jloops_gen_force(&je->L, y + je->off_muc, w);
    ks_jtree_qdot(T, q, w, F);
    ks_jloops_velocity(&je->L, F + je->off_lam);
    memcpy(F + je->off_muc, je->L.phi, sizeof(double) * (size_t)je->nc);
  } else {
    ks_jtree_qdot(T, q, u, F);
  }
  for (int k = 0; k < T->nq; k++) F[k] = yp[k] - F[k];
  for (int k = 0; k < T->nquat; k++) {
    int i = T->quat_node[k];
    const double *p = q + T->node_qadr[i] + T->node_nlin[i];
    double *Fp = F + T->node_qadr[i] + T->node_nlin[i];
    for (int a = 0; a < 4; a++) Fp[a] -= 2 * p[a] * mu[k];
    F[je->off_mu + k] = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3] - 1;
  }
  for (long k = 0; k < je->ny; k++)
    if (!isfinite(F[k])) return 1; /* recoverable: IDA retries with a smaller step */
  return 0;
}

/* Joint coordinates and rates of the model's consistent initial state. */
static void initial_state(void *data, double *y) {
  ks_joint_engine *je = data;
  const ks_model *m = je->m;
  ks_jtree *T = &je->T;
  for (int i = 0; i < T->n; i++) {
    int j = T->node_joint[i], b = T->node_body[i];
    double *qi = y + T->node_qadr[i], *ui = y + je->off_u + T->node_uadr[i];
    if (j < 0) { /* floating root (rigid: 7 and 6, particle: 3 and 3) */
      memcpy(qi, m->q0 + m->body_qadr[b], sizeof(double) * (size_t)T->node_nq[i]);
      memcpy(ui, m->v0 + m->body_vadr[b], sizeof(double) * (size_t)T->node_nu[i]);
    } else if (T->node_nq[i] > 0) {
      ks_joint_state(m, j, m->q0, m->v0, m->scene->joints[j].q0, qi, ui);
    }
  }
}

/* Z = M⁻¹ J_cᵀ (nu x nc) and the Schur complement S = J_c M⁻¹ J_cᵀ (nc x nc)
 * from the dense J_c (after ks_jloops_jacobian and ks_jtree_factor at the same q). */
static void closure_schur(ks_joint_engine *je) {
  ks_jtree *T = &je->T;
  int nc = je->nc;
  size_t nu = (size_t)T->nu;
  for (int k = 0; k < nc; k++) {
    double *z = je->Z + nu * (size_t)k;
    memcpy(z, je->L.Jc + nu * (size_t)k, sizeof(double) * nu);
    ks_jtree_solve(T, z, z);
    for (int c = 0; c < nc; c++) {
      const double *Jr = je->L.Jc + nu * (size_t)c;
      double s = 0;
      for (size_t i = 0; i < nu; i++) s += Jr[i] * z[i];
      je->S[(size_t)k * nc + c] = s;
    }
  }
}

/* u̇ (nu) and the closure loads lam (nc) at (t, q, u) from [M, −J_cᵀ; J_c, 0]
 * [u̇; λ] = [f − C; −J̇_c u], by the tree's forward dynamics and the Schur
 * complement J_c M⁻¹ J_cᵀ (nc O(N) solves), or when reduced by one KKT solve
 * of the correction on the elimination (O(N)); leaves the closure rows at q.
 * Returns 0 or KS_ERR_SINGULAR. */
static int accel_solve(ks_joint_engine *je, double t, const double *q, const double *u, double *ud, double *lam) {
  ks_jtree *T = &je->T;
  if (ks_jtree_forward_dynamics(T, t, q, u, ud)) return KS_ERR_SINGULAR;
  int nc = je->nc, one = 1, info = 0;
  if (!nc) return 0;
  size_t nu = (size_t)T->nu;
  ks_jloops_accel(&je->L, je->acc);
  if (je->reduced) { /* [M, −J_cᵀ; J_c, 0] [δ; λ] = [0; −J_c u̇0 − J̇_c u], u̇ = u̇0 + δ */
    if (ks_jelim_factor(&je->E)) return KS_ERR_SINGULAR;
    for (int k = 0; k < nc; k++) je->acc[k] = -je->acc[k];
    memset(je->pdu, 0, sizeof(double) * nu);
    ks_jelim_solve(&je->E, je->pdu, je->acc, je->pdu, lam);
    for (size_t i = 0; i < nu; i++) ud[i] += je->pdu[i];
    return 0;
  }
  ks_jloops_jacobian(&je->L);
  closure_schur(je);
  for (int k = 0; k < nc; k++) lam[k] = -je->acc[k];
  dgesv_(&nc, &one, je->S, &nc, je->piv, lam, &nc, &info);
  if (info) return KS_ERR_SINGULAR;
  for (int k = 0; k < nc; k++) {
    const double *z = je->Z + nu * (size_t)k;
    for (size_t i = 0; i < nu; i++) ud[i] += z[i] * lam[k];
  }
  return 0;
}

/* The acceleration-level system at (t, q, u) (accel_solve), then the tree's
 * accelerations and loads (wsub) of that motion. Returns 0 or KS_ERR_SINGULAR. */
static int accelerations(ks_joint_engine *je, double t, const double *q, const double *u, double *ud,
                         double *lam) {
  ks_jtree *T = &je->T;
  int rc = accel_solve(je, t, q, u, ud, lam);
  if (rc || !je->nc) return rc;
  ks_jtree_applied(T, t); /* the loads of the constrained motion */
  ks_jloops_add_forces(&je->L, lam);
  ks_jtree_inverse_dynamics(T, q, u, ud, T->tmpu);
  return 0;
}

/* Consistent ẏ and multipliers at (t, y): q̇ = K u, u̇ and λ from the
 * acceleration-level system; μ = μ_c = 0. */
static int consistent_yp(void *data, double t, double *y, double *yp) {
  ks_joint_engine *je = data;
  ks_jtree *T = &je->T;
  if (je->ny == 0) return 0; /* nothing moves (bodies welded to ground): nothing to make consistent */
  memset(y + je->off_mu, 0, sizeof(double) * (size_t)(je->ny - je->off_mu));
  memset(yp, 0, sizeof(double) * (size_t)je->ny);
  if (accelerations(je, t, y, y + je->off_u, yp + je->off_u, y + je->off_lam)) return KS_ERR_SINGULAR;
  ks_jtree_qdot(T, y, y + je->off_u, yp);
  return 0;
}

/* ------------------------------------------------------------ explicit integration */

/* The right-hand side of the differential unknowns [q | u] at (t, y):
 * q̇ = K(q) u and u̇ from the acceleration-level system (accel_solve; no loads).
 * 0, or 1 (recoverable: ERKStep retries smaller) when singular or not finite. */
static int rhs(void *data, double t, const double *y, double *ydot) {
  ks_joint_engine *je = data;
  ks_jtree *T = &je->T;
  if (accel_solve(je, t, y, y + je->off_u, ydot + je->off_u, je->lam)) return 1;
  ks_jtree_qdot(T, y, y + je->off_u, ydot);
  for (int k = 0; k < je->off_mu; k++)
    if (!isfinite(ydot[k])) return 1;
  return 0;
}

/* Every quaternion of q (nq) scaled to unit norm. */
static void normalise_quaternions(const ks_jtree *T, double *q) {
  for (int k = 0; k < T->nquat; k++) {
    int i = T->quat_node[k];
    double *p = q + T->node_qadr[i] + T->node_nlin[i];
    double n = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    if (n > 0)
      for (int a = 0; a < 4; a++) p[a] /= n;
  }
}

/* b <- S⁺ b (nc) on the projection's factors: the ordered LDLᵀ of S that
 * ks_jrank_update leaves in prk.L (column k below its pivot); a row it finds
 * dependent on the earlier ones (pivot at or below 1e-14 of its diagonal, its
 * rule) gets no multiplier, as the rank decisions of the BDF path drop it. */
static void schur_solve(const ks_joint_engine *je, double *b) {
  int n = je->nc;
  const double *A = je->prk.L;
  for (int k = 0; k < n; k++) { /* L y = b */
    const double *ck = A + (size_t)k * n;
    if (!(ck[k] > 1e-14 * fabs(je->S[(size_t)k * n + k]))) { b[k] = 0; continue; }
    for (int j = k + 1; j < n; j++) b[j] -= ck[j] / ck[k] * b[k];
  }
  for (int k = n - 1; k >= 0; k--) { /* D Lᵀ x = y */
    const double *ck = A + (size_t)k * n;
    if (!(ck[k] > 1e-14 * fabs(je->S[(size_t)k * n + k]))) { b[k] = 0; continue; }
    double s = b[k] / ck[k];
    for (int j = k + 1; j < n; j++) s -= ck[j] / ck[k] * b[j];
    b[k] = s;
  }
}

/* The closure rows, J_c, Z = M⁻¹ J_cᵀ, S and its factors at coordinates q
 * (reduced: the rows and their elimination).
 * Returns 0 or KS_ERR_SINGULAR (no inertia outboard of a joint). */
static int projection_system(ks_joint_engine *je, const double *q) {
  ks_jtree *T = &je->T;
  ks_jtree_positions(T, q);
  if (je->reduced) {
    ks_jloops_rows(&je->L);
    return ks_jelim_factor(&je->E) ? KS_ERR_SINGULAR : 0;
  }
  if (ks_jtree_factor(T)) return KS_ERR_SINGULAR;
  ks_jloops_rows(&je->L);
  ks_jloops_jacobian(&je->L);
  closure_schur(je);
  ks_jloops_free_mobility(&je->L, je->s0);
  ks_jrank_update(&je->prk, je->S, 1.0, je->s0);
  return 0;
}

/* Largest |φ_k| (positions) or |J_c u|_k (speeds, vel != NULL) in lengths
 * (angular rows times the length scale). */
static double closure_violation(const ks_joint_engine *je, const double *r) {
  double v = 0;
  for (int k = 0; k < je->nc; k++) {
    double w = je->m->row_kind[je->L.row[k]] == KS_ROW_ANGULAR ? je->m->length_scale : 1.0;
    v = fmax(v, fabs(r[k]) * w);
  }
  return v;
}

/* Closure velocities J_c u (nc) from the dense J_c (reduced: the elimination's sweep). */
static void closure_rates(ks_joint_engine *je, const double *u, double *vel) {
  if (je->reduced) {
    ks_jelim_rows_times(&je->E, u, vel);
    return;
  }
  size_t nu = (size_t)je->T.nu;
  for (int k = 0; k < je->nc; k++) {
    const double *Jr = je->L.Jc + nu * (size_t)k;
    double s = 0;
    for (size_t i = 0; i < nu; i++) s += Jr[i] * u[i];
    vel[k] = s;
  }
}

/* Most Gauss–Newton iterations of the position projection. From the error of
 * one step (~rtol) an iteration leaves ~rtol² of curvature: two suffice at
 * every tolerance, the rest is for the passage of singular configurations. */
#define KS_JOINT_PROJECT_ITERS 8

/* Project [q | u] (the differential unknowns of y) onto the constraints after
 * an explicit step: quaternions to unit norm; with closure rows, positions by
 * Gauss–Newton in the M⁻¹ metric (δ = −Z S⁺ φ, the smallest correction in the
 * kinetic-energy norm; q += K(q) δ) until |φ| <= max(1e-3 rtol, 1e3 eps) x the
 * length scale, then speeds by the M-orthogonal u −= Z S⁺ J_c u. The remaining
 * violations go into the statistics. 0, or 1 (not finite or singular). */
static int project(void *data, double *y) {
  ks_joint_engine *je = data;
  ks_jtree *T = &je->T;
  double *q = y, *u = y + je->off_u;
  size_t nu = (size_t)T->nu;
  je->nproject++;
  normalise_quaternions(T, q);
  if (!je->nc) return 0;
  double tol = fmax(1e-3 * je->opt.rtol, 1e3 * DBL_EPSILON) * je->m->length_scale;
  for (int it = 0;; it++) {
    if (projection_system(je, q)) return 1;
    double viol = closure_violation(je, je->L.phi);
    if (!isfinite(viol)) return 1;
    if (viol <= tol || it == KS_JOINT_PROJECT_ITERS) break;
    for (int k = 0; k < je->nc; k++) je->pb[k] = -je->L.phi[k];
    memset(je->pdu, 0, sizeof(double) * nu);
    if (je->reduced) {
      ks_jelim_solve(&je->E, je->pdu, je->pb, je->pdu, je->lam); /* δ = M⁻¹ J_cᵀ ν, J_c δ = −φ */
    } else {
      schur_solve(je, je->pb);
      for (int k = 0; k < je->nc; k++) {
        const double *z = je->Z + nu * (size_t)k;
        for (size_t i = 0; i < nu; i++) je->pdu[i] += z[i] * je->pb[k];
      }
    }
    ks_jtree_qdot(T, q, je->pdu, je->pdq);
    for (int i = 0; i < T->nq; i++) q[i] += je->pdq[i];
    normalise_quaternions(T, q);
  }
  closure_rates(je, u, je->pb);
  for (int k = 0; k < je->nc; k++) je->pb[k] = -je->pb[k];
  if (je->reduced) {
    memset(je->pdu, 0, sizeof(double) * nu);
    ks_jelim_solve(&je->E, je->pdu, je->pb, je->pdu, je->lam);
    for (size_t i = 0; i < nu; i++) u[i] += je->pdu[i];
  } else {
    schur_solve(je, je->pb);
    for (int k = 0; k < je->nc; k++) {
      const double *z = je->Z + nu * (size_t)k;
      for (size_t i = 0; i < nu; i++) u[i] += z[i] * je->pb[k];
    }
  }
  closure_rates(je, u, je->pb);
  double pv = closure_violation(je, je->L.phi), vv = closure_violation(je, je->pb);
  if (!isfinite(vv)) return 1;
  const double *rho = je->reduced ? je->E.rho : je->prk.rho; /* each row's conditioning (joint_rank.h) */
  for (int k = 0; k < je->nc; k++)
    if (rho[k] < KS_JOINT_RHO_SINGULAR) {
      je->nsingular++;
      break;
    }
  je->max_pos = fmax(je->max_pos, pv);
  je->max_vel = fmax(je->max_vel, vv);
  ks_jlinsol_invalidate(&je->ls); /* the tree's factorisation now holds the projected state */
  return 0;
}

/* Largest eigenvalue of the symmetric positive semi-definite 3x3 G (row-major)
 * by power iteration from its largest column. */
static double sym3_max_eig(const double G[9]) {
  double x[3] = {1, 1, 1}, best = -1, l = 0;
  for (int c = 0; c < 3; c++) {
    double n = G[c] * G[c] + G[3 + c] * G[3 + c] + G[6 + c] * G[6 + c];
    if (n > best) { best = n; x[0] = G[c] + 1e-3; x[1] = G[3 + c] + 2e-3; x[2] = G[6 + c] + 3e-3; }
  }
  for (int it = 0; it < 200; it++) {
    double y[3];
    ks_mat3_mulvec(y, G, x);
    double n = sqrt(ks_vec3_dot(y, y));
    if (!(n > 0)) return 0;
    l = n / sqrt(ks_vec3_dot(x, x));
    for (int a = 0; a < 3; a++) x[a] = y[a] / n;
  }
  return l;
}

/* The fastest rate |λ| of m ẍ + c ẋ + k x = 0 with 1/m = s: the larger root
 * (c s + sqrt(c² s² − 4 k s)) / 2 when overdamped, sqrt(k s) otherwise. */
static double oscillator_rate(double k, double c, double s) {
  double disc = c * c * s * s - 4 * k * s;
  return disc >= 0 ? 0.5 * (c * s + sqrt(disc)) : sqrt(k * s);
}

/* The fastest rate of the model's spring-dampers on the tree's inertia at the
 * initial state. */
int ks_joint_engine_fast_rate(const ks_model *m, double *omega, int *force) {
  *omega = 0;
  *force = -1;
  int nspring = 0;
  for (int k = 0; k < m->nforce; k++) nspring += m->force_type[k] != KS_FORCE_JOINT_TORQUE;
  if (!nspring || !m->joint_path) return 0;
  ks_joint_engine je;
  memset(&je, 0, sizeof je);
  je.m = m;
  ks_jtree *T = &je.T;
  if (ks_jtree_init(T, m)) {
    ks_jtree_free(T);
    return KS_ERR_MEMORY;
  }
  if (!ks_tuning_from_env().joint_planar) ks_jtree_set_planar(T, 0); /* experiments: the 3-D recursions */
  je.off_u = T->nq;
  double *y = calloc((size_t)T->nq + T->nu + 1, sizeof(double)), *tau = calloc((size_t)T->nu + 1, sizeof(double));
  int rc = !y || !tau ? KS_ERR_MEMORY : 0;
  if (!rc) {
    initial_state(&je, y);
    ks_jtree_positions(T, y);
    rc = ks_jtree_factor(T);
  }
  for (int k = 0; !rc && k < m->nforce; k++) {
    if (m->force_type[k] == KS_FORCE_JOINT_TORQUE) continue;
    int b[2] = {m->force_body[2 * k], m->force_body[2 * k + 1]};
    double x[2][3], G[9], d[3];
    for (int s = 0; s < 2; s++) {
      const double *p = m->force_point + 6 * k + 3 * s;
      if (b[s] < 0) {
        memcpy(x[s], p, sizeof x[s]);
        continue;
      }
      int i = T->body_node[b[s]];
      ks_mat3_mulvec(x[s], T->xR + 9 * i, p);
      for (int a = 0; a < 3; a++) x[s][a] += T->xr[3 * i + a];
    }
    for (int c = 0; c < 3; c++) { /* column c of the relative point mobility J M⁻¹ Jᵀ */
      double F[3] = {0, 0, 0}, nF[3] = {0, 0, 0}, v1[3], v2[3];
      F[c] = 1;
      nF[c] = -1;
      memset(tau, 0, sizeof(double) * (size_t)T->nu);
      ks_jtree_point_force_f(T, b[1], x[1], F, tau);
      ks_jtree_point_force_f(T, b[0], x[0], nF, tau);
      ks_jtree_solve(T, tau, tau);
      ks_jtree_point_velocity_f(T, b[1], x[1], tau, v2);
      ks_jtree_point_velocity_f(T, b[0], x[0], tau, v1);
      for (int a = 0; a < 3; a++) G[3 * a + c] = v2[a] - v1[a];
    }
    for (int a = 0; a < 3; a++) d[a] = x[1][a] - x[0][a];
    double len = sqrt(ks_vec3_dot(d, d)), smax = sym3_max_eig(G), sline = smax;
    double ks = m->force_spring[3 * k], cs = m->force_spring[3 * k + 1], l0 = m->force_spring[3 * k + 2];
    if (len > 0) { /* along the line d: dᵀ G d / |d|² */
      double Gd[3];
      ks_mat3_mulvec(Gd, G, d);
      sline = ks_vec3_dot(d, Gd) / (len * len);
    }
    /* across the line the tension's geometric stiffness k (1 − l0 / len) (k
     * itself at rest length 0: the spring is then isotropic) */
    double klat = l0 <= 0 ? ks : len > 0 ? fmax(ks * (1 - l0 / len), 0) : 0;
    double w = fmax(oscillator_rate(ks, cs, sline), sqrt(klat * smax));
    if (w > *omega) {
      *omega = w;
      *force = k;
    }
  }
  free(y);
  free(tau);
  ks_jtree_free(T);
  return rc;
}

/* The elimination's width on m's tree (joint_engine.h). */
int ks_joint_engine_elim_width(const ks_model *m) {
  if (m->nclosure_row == 0) return 0;
  ks_jtree T;
  ks_jloops L;
  ks_jelim E;
  memset(&L, 0, sizeof L);
  memset(&E, 0, sizeof E);
  int w = -1;
  if (!ks_jtree_init(&T, m) && !ks_jloops_init_rows(&L, &T) && !ks_jelim_init(&E, &T, &L)) w = E.wmax;
  ks_jelim_free(&E);
  ks_jloops_free(&L);
  ks_jtree_free(&T);
  return w;
}

/* Absolute tolerances: atol for q and u; μ (zero on the exact solution, out of
 * the error test) 1 for the quaternions' (a rate-sized value keeps it from
 * deciding Newton convergence) and 1e6 x the length scale for μ_c (as the
 * maximal path's μ, sim.c); λ rtol x the force scale (the weight, or the
 * largest closure load at the start), times the length scale on moment rows,
 * times lam_relax: the maximal path's measured choice (sim.c set_tolerances),
 * with its retry (retry_looser). */
static void alg_tolerances(void *data, const double *y, double rtol, double lam_relax, double *a) {
  ks_joint_engine *je = data;
  const ks_model *m = je->m;
  const double *lam = y + je->off_lam;
  double F = 0;
  for (int b = 0; b < m->nbody; b++) F += m->body_mass[b];
  F *= sqrt(m->gravity[0] * m->gravity[0] + m->gravity[1] * m->gravity[1] + m->gravity[2] * m->gravity[2]);
  for (int k = 0; k < je->nc; k++) {
    double l = fabs(lam[k]) / (m->row_kind[je->L.row[k]] == KS_ROW_ANGULAR ? m->length_scale : 1.0);
    if (l > F) F = l;
  }
  if (!(F > 0)) F = 1;
  F *= je->tune.joint_atol_lam; /* experiments: 1 */
  F *= lam_relax;
  a -= je->off_mu; /* a holds the algebraic unknowns from off_mu on */
  for (long i = je->off_mu; i < je->ny; i++) a[i] = 1.0;
  for (int k = 0; k < je->nc; k++) {
    int r = je->L.row[k];
    a[je->off_lam + k] = rtol * F * (m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0);
    a[je->off_muc + k] = 1e6 * m->length_scale;
  }
}

/* The noise floor's factor: Newton's corrections near a singular configuration
 * cannot fall below ~δ / ρ_min (joint_rank.h; δ = eps (max |q| + x_scale), the
 * round-off of the angles and positions in radians), so where noise_k δ / ρ_min
 * exceeds rtol every weight is divided by noise_k δ / (rtol ρ_min): the state is
 * held to the noise floor instead of to rtol for the few steps of the passage.
 * Returns that divisor, 1 away from singular configurations. */
static double noise_floor(const ks_joint_engine *je, const double *y) {
  if (!je->nc || !(je->noise_k > 0)) return 1;
  double qmax = 0;
  for (int i = 0; i < je->off_u; i++) qmax = fmax(qmax, fabs(y[i]));
  double f = je->noise_k * DBL_EPSILON * (qmax + je->x_scale) / (je->opt.rtol * fmax(je->ls.rk.rho_min, 1e-300));
  return f > 1 ? f : 1;
}

/* IDA's error weights: 1 / (rtol |y| + atol) (IDASVtolerances'), λ_k's times
 * the conditioning factor of its row, all of them over the noise floor near a
 * singular configuration (joint_rank.h). */
static void weights(void *data, const double *yy, const double *atol, double h, double *w) {
  ks_joint_engine *je = data;
  for (long i = 0; i < je->ny; i++) w[i] = 1.0 / (je->opt.rtol * fabs(yy[i]) + atol[i]);
  for (int k = 0; k < je->nc; k++) w[je->off_lam + k] *= ks_jrank_lam_weight(&je->ls.rk, k);
  double f = noise_floor(je, yy);
  if (f > 1)
    for (long i = 0; i < je->ny; i++) w[i] /= f;
  (void)h;
}

/* The joint (or floating-root body) an unknown belongs to, as text. */
static void describe_unknown(const void *data, int64_t k, char *buf, size_t n) {
  const ks_joint_engine *je = data;
  const ks_jtree *T = &je->T;
  const ks_scene *sc = je->m->scene;
  int i = 0;
  const char *what;
  if (k < je->off_u) {
    while (i + 1 < T->n && T->node_qadr[i + 1] <= k) i++;
    what = "coordinates";
  } else if (k < je->off_mu) {
    while (i + 1 < T->n && T->node_uadr[i + 1] <= k - je->off_u) i++;
    what = "rates";
  } else if (k < je->off_lam) {
    i = T->quat_node[k - je->off_mu];
    what = "quaternion norm";
  } else {
    int c = (int)(k < je->off_muc ? k - je->off_lam : k - je->off_muc), r = je->L.row[c];
    snprintf(buf, n, "loop closure '%s' (%s of row %s)", sc->joints[je->m->row_joint[r]].name,
             k < je->off_muc ? "load" : "position multiplier", ks_comp_name(je->m->row_comp[r]));
    return;
  }
  int j = T->node_joint[i];
  if (j >= 0)
    snprintf(buf, n, "joint '%s' (%s)", sc->joints[j].name, what);
  else
    snprintf(buf, n, "floating body '%s' (%s)", sc->bodies[T->node_body[i]].name, what);
}

/* The O(N) Newton solver of joint_linsol.h. */
static SUNLinearSolver linsol(void *data, SUNContext ctx, void *ida) {
  ks_joint_engine *je = data;
  je->ls.T = &je->T;
  je->ls.ida = ida;
  je->ls.ny = je->ny;
  je->ls.off_u = je->off_u;
  je->ls.off_mu = je->off_mu;
  je->ls.res = residual;
  je->ls.res_data = je;
  /* M(q) refreshed at every step attempt. Reusing it for 3 steps saves 16-19 % of
   * the instructions on gen chain N = 1000 (callgrind, rtol 1e-6 and 1e-9, same
   * steps), but on a 3-D chain of spherical joints whose rods spin about their axes
   * (axial inertia 1e-4 m L², so M in child-axes rates turns with the spin) a
   * 3-step-old M took 8x the steps of a fresh one (660 against 81, N = 10).
   * KS_JOINT_REFRESH=K (at most K steps old): experiments. */
  je->ls.every = je->tune.joint_refresh;
  if (ks_jlinsol_init_springs(&je->ls)) return NULL;
  if (je->reduced ? ks_jlinsol_init_loops_reduced(&je->ls, &je->L, &je->E, &je->EI, je->off_lam, je->off_muc)
                  : ks_jlinsol_init_loops(&je->ls, &je->L, je->off_lam, je->off_muc))
    return NULL;
  return ks_jlinsol_new(ctx, &je->ls);
}

/* A stall (Newton or the error test) at a singular configuration of the loops:
 * the noise floor there is higher than modelled, noise_k 10-fold and a restart
 * (gen fourbars --n 40 at rtol 1e-11 passes its first flat configuration with 100). */
static int stall(void *data, int flag) {
  ks_joint_engine *je = data;
  int singular = je->nc > 0 && je->ls.rk.rho_min < KS_JOINT_RHO_SINGULAR && je->noise_k > 0 && je->noise_k < 1e3;
  if (!singular) return 0;
  je->noise_k *= 10;
  (void)flag;
  return 1;
}

/* A restart: the factorisation workspace belongs to the old state. */
static void restart(void *data) { ks_jlinsol_invalidate(&((ks_joint_engine *)data)->ls); }

/* Statistics: Newton-matrix refreshes, output solves, the closure rows'
 * largest violations at the output rows and conditioning checks. */
static void stats(const void *data, ks_sim_stats *st) {
  const ks_joint_engine *je = data;
  st->res_evals += je->ls.nres_fd;
  st->jac_evals = je->ls.nrefresh; /* Newton-matrix refreshes: M factorisations (or dense FD matrices) */
  st->lin_setups = je->ls.nrefresh;
  st->accel_solves = je->naccel;
  /* tree joints hold by construction; the closure rows' largest |φ| and |J u| at the
   * output rows (lengths; angular rows times the length scale) */
  st->max_position_violation = je->max_pos;
  st->max_velocity_violation = je->max_vel;
  st->rank_checks = je->ls.rk.checks; /* conditioning checks of the closure rows (joint_rank.h) */
  st->formulation = je->reduced ? KS_FORMULATION_REDUCED : KS_FORMULATION_JOINT;
  st->singular_projections = je->nsingular;
}

static void maximal_state(void *data, const double *y, const double **q, const double **v);
static int frame(void *data, double t, const double *y, ks_output_frame *f, ks_error *err);
static void destroy(void *data);

/* The operations of both integrators; the explicit one's adds the projection
 * (a BDF restart does not project: IDA's GGL rows hold the constraints). */
#define JOINT_OPS                                                                                            \
  .name = "joint", .mode_note = "", .initial = initial_state, .consistent = consistent_yp, .residual = residual, \
  .linsol = linsol, .alg_tolerances = alg_tolerances, .weights = weights, .stall = stall, .restart = restart,   \
  .describe = describe_unknown, .stats = stats, .rhs = rhs, .frame = frame, .maximal_state = maximal_state,     \
  .destroy = destroy
static const ks_engine_ops joint_ops = {JOINT_OPS};
static const ks_engine_ops joint_erk_ops = {JOINT_OPS, .project = project};

/* Create at the model's initial state. */
int ks_joint_engine_create(const ks_model *m, ks_maximal *kin, const ks_sim_options *o, ks_engine *out,
                           ks_error *err) {
  memset(out, 0, sizeof *out);
  char why[KS_ERROR_TEXT];
  int reduced = o && o->formulation == KS_FORMULATION_REDUCED;
  if (!(reduced ? reduced_supports(m, why, sizeof why) : ks_joint_engine_supports(m, why, sizeof why)))
    return ks_error_set(err, KS_ERR_UNSUPPORTED, "%s: joint-coordinate formulation: %s", m->scene->source, why);
  ks_joint_engine *je = calloc(1, sizeof *je);
  if (!je) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  je->m = m;
  if (o) je->opt = *o; else ks_sim_options_default(&je->opt);
  je->tune = ks_tuning_from_env();
  if (ks_jtree_init(&je->T, m) || ks_maximal_output_init(&je->out, kin)) goto nomem;
  ks_jtree *T = &je->T;
  if (!je->tune.joint_planar) ks_jtree_set_planar(T, 0); /* experiments: the 3-D recursions */
  je->off_u = T->nq;
  je->off_mu = T->nq + T->nu;
  if (reduced ? ks_jloops_init_rows(&je->L, T) : ks_jloops_init(&je->L, T)) goto nomem;
  je->nc = je->L.nc;
  je->reduced = reduced && je->nc > 0;
  if (je->reduced) {
    if (ks_jelim_init(&je->E, T, &je->L) || ks_jelim_init(&je->EI, T, &je->L)) goto nomem;
    ks_jelim_set_metric(&je->EI, 0, 1);
  }
  je->off_lam = je->off_mu + T->nquat;
  je->off_muc = je->off_lam + je->nc;
  je->ny = (long)T->nq + T->nu + T->nquat + 2L * je->nc;
  size_t nc1 = (size_t)je->nc + 1;
  je->ud = calloc((size_t)T->nu + 1, sizeof(double));
  je->qbody = calloc(4 * (size_t)m->nbody + 1, sizeof(double));
  je->lam = calloc(nc1, sizeof(double));
  size_t ncd = je->reduced ? 1 : nc1; /* the dense closure blocks: not when reduced */
  je->Z = calloc(ncd * ((size_t)T->nu + 1), sizeof(double));
  je->S = calloc(ncd * ncd, sizeof(double));
  je->piv = calloc(nc1, sizeof(int));
  je->acc = calloc(nc1, sizeof(double));
  je->wu = calloc((size_t)T->nu + 1, sizeof(double));
  je->qmax = calloc((size_t)m->nq + 1, sizeof(double));
  je->vmax = calloc((size_t)m->nv + 1, sizeof(double));
  je->vdot = calloc((size_t)m->nv + 1, sizeof(double));
  je->qprev = calloc(7 * (size_t)m->njoint + 1, sizeof(double));
  if (!je->ud || !je->qbody || !je->lam || !je->Z || !je->S || !je->piv || !je->acc || !je->wu || !je->qmax || !je->vmax ||
      !je->vdot || !je->qprev)
    goto nomem;
  for (int j = 0; j < m->njoint; j++) memcpy(je->qprev + 7 * j, m->scene->joints[j].q0, 7 * sizeof(double));
  for (int b = 0; b < m->nbody; b++)
    if (!m->body_particle[b]) memcpy(je->qbody + 4 * b, m->q0 + m->body_qadr[b] + 3, 4 * sizeof(double));

  je->noise_k = je->tune.joint_noise_k; /* experiments: 100 */
  for (int b = 0; b < m->nbody; b++)
    for (int c = 0; c < 3; c++)
      je->x_scale = fmax(je->x_scale, fabs(m->q0[m->body_qadr[b] + c]) / m->length_scale);
  _Static_assert(KS_JNEWTON_RECURSIVE == 0 && KS_JNEWTON_RECURSIVE_EVERY == 1 && KS_JNEWTON_DENSE_FD == 2,
                 "tuning.h's joint_newton values");
  /* M(q) refactored at every Newton iteration: the recursive matrix factored once per
   * step attempt goes stale within an attempt where M has a small, turning
   * eigendirection (rods' spins about their axes: gen ropeladder 1000 took 417
   * steps with 188 Newton failures, against 47 and none) */
  int newton = je->tune.joint_newton >= 0 ? je->tune.joint_newton : KS_JNEWTON_RECURSIVE_EVERY;
  if (ks_joint_engine_set_newton(je, newton)) goto nomem;
  /* explicit runs project after each step where there is something to project */
  int erk = o && o->integrator == KS_INTEGRATOR_ERK;
  if (erk && je->nc && !je->reduced && ks_jrank_init(&je->prk, je->nc)) goto nomem;
  je->s0 = calloc(nc1, sizeof(double));
  je->pb = calloc(nc1, sizeof(double));
  je->pdu = calloc((size_t)T->nu + 1, sizeof(double));
  je->pdq = calloc((size_t)T->nq + 1, sizeof(double));
  if (!je->s0 || !je->pb || !je->pdu || !je->pdq) goto nomem;
  const ks_engine_ops *ops = erk && (je->nc || T->nquat) ? &joint_erk_ops : &joint_ops;
  *out = (ks_engine){.ops = ops, .data = je, .m = m, .ny = je->ny, .off_alg = je->off_mu, .nlam = je->nc,
                     .restart_last_step = 1};
  return 0;
nomem:
  destroy(je);
  return ks_error_set(err, KS_ERR_MEMORY, "out of memory setting up the joint-coordinate engine");
}

/* Choose the Newton matrix (ks_jnewton_mode). */
int ks_joint_engine_set_newton(ks_joint_engine *je, int mode) {
  je->ls.ny = je->ny; /* also before the integrator's linear solver exists */
  if (mode < KS_JNEWTON_RECURSIVE || mode > KS_JNEWTON_DENSE_FD) return KS_ERR_ARGUMENT;
  return ks_jlinsol_set_mode(&je->ls, mode);
}

/* The state y in maximal coordinates (into je->qmax, je->vmax). */
static void maximal_state(void *data, const double *y, const double **qout, const double **vout) {
  ks_joint_engine *je = data;
  const ks_model *m = je->m;
  ks_jtree *T = &je->T;
  double *q = je->qmax, *v = je->vmax;
  *qout = q;
  *vout = v;
  /* the Newton factorisation keeps its own copies: still valid. The output's forward dynamics
   * has usually just left the tree at this very state: then nothing to redo */
  int same_q = ks_jtree_at(T, y, NULL);
  if (!same_q) ks_jtree_positions(T, y);
  if (!same_q || !ks_jtree_at(T, y, y + je->off_u)) ks_jtree_velocities(T, y, y + je->off_u);
  /* body by body, nothing shared: the same bits on any number of threads (from 1000
   * bodies on: ~0.1 µs of work a body against a few µs to start the threads) */
#pragma omp parallel for num_threads(je->opt.threads) if (je->opt.threads > 1 && m->nbody >= 1000) \
    schedule(static)
  for (int b = 0; b < m->nbody; b++) {
    int i = T->body_node[b];
    double *qb = q + m->body_qadr[b], *vb = v + m->body_vadr[b], *prev = je->qbody + 4 * b;
    memcpy(qb, T->xr + 3 * i, 3 * sizeof(double));
    if (m->body_particle[b]) {
      memcpy(vb, T->xv + 3 * i, 3 * sizeof(double));
      continue;
    }
    ks_mat_to_quat(qb + 3, T->xR + 9 * i);
    if (qb[3] * prev[0] + qb[4] * prev[1] + qb[5] * prev[2] + qb[6] * prev[3] < 0)
      for (int a = 0; a < 4; a++) qb[3 + a] = -qb[3 + a];
    memcpy(prev, qb + 3, 4 * sizeof(double));
    memcpy(vb, T->xv + 3 * i, 3 * sizeof(double));
    ks_mat3_tmulvec(vb + 3, T->xR + 9 * i, T->xw + 3 * i);
  }
}

/* Forward dynamics at the output state (t, y) into je->ud (the loads: ks_jtree_loads). */
static int output_dynamics(ks_joint_engine *je, double t, const double *y, ks_error *err) {
  int rc = accelerations(je, t, y, y + je->off_u, je->ud, je->lam);
  if (!rc && je->nc) { /* closure violations at this output state */
    double *vel = je->acc;
    ks_jloops_velocity(&je->L, vel);
    for (int k = 0; k < je->nc; k++) {
      double w = je->m->row_kind[je->L.row[k]] == KS_ROW_ANGULAR ? je->m->length_scale : 1.0;
      if (fabs(je->L.phi[k]) * w > je->max_pos) je->max_pos = fabs(je->L.phi[k]) * w;
      if (fabs(vel[k]) * w > je->max_vel) je->max_vel = fabs(vel[k]) * w;
    }
  }
  ks_jlinsol_invalidate(&je->ls); /* the factorisation workspace now holds the output state */
  je->naccel++;
  if (rc)
    return ks_error_set(err, KS_ERR_SINGULAR,
                        "%s: singular joint-space inertia or loop-closure rows at t = %.9g",
                        je->m->scene->source, t);
  return 0;
}

/* The output frame at (t, y) from the tree's forward dynamics. */
static int tree_frame(ks_joint_engine *je, double t, const double *y, ks_output_frame *f, ks_error *err) {
  const ks_model *m = je->m;
  ks_jtree *T = &je->T;
  int rc = output_dynamics(je, t, y, err);
  if (rc) return rc;
  const double *u = y + je->off_u;
  int closure_coords = 0;
  for (int j = 0; j < m->njoint; j++) closure_coords |= !m->joint_in_tree[j] && m->joint_nq[j] > 0;
  if (closure_coords) { /* closure joints' coordinates from the bodies' maximal state */
    const double *qm, *vm;
    maximal_state(je, y, &qm, &vm);
    for (int b = 0; b < m->nbody; b++) {
      int i = T->body_node[b];
      double *vd = je->vdot + m->body_vadr[b];
      memcpy(vd, T->xa + 3 * i, 3 * sizeof(double));
      if (!m->body_particle[b]) ks_mat3_tmulvec(vd + 3, T->xR + 9 * i, T->xal + 3 * i);
    }
  }
  f->t = t;
  for (int j = 0; j < m->njoint; j++) {
    int i = T->joint_node[j], nq = m->joint_nq[j], nu = m->joint_nu[j];
    double *qj = f->joint_q + 7 * j, *uj = f->joint_u + 6 * j, *aj = f->joint_a + 6 * j;
    if (nq == 0) continue;
    if (i < 0) {
      ks_joint_state(m, j, je->qmax, je->vmax, je->qprev + 7 * j, qj, NULL);
      ks_joint_rates_accels(m, j, je->qmax, je->vmax, je->vdot, uj, aj);
      memcpy(je->qprev + 7 * j, qj, sizeof(double) * (size_t)nq);
      continue;
    }
    const double *qi = y + T->node_qadr[i];
    int nl = T->node_nlin[i];
    double scale = 1;
    if (T->node_quat[i] >= 0) {
      const double *p = qi + nl;
      scale = 1.0 / sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    }
    for (int k = 0; k < nq; k++) qj[k] = k < nl ? qi[k] : qi[k] * scale;
    for (int k = 0; k < nu; k++) uj[k] = u[T->node_uadr[i] + k];
    for (int k = 0; k < nu; k++) aj[k] = je->ud[T->node_uadr[i] + k];
  }
  for (int b = 0; b < m->nbody; b++) memcpy(f->body_x + 3 * b, T->xr + 3 * T->body_node[b], 3 * sizeof(double));
  if (f->load) ks_jtree_loads(T); /* the tree joints' subtree wrenches (planar mode: now) */
  if (f->load)
    for (int j = 0; j < m->njoint; j++) {
      double *F = f->load + 6 * j;
      if (T->joint_node[j] >= 0)
        ks_jtree_joint_load(T, T->joint_node[j], F, F + 3);
      else
        ks_jloops_joint_load(&je->L, j, je->lam, F, F + 3);
    }
  return 0;
}

/* The output frame at (t, y). Where the scene has dependent rows its loads
 * are statically indeterminate: the recursion puts them all on the rows it
 * keeps, so they are recomputed from the acceleration-level system at the
 * same state with the minimum-norm split the contract asks for (the
 * determinate parts agree to 1e-12, tests/test_joint_loops.c;
 * stress.redundant_door_joint); where that system is singular the
 * recursion's loads stay. */
static int frame(void *data, double t, const double *y, ks_output_frame *f, ks_error *err) {
  ks_joint_engine *je = data;
  int rc = tree_frame(je, t, y, f, err);
  if (rc || !f->load || je->m->nrow_active == je->m->nrow) return rc;
  const double *q, *v;
  maximal_state(je, y, &q, &v);
  rc = ks_maximal_output_loads(&je->out, t, q, v, f->load, err);
  return rc == 1 ? 0 : rc;
}

/* Free the engine (after its integrator). */
static void destroy(void *data) {
  ks_joint_engine *je = data;
  if (!je) return;
  ks_jlinsol_free(&je->ls);
  ks_jtree_free(&je->T);
  free(je->ud);
  free(je->qbody);
  free(je->lam); free(je->Z); free(je->S); free(je->piv); free(je->acc); free(je->wu);
  free(je->qmax); free(je->vmax); free(je->vdot); free(je->qprev);
  free(je->s0); free(je->pb); free(je->pdu); free(je->pdq);
  ks_jrank_free(&je->prk);
  ks_jelim_free(&je->E);
  ks_jelim_free(&je->EI);
  ks_jloops_free(&je->L);
  ks_maximal_output_free(&je->out);
  free(je);
}

