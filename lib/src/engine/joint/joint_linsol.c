/* Matrix-embedded SUNLinearSolver of the joint-coordinate engine: O(N) Newton
 * solves through the articulated-body factorisation of M(q), or the exact
 * dense finite-difference Newton matrix (see joint_linsol.h). */
#include "engine/joint/joint_linsol.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ida/ida.h>
#include <nvector/nvector_serial.h>

#include "solver/klu_solver.h"
#include "base/spatial.h"
#include "base/tuning.h"

/* LAPACK LU. */
void dgesv_(const int *n, const int *nrhs, double *a, const int *lda, int *ipiv, double *b, const int *ldb,
            int *info);
void dgetrf_(const int *m, const int *n, double *a, const int *lda, int *ipiv, int *info);
void dgetrs_(const char *trans, const int *n, const int *nrhs, const double *a, const int *lda,
             const int *ipiv, double *b, const int *ldb, int *info, size_t len);

/* Below this order LU is done here: a LAPACK call on the loop rows' 2 x 2 or 6 x 6
 * matrices costs more in argument checks and dispatch than the arithmetic. */
#define SMALL_LU 8

/* dgetrf_ (square, lda = n): partial pivoting, first largest |a|, multipliers by the
 * reciprocal pivot, right-looking updates in the order of LAPACK's (reference) dgetrf2, so
 * the factors are LAPACK's. Pivots 1-based; info as LAPACK's. */
static void lu_factor(int n, double *A, int *piv, int *info) {
  if (n > SMALL_LU) {
    dgetrf_(&n, &n, A, &n, piv, info);
    return;
  }
  *info = 0;
  for (int k = 0; k < n; k++) {
    int p = k;
    double amax = fabs(A[(size_t)k * n + k]);
    for (int i = k + 1; i < n; i++)
      if (fabs(A[(size_t)k * n + i]) > amax) {
        amax = fabs(A[(size_t)k * n + i]);
        p = i;
      }
    piv[k] = p + 1;
    double pk = A[(size_t)k * n + p];
    if (pk != 0) {
      if (p != k)
        for (int j = 0; j < n; j++) {
          double t = A[(size_t)j * n + k];
          A[(size_t)j * n + k] = A[(size_t)j * n + p];
          A[(size_t)j * n + p] = t;
        }
      double *col = A + (size_t)k * n;
      if (fabs(pk) >= DBL_MIN) {
        double r = 1.0 / pk;
        for (int i = k + 1; i < n; i++) col[i] *= r;
      } else {
        for (int i = k + 1; i < n; i++) col[i] /= pk;
      }
    } else if (!*info) {
      *info = k + 1;
    }
    for (int j = k + 1; j < n; j++) {
      double *cj = A + (size_t)j * n, u = -cj[k];
      for (int i = k + 1; i < n; i++) cj[i] += u * A[(size_t)k * n + i];
    }
  }
}

/* dgetrs_ "N" (lda = ldb = n) on factors of lu_factor. */
static void lu_solve(int n, int nrhs, const double *A, const int *piv, double *B, int *info) {
  if (n > SMALL_LU) {
    dgetrs_("N", &n, &nrhs, A, &n, piv, B, &n, info, 1);
    return;
  }
  *info = 0;
  for (int c = 0; c < nrhs; c++) {
    double *b = B + (size_t)c * n;
    for (int k = 0; k < n; k++) {
      int p = piv[k] - 1;
      if (p != k) {
        double t = b[k];
        b[k] = b[p];
        b[p] = t;
      }
    }
    for (int k = 0; k < n; k++)
      if (b[k] != 0)
        for (int i = k + 1; i < n; i++) b[i] -= b[k] * A[(size_t)k * n + i];
    for (int k = n - 1; k >= 0; k--)
      if (b[k] != 0) {
        b[k] /= A[(size_t)k * n + k];
        for (int i = 0; i < k; i++) b[i] -= b[k] * A[(size_t)k * n + i];
      }
  }
}

/* Content of a solver. */
static ks_jlinsol *content(SUNLinearSolver S) { return (ks_jlinsol *)S->content; }

static SUNLinearSolver_Type ls_gettype(SUNLinearSolver S) {
  (void)S;
  return SUNLINEARSOLVER_MATRIX_EMBEDDED;
}

static SUNLinearSolver_ID ls_getid(SUNLinearSolver S) {
  (void)S;
  return SUNLINEARSOLVER_CUSTOM;
}

/* Nothing to do: refreshes happen in solve (IDA never calls setup for a
 * matrix-embedded solver; if it does, the next solve refreshes). */
static int ls_setup(SUNLinearSolver S, SUNMatrix A) {
  (void)A;
  content(S)->fresh = 0;
  return SUNLS_SUCCESS;
}

static int ls_numiters(SUNLinearSolver S) {
  (void)S;
  return 0;
}

/* Free the solver shell (the content belongs to the engine). */
static int ls_free(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

/* Whether the matrix is due for a refresh: IDA reported a convergence or
 * error-test failure since the last one, or d->every steps passed, or this
 * step attempt needs a second Newton iteration while the matrix is older than
 * the attempt (slow convergence: refresh rather than iterate on). */
static int refresh_due(ks_jlinsol *d, int every) {
  long k[3] = {0, 0, 0};
  IDAGetNumSteps(d->ida, &k[0]);
  IDAGetNumNonlinSolvConvFails(d->ida, &k[1]);
  IDAGetNumErrTestFails(d->ida, &k[2]);
  int second = k[0] == d->last_step && d->key[0] != k[0]; /* second solve of an attempt, old matrix */
  int due = k[0] >= d->key[0] + every || k[0] < d->key[0] || k[1] != d->key[1] || k[2] != d->key[2] || second;
  d->last_step = k[0];
  if (due) memcpy(d->key, k, sizeof k);
  return due;
}

/* Dense mode: the exact Newton matrix ∂F/∂y + c_j ∂F/∂ẏ by forward
 * differences at IDA's current iterate, LU-factored. */
static int dense_refresh(ks_jlinsol *d, double cj) {
  N_Vector yv = NULL, ypv = NULL;
  realtype t = 0;
  IDAGetCurrentY(d->ida, &yv);
  IDAGetCurrentYp(d->ida, &ypv);
  IDAGetCurrentTime(d->ida, &t);
  const double *y = N_VGetArrayPointer(yv), *yp = N_VGetArrayPointer(ypv);
  int n = (int)d->ny;
  memcpy(d->ytmp, y, sizeof(double) * (size_t)n);
  memcpy(d->yptmp, yp, sizeof(double) * (size_t)n);
  if (d->res(d->res_data, t, y, yp, d->F0)) return SUNLS_PACKAGE_FAIL_REC;
  for (int k = 0; k < n; k++) {
    double inc = 1.5e-8 * fmax(1.0, fabs(y[k]));
    d->ytmp[k] = y[k] + inc;
    d->yptmp[k] = yp[k] + cj * inc;
    int rc = d->res(d->res_data, t, d->ytmp, d->yptmp, d->F1);
    d->ytmp[k] = y[k];
    d->yptmp[k] = yp[k];
    d->nres_fd++;
    if (rc) return SUNLS_PACKAGE_FAIL_REC;
    double *col = d->J + (size_t)k * n;
    for (int i = 0; i < n; i++) col[i] = (d->F1[i] - d->F0[i]) / inc;
    if (strstr(d->dense_drop, "u_u") && k >= d->off_u && k < d->off_mu) { /* keep c_j M only */
      d->ytmp[k] = y[k] + inc;
      d->res(d->res_data, t, d->ytmp, d->yptmp, d->F1);
      d->ytmp[k] = y[k];
      for (int i = d->off_u; i < d->off_mu; i++) col[i] -= (d->F1[i] - d->F0[i]) / inc;
    }
  }
  int info = 0;
  const char *drop = d->dense_drop;
  if (drop[0]) { /* experiments: zero blocks of the exact matrix (see joint_linsol.h) */
    int nq = d->off_u, nu = d->off_mu - d->off_u;
    const char *nm[3] = {"lam_q", "u_q", "q_q"};
    int rr[3][2] = {{d->off_lam, d->off_lam + d->nc}, {nq, nq + nu}, {0, nq}};
    for (int b = 0; b < 3; b++) {
      if (!strstr(drop, nm[b])) continue;
      for (int c = 0; c < nq; c++)
        for (int r = rr[b][0]; r < rr[b][1]; r++) d->J[(size_t)c * n + r] = (b == 2 && r == c) ? cj : 0;
    }
  }
  dgetrf_(&n, &n, d->J, &n, d->ipiv, &info);
  d->cj_fact = cj;
  return info ? SUNLS_PACKAGE_FAIL_REC : SUNLS_SUCCESS;
}

/* World position of the point at body-axes offset s on body b (ground: s itself),
 * at the tree's current poses. */
static void body_point(const ks_jtree *T, int b, const double s[3], double x[3]) {
  if (b < 0) {
    memcpy(x, s, 3 * sizeof(double));
    return;
  }
  int i = T->body_node[b];
  const double *R = T->xR + 9 * i, *r = T->xr + 3 * i;
  for (int a = 0; a < 3; a++) x[a] = r[a] + R[3 * a] * s[0] + R[3 * a + 1] * s[1] + R[3 * a + 2] * s[2];
}

/* Relative velocity G_s v = J_x2 v − J_x1 v of spring s's points for speeds v. */
static void spring_G(const ks_jlinsol *d, int s, const double *v, double g[3]) {
  const ks_model *m = d->T->m;
  int k = d->sp_force[s];
  double v1[3], v2[3];
  ks_jtree_point_velocity_f(d->T, m->force_body[2 * k], d->sp_x + 6 * s, v, v1);
  ks_jtree_point_velocity_f(d->T, m->force_body[2 * k + 1], d->sp_x + 6 * s + 3, v, v2);
  for (int a = 0; a < 3; a++) g[a] = v2[a] - v1[a];
}

/* tau += G_sᵀ f: force f on the second point, −f on the first. */
static void spring_Gt(const ks_jlinsol *d, int s, const double f[3], double *tau) {
  const ks_model *m = d->T->m;
  int k = d->sp_force[s];
  double nf[3] = {-f[0], -f[1], -f[2]};
  ks_jtree_point_force_f(d->T, m->force_body[2 * k + 1], d->sp_x + 6 * s + 3, f, tau);
  ks_jtree_point_force_f(d->T, m->force_body[2 * k], d->sp_x + 6 * s, nf, tau);
}

/* Spring terms of the Newton matrix at the factorisation's state (y): each spring's
 * points, damping C = c n nᵀ and stiffness S = k n nᵀ + (T/L)(I − n nᵀ) +
 * (c/L) n ḋᵀ (I − n nᵀ) (∂ of the force along n T by the point offset d), then
 * Z = M⁻¹ Gᵀ and H = G Z column by column (3 per spring). */
static void springs_refresh(ks_jlinsol *d, const double *y) {
  ks_jtree *T = d->T;
  const ks_model *m = T->m;
  const double *u = y + d->off_u;
  int n3 = 3 * d->ns;
  for (int s = 0; s < d->ns; s++) {
    int k = d->sp_force[s];
    double *x1 = d->sp_x + 6 * s, *x2 = x1 + 3, dd[3], dv[3], nn[3];
    body_point(T, m->force_body[2 * k], m->force_point + 6 * k, x1);
    body_point(T, m->force_body[2 * k + 1], m->force_point + 6 * k + 3, x2);
    spring_G(d, s, u, dv);
    for (int a = 0; a < 3; a++) dd[a] = x2[a] - x1[a];
    double L = sqrt(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]);
    double *C = d->sp_C + 9 * s, *Sk = d->sp_S + 9 * s;
    memset(C, 0, 9 * sizeof(double));
    memset(Sk, 0, 9 * sizeof(double));
    if (!(L > 0)) continue;
    double ks = m->force_spring[3 * k], cs = m->force_spring[3 * k + 1], l0 = m->force_spring[3 * k + 2];
    for (int a = 0; a < 3; a++) nn[a] = dd[a] / L;
    double ndv = nn[0] * dv[0] + nn[1] * dv[1] + nn[2] * dv[2], ten = ks * (L - l0) + cs * ndv;
    double pdv[3], w1[3], w2[3], wm[3], nw[3]; /* (I − n nᵀ) ḋ; mean angular velocity */
    for (int a = 0; a < 3; a++) pdv[a] = dv[a] - nn[a] * ndv;
    ks_jtree_body_omega_f(T, m->force_body[2 * k], u, w1);
    ks_jtree_body_omega_f(T, m->force_body[2 * k + 1], u, w2);
    for (int a = 0; a < 3; a++) wm[a] = 0.5 * (w1[a] + w2[a]);
    ks_vec3_cross(nw, wm, nn); /* nᵀ [ω]x = (ω x n)ᵀ ... as a row: (n x ω)ᵀ = −nw */
    for (int a = 0; a < 3; a++)
      for (int c = 0; c < 3; c++) {
        double P = (a == c) - nn[a] * nn[c];
        C[3 * a + c] = cs * nn[a] * nn[c];
        Sk[3 * a + c] = ks * nn[a] * nn[c] + ten / L * P + cs / L * nn[a] * pdv[c] - cs * nn[a] * nw[c];
      }
  }
  for (int col = 0; col < n3; col++) {
    double *z = d->Z + (size_t)col * T->nu, e[3] = {0, 0, 0};
    e[col % 3] = 1;
    memset(z, 0, sizeof(double) * (size_t)T->nu);
    spring_Gt(d, col / 3, e, z);
    ks_jtree_solve(T, z, z);
    for (int s = 0; s < d->ns; s++) spring_G(d, s, z, d->H + (size_t)col * n3 + 3 * s);
  }
}

/* The push-through identity's small system for the caller's H = G Z:
 * W = blockdiag(C/c_j + S/c_j²), h = (I + H W)⁻¹ G xu, and w = W h into
 * d->sp_A[0 .. 3 ns) (the LU factors there are not needed after the solve).
 * 0 or SUNLS_PACKAGE_FAIL_REC. */
static int springs_pushthrough(ks_jlinsol *d, double cj, const double *H, const double *xu) {
  int n3 = 3 * d->ns, one = 1, info = 0;
  double *W = d->sp_W, *A = d->sp_A, *h = d->sp_h;
  for (int s = 0; s < d->ns; s++)
    for (int a = 0; a < 9; a++) W[9 * s + a] = d->sp_C[9 * s + a] / cj + d->sp_S[9 * s + a] / (cj * cj);
  for (int c = 0; c < n3; c++) /* A = I + H W, column-major */
    for (int r = 0; r < n3; r++) {
      int s = c / 3, bc = c % 3;
      double v = r == c ? 1.0 : 0.0;
      for (int a = 0; a < 3; a++) v += H[(size_t)(3 * s + a) * n3 + r] * W[9 * s + 3 * a + bc];
      A[(size_t)c * n3 + r] = v;
    }
  for (int s = 0; s < d->ns; s++) spring_G(d, s, xu, h + 3 * s);
  dgesv_(&n3, &one, A, &n3, d->sp_piv, h, &n3, &info);
  if (info) return SUNLS_PACKAGE_FAIL_REC;
  for (int s = 0; s < d->ns; s++)
    for (int a = 0; a < 3; a++)
      A[3 * s + a] = W[9 * s + 3 * a] * h[3 * s] + W[9 * s + 3 * a + 1] * h[3 * s + 1] + W[9 * s + 3 * a + 2] * h[3 * s + 2];
  return 0;
}

/* xu := (M + Gᵀ W G)⁻¹ (xu) for W = blockdiag(C/c_j + S/c_j²), by the push-through
 * identity (M + Gᵀ W G)⁻¹ = M⁻¹ − Z W (I + H W)⁻¹ G M⁻¹; xu holds M⁻¹ r on entry. */
static int springs_correct(ks_jlinsol *d, double cj, double *xu) {
  if (springs_pushthrough(d, cj, d->H, xu)) return SUNLS_PACKAGE_FAIL_REC;
  const double *w = d->sp_A;
  for (int c = 0; c < 3 * d->ns; c++) {
    const double *z = d->Z + (size_t)c * d->T->nu;
    for (int k = 0; k < d->T->nu; k++) xu[k] -= z[k] * w[c];
  }
  return 0;
}

/* t = K⁺ b_q: the speeds of a coordinate change b_q (identity on angles and
 * displacements, 2 G(p) on quaternions). */
static void kplus(const ks_jtree *T, const double *y, const double *b, double *t) {
  for (int i = 0; i < T->n; i++) {
    int oq = T->node_qadr[i], ou = T->node_uadr[i], nl = T->node_nlin[i];
    for (int k = 0; k < nl; k++) t[ou + k] = b[oq + k];
    if (T->node_quat[i] < 0) continue;
    double G[12];
    ks_quat_gmat(G, y + oq + nl);
    const double *bp = b + oq + nl;
    for (int a = 0; a < 3; a++) t[ou + nl + a] = 2 * (G[4 * a] * bp[0] + G[4 * a + 1] * bp[1] + G[4 * a + 2] * bp[2] + G[4 * a + 3] * bp[3]);
  }
}

/* b_u − Σ_s G_sᵀ S_s G_s t / c_j into r: the q-block's coupling through the
 * spring stiffness, t the speeds of the q-block's right-hand side (kplus, plus
 * J_cᵀ δμ_c with loops). */
static void springs_rhs(ks_jlinsol *d, double cj, const double *t, const double *b, double *r) {
  ks_jtree *T = d->T;
  memcpy(r, b + d->off_u, sizeof(double) * (size_t)T->nu);
  for (int s = 0; s < d->ns; s++) {
    double g[3], f[3];
    const double *Sk = d->sp_S + 9 * s;
    spring_G(d, s, t, g);
    for (int a = 0; a < 3; a++) f[a] = -(Sk[3 * a] * g[0] + Sk[3 * a + 1] * g[1] + Sk[3 * a + 2] * g[2]) / cj;
    spring_Gt(d, s, f, r);
  }
}

/* J_c v (nc) with the dense J_c. */
static void jc_mul(const ks_jlinsol *d, const double *v, double *out) {
  size_t nu = (size_t)d->T->nu;
  for (int k = 0; k < d->nc; k++) {
    const double *Jr = d->L->Jc + nu * (size_t)k;
    double s = 0;
    for (size_t i = 0; i < nu; i++) s += Jr[i] * v[i];
    out[k] = s;
  }
}

/* out += J_cᵀ c (nu) with the dense J_c. */
static void jct_add(const ks_jlinsol *d, const double *c, double *out) {
  size_t nu = (size_t)d->T->nu;
  for (int k = 0; k < d->nc; k++) {
    const double *Jr = d->L->Jc + nu * (size_t)k;
    for (size_t i = 0; i < nu; i++) out[i] += Jr[i] * c[k];
  }
}

/* Ĥ v (nc): the change of the row velocities J_c u along the coordinate change
 * q ⊕ K v, at the refresh's (q, u), by a forward difference (one O(N) positions and
 * velocities sweep). Overwrites the tree's pose and twist stages (the
 * factorisation keeps its own copies). */
static void hdir(ks_jlinsol *d, const double *v, double *out) {
  ks_jtree *T = d->T;
  int nc = d->nc;
  double vn = 0, qn = 1;
  for (int i = 0; i < T->nu; i++) vn = fmax(vn, fabs(v[i]));
  for (int i = 0; i < T->nq; i++) qn = fmax(qn, fabs(d->qref[i]));
  if (!(vn > 0)) {
    memset(out, 0, sizeof(double) * (size_t)nc);
    return;
  }
  double eps = 1e-7 * qn / vn;
  ks_jtree_qdot(T, d->qref, v, d->qtmp);
  for (int i = 0; i < T->nq; i++) d->qtmp[i] = d->qref[i] + eps * d->qtmp[i];
  ks_jtree_positions(T, d->qtmp);
  ks_jloops_rows(d->L);
  ks_jtree_velocities(T, d->qtmp, d->uref);
  ks_jloops_velocity(d->L, out);
  for (int k = 0; k < nc; k++) out[k] = (out[k] - d->vref[k]) / eps;
}

/* Loop rows at a refresh (the tree's poses are the factorisation's, y IDA's
 * iterate): J_c, the LU of J_c J_cᵀ, Ĥ J_cᵀ; the Schur complements become stale. */
static int loops_refresh(ks_jlinsol *d, const double *y) {
  ks_jloops *L = d->L;
  ks_jtree *T = d->T;
  int nc = d->nc, info = 0;
  size_t nu = (size_t)T->nu;
  ks_jloops_rows(L);
  ks_jloops_jacobian(L);
  for (int a = 0; a < nc; a++)
    for (int c = 0; c <= a; c++) {
      const double *Ja = L->Jc + nu * (size_t)a, *Jb = L->Jc + nu * (size_t)c;
      double s = 0;
      for (size_t i = 0; i < nu; i++) s += Ja[i] * Jb[i];
      d->Gc[(size_t)c * nc + a] = d->Gc[(size_t)a * nc + c] = s;
    }
  lu_factor(nc, d->Gc, d->Gc_piv, &info);
  if (info) return SUNLS_PACKAGE_FAIL_REC;
  ks_jloops_free_mobility(L, d->s0);
  memcpy(d->qref, y, sizeof(double) * (size_t)T->nq);
  memcpy(d->uref, y + d->off_u, sizeof(double) * nu);
  if (!ks_jtree_at(T, d->qref, d->uref)) /* usually the last residual's twists already */
    ks_jtree_velocities(T, d->qref, d->uref);
  ks_jloops_velocity(L, d->vref);
  if (d->hfull)
    for (int k = 0; k < nc; k++) hdir(d, L->Jc + nu * (size_t)k, d->HJ + (size_t)k * nc);
  d->cj_S = 0;
  d->cj_S2 = 0;
  return 0;
}

/* For c_j: Y = A⁻¹ J_cᵀ (without springs A = c_j M: Y = M⁻¹ J_cᵀ once per
 * refresh, c_j applied as ysc = 1/c_j), Ĥ Y, then the reduced system of the
 * λ rows, S2 = (J_c + Ĥ/c_j) Y ysc − (Ĥ J_cᵀ/c_j) (J_c J_cᵀ)⁻¹ J_c Y ysc, LU. */
static int loops_schur(ks_jlinsol *d, double cj) {
  ks_jtree *T = d->T;
  int nc = d->nc, info = 0, ncol = nc;
  size_t nu = (size_t)T->nu, nn = (size_t)nc * nc;
  double key = d->ns ? cj : 1.0;
  if (d->cj_S != key) {
    for (int k = 0; k < nc; k++) {
      double *yk = d->Y + nu * (size_t)k;
      memcpy(yk, d->L->Jc + nu * (size_t)k, sizeof(double) * nu);
      ks_jtree_solve(T, yk, yk);
      if (d->ns) {
        for (size_t i = 0; i < nu; i++) yk[i] /= cj;
        if (springs_correct(d, cj, yk)) return SUNLS_PACKAGE_FAIL_REC;
      }
      jc_mul(d, yk, d->Sc + (size_t)k * nc);
      if (d->hfull) hdir(d, yk, d->HY + (size_t)k * nc);
    }
    ks_jrank_update(&d->rk, d->Sc, d->ns ? cj : 1.0, d->s0); /* with springs c_j Sc ~ J_c M⁻¹ J_cᵀ */
    d->cj_S = key;
    d->cj_S2 = 0;
  }
  if (!d->hfull) { /* S2 = Sc ysc: factor Sc once per Y (ysc applied in the solve), no GB */
    if (d->cj_S2 == key) return 0;
    memcpy(d->S2, d->Sc, sizeof(double) * nn);
    lu_factor(nc, d->S2, d->S2_piv, &info);
    if (info) return SUNLS_PACKAGE_FAIL_REC;
    d->cj_S2 = key;
    return 0;
  }
  if (d->cj_S2 == cj) return 0;
  double ysc = d->ns ? 1.0 : 1.0 / cj;
  for (size_t k = 0; k < nn; k++) d->GB[k] = d->Sc[k] * ysc;
  lu_solve(nc, ncol, d->Gc, d->Gc_piv, d->GB, &info); /* (J_c J_cᵀ)⁻¹ J_c Y ysc */
  if (info) return SUNLS_PACKAGE_FAIL_REC;
  for (int c = 0; c < nc; c++)
    for (int r = 0; r < nc; r++) {
      double v = d->Sc[(size_t)c * nc + r] * ysc;
      if (d->hfull) {
        v += d->HY[(size_t)c * nc + r] / cj * ysc;
        for (int k = 0; k < nc; k++) v -= d->HJ[(size_t)k * nc + r] / cj * d->GB[(size_t)c * nc + k];
      }
      d->S2[(size_t)c * nc + r] = v;
    }
  lu_factor(nc, d->S2, d->S2_piv, &info);
  if (info) return SUNLS_PACKAGE_FAIL_REC;
  d->cj_S2 = cj;
  return 0;
}

static int approx_solve(ks_jlinsol *d, double cj, const double *y, const double *b, double *x);

/* The reduced formulation's refresh: the closure rows at the factorisation's
 * poses, both eliminations, the rows' ρ for the error weights, the state Ĥ is
 * differenced at. */
static int loops_refresh_reduced(ks_jlinsol *d, const double *y) {
  ks_jtree *T = d->T;
  ks_jloops_rows(d->L);
  if (ks_jelim_factor(d->E) || ks_jelim_factor(d->EI)) return SUNLS_PACKAGE_FAIL_REC;
  memcpy(d->rk.rho, d->E->rho, sizeof(double) * (size_t)d->nc);
  d->rk.rho_min = d->E->rho_min;
  int n3 = 3 * d->ns;
  for (int col = 0; col < n3; col++) { /* K0⁻¹ [Gᵀ e; 0] and G of its u part */
    double *z = d->ZK + (size_t)col * T->nu, e[3] = {0, 0, 0};
    e[col % 3] = 1;
    memset(z, 0, sizeof(double) * (size_t)T->nu);
    spring_Gt(d, col / 3, e, z);
    memset(d->lt, 0, sizeof(double) * (size_t)d->nc);
    ks_jelim_solve(d->E, z, d->lt, z, d->LK + (size_t)col * d->nc);
    for (int s = 0; s < d->ns; s++) spring_G(d, s, z, d->HK + (size_t)col * n3 + 3 * s);
  }
  d->rk.checks++;
  memcpy(d->qref, y, sizeof(double) * (size_t)T->nq);
  memcpy(d->uref, y + d->off_u, sizeof(double) * (size_t)T->nu);
  if (!ks_jtree_at(T, d->qref, d->uref)) ks_jtree_velocities(T, d->qref, d->uref);
  ks_jloops_velocity(d->L, d->vref);
  return 0;
}

/* (x_u, x_λ) := K'⁻¹ r for K' = [M + Gᵀ W G, −J_cᵀ; J_c, 0], W = C/c_j + S/c_j²,
 * from x = K0⁻¹ r on entry (K0 without the springs), by the push-through
 * identity K'⁻¹ = K0⁻¹ − ZK W (I + HK W)⁻¹ [G 0] K0⁻¹. */
static int springs_kkt_correct(ks_jlinsol *d, double cj, double *xu, double *xl) {
  if (springs_pushthrough(d, cj, d->HK, xu)) return SUNLS_PACKAGE_FAIL_REC;
  const double *w = d->sp_A;
  for (int c = 0; c < 3 * d->ns; c++) {
    const double *z = d->ZK + (size_t)c * d->T->nu, *l = d->LK + (size_t)c * d->nc;
    for (int k = 0; k < d->T->nu; k++) xu[k] -= z[k] * w[c];
    for (int k = 0; k < d->nc; k++) xl[k] -= l[k] * w[c];
  }
  return 0;
}

/* The loop block of approx_solve by KKT solves (ks_jlinsol_init_loops_reduced):
 * δu0 = (c_j M)⁻¹ b_u, then with t = K⁺ b_q
 *   g = (J_c J_cᵀ)⁻¹ (c_j b_μc − J_c t − J_c δu0), Ĥ (t + δu0 + J_cᵀ g),
 *   [c_j M, −J_cᵀ; J_c, 0] [δu; δλ] = [b_u; b_λ − Ĥ (...) / c_j],
 *   δμ_c = (J_c J_cᵀ)⁻¹ (c_j b_μc − J_c t − J_c δu);
 * leaves δu, δλ, δμ_c in x and w = δu + J_cᵀ δμ_c. */
static int loops_solve_reduced(ks_jlinsol *d, double cj, const double *y, const double *b, double *x, double *w) {
  ks_jtree *T = d->T;
  int nc = d->nc;
  size_t nu = (size_t)T->nu;
  double *t = d->lt, *xu = x + d->off_u, *xlam = x + d->off_lam, *xmuc = x + d->off_muc;
  double *jt = d->lr, *ju = d->lr + nc, *ha = d->lr + 2 * nc, *g = d->lr + 3 * nc;
  kplus(T, y, b, t);
  if (d->ns) springs_rhs(d, cj, t, b, d->bu2); /* b_u − Gᵀ S G t / c_j */
  else memcpy(d->bu2, b + d->off_u, sizeof(double) * nu);
  ks_jtree_solve(T, d->bu2, xu);
  for (size_t k = 0; k < nu; k++) xu[k] /= cj;
  if (d->ns && springs_correct(d, cj, xu)) return SUNLS_PACKAGE_FAIL_REC;
  ks_jelim_rows_times(d->E, t, jt);
  ks_jelim_rows_times(d->E, xu, ju);
  for (int k = 0; k < nc; k++) ha[k] = cj * b[d->off_muc + k] - jt[k] - ju[k];
  memset(w, 0, sizeof(double) * nu);
  ks_jelim_solve(d->EI, w, ha, w, g); /* w = J_cᵀ g */
  for (size_t k = 0; k < nu; k++) w[k] += t[k] + xu[k];
  hdir(d, w, ha);
  for (int k = 0; k < nc; k++) ha[k] = b[d->off_lam + k] - ha[k] / cj;
  for (size_t k = 0; k < nu; k++) w[k] = d->bu2[k] / cj;
  ks_jelim_solve(d->E, w, ha, xu, xlam); /* (M + Gᵀ W G) δu − J_cᵀ (δλ / c_j) = b_u / c_j */
  if (d->ns && springs_kkt_correct(d, cj, xu, xlam)) return SUNLS_PACKAGE_FAIL_REC;
  for (int k = 0; k < nc; k++) xlam[k] *= cj;
  ks_jelim_rows_times(d->E, xu, ju);
  for (int k = 0; k < nc; k++) ha[k] = cj * b[d->off_muc + k] - jt[k] - ju[k];
  memset(w, 0, sizeof(double) * nu);
  ks_jelim_solve(d->EI, w, ha, w, xmuc); /* w = J_cᵀ δμ_c */
  for (size_t k = 0; k < nu; k++) w[k] += xu[k];
  return 0;
}

/* Solve J x = b with the approximate (recursive) or exact (dense) Newton matrix. */
static int ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector xv, N_Vector bv, realtype tol) {
  (void)A;
  (void)tol;
  ks_jlinsol *d = content(S);
  ks_jtree *T = d->T;
  realtype cj = 1;
  IDAGetCurrentCj(d->ida, &cj);
  int moved = refresh_due(d, d->mode == KS_JNEWTON_RECURSIVE && d->every > 1 ? d->every : 1);
  double *x = N_VGetArrayPointer(xv);
  const double *b = N_VGetArrayPointer(bv);
  d->nsolve++;
  if (d->mode == KS_JNEWTON_DENSE_FD) {
    if (moved || !d->fresh || cj != d->cj_fact) {
      int rc = dense_refresh(d, cj);
      if (rc) return rc;
      d->fresh = 1;
      d->nrefresh++;
    }
    int n = (int)d->ny, one = 1, info = 0;
    memcpy(x, b, sizeof(double) * (size_t)n);
    dgetrs_("N", &n, &one, d->J, &n, d->ipiv, x, &n, &info, 1);
    return info ? SUNLS_PACKAGE_FAIL_REC : SUNLS_SUCCESS;
  }
  N_Vector yv = NULL;
  IDAGetCurrentY(d->ida, &yv);
  const double *y = N_VGetArrayPointer(yv);
  if (moved || !d->fresh || d->mode == KS_JNEWTON_RECURSIVE_EVERY) {
    if (memcmp(T->qpos, y, sizeof(double) * (size_t)T->nq)) /* the last residual was elsewhere */
      ks_jtree_positions(T, y);
    if (ks_jtree_factor(T)) return SUNLS_PACKAGE_FAIL_REC;
    if (d->ns) springs_refresh(d, y);
    if (d->L && (d->E ? loops_refresh_reduced(d, y) : loops_refresh(d, y))) return SUNLS_PACKAGE_FAIL_REC;
    d->fresh = 1;
    d->nrefresh++;
  }
  return approx_solve(d, cj, y, b, x);
}

/* x = P⁻¹ b with the kept terms P of the Newton matrix (the recursive modes). */
static int approx_solve(ks_jlinsol *d, double cj, const double *y, const double *b, double *x) {
  ks_jtree *T = d->T;
  /* c_j M δu = b_u, or with springs (c_j M + Gᵀ (C + S/c_j) G) δu = b_u − Gᵀ S G t / c_j,
   * t = K⁺ b_q (+ J_cᵀ δμ_c with loops) */
  double *xu = x + d->off_u, *xmu = x + d->off_mu;
  const double *bu = b + d->off_u, *bmu = b + d->off_mu;
  const double *w = xu; /* the speeds whose K w enters δq */
  if (d->L && d->E) {
    if (loops_solve_reduced(d, cj, y, b, x, d->lw)) return SUNLS_PACKAGE_FAIL_REC;
    w = d->lw;
  } else if (d->L) {
    /* with the loop rows (F_λ: (J_c + Ĥ/c_j) δu + Ĥ (t + J_cᵀ δμ_c)/c_j = b_λ − ..., see
     * ks_jlinsol_init_loops): δu = δu0 + Y δλ, δμ_c from J_c J_cᵀ, δλ from S2 */
    int nc = d->nc, info = 0;
    size_t nu = (size_t)T->nu;
    double *t = d->lt, *xmuc = x + d->off_muc, *xlam = x + d->off_lam;
    double *jt = d->lr, *ju = d->lr + nc, *ha = d->lr + 2 * nc, *g = d->lr + 3 * nc;
    kplus(T, y, b, t);
    if (loops_schur(d, cj)) return SUNLS_PACKAGE_FAIL_REC;
    if (d->ns) {
      springs_rhs(d, cj, t, b, xu);
      ks_jtree_solve(T, xu, xu);
    } else {
      ks_jtree_solve(T, bu, xu);
    }
    for (size_t k = 0; k < nu; k++) xu[k] /= cj;
    if (d->ns && springs_correct(d, cj, xu)) return SUNLS_PACKAGE_FAIL_REC;
    jc_mul(d, t, jt);
    jc_mul(d, xu, ju);
    for (int k = 0; k < nc; k++) g[k] = cj * b[d->off_muc + k] - jt[k] - ju[k];
    lu_solve(nc, 1, d->Gc, d->Gc_piv, g, &info);
    if (info) return SUNLS_PACKAGE_FAIL_REC;
    for (size_t k = 0; k < nu; k++) d->lw[k] = t[k] + xu[k];
    if (!d->hfull) jct_add(d, g, d->lw); /* Ĥ (t + δu0 + J_cᵀ g): the δλ parts are O(h u / L) */
    hdir(d, d->lw, ha);
    for (int k = 0; k < nc; k++) xlam[k] = b[d->off_lam + k] - ha[k] / cj - ju[k];
    if (d->hfull)
      for (int r = 0; r < nc; r++) {
        double v = 0;
        for (int k = 0; k < nc; k++) v += d->HJ[(size_t)k * nc + r] * g[k];
        xlam[r] -= v / cj;
      }
    lu_solve(nc, 1, d->S2, d->S2_piv, xlam, &info);
    if (info) return SUNLS_PACKAGE_FAIL_REC;
    double ysc = d->ns ? 1.0 : 1.0 / cj;
    if (d->hfull) {
      for (int r = 0; r < nc; r++) {
        double v = g[r];
        for (int k = 0; k < nc; k++) v -= d->GB[(size_t)k * nc + r] * xlam[k];
        xmuc[r] = v;
      }
    } else { /* S2 = Sc ysc was factored as Sc: δλ = Sc⁻¹ rhs / ysc; δμ_c = g − ysc (J_c J_cᵀ)⁻¹ Sc δλ */
      for (int k = 0; k < nc; k++) xlam[k] /= ysc;
      for (int r = 0; r < nc; r++) {
        double v = 0;
        for (int k = 0; k < nc; k++) v += d->Sc[(size_t)k * nc + r] * xlam[k];
        xmuc[r] = v * ysc;
      }
      lu_solve(nc, 1, d->Gc, d->Gc_piv, xmuc, &info);
      if (info) return SUNLS_PACKAGE_FAIL_REC;
      for (int r = 0; r < nc; r++) xmuc[r] = g[r] - xmuc[r];
    }
    for (int k = 0; k < nc; k++) {
      const double *yk = d->Y + nu * (size_t)k;
      double c = xlam[k] * ysc;
      for (size_t i = 0; i < nu; i++) xu[i] += yk[i] * c;
    }
    memcpy(d->lw, xu, sizeof(double) * nu);
    jct_add(d, xmuc, d->lw); /* w = δu + J_cᵀ δμ_c */
    w = d->lw;
  } else {
    if (d->ns) {
      kplus(T, y, b, d->sp_t);
      springs_rhs(d, cj, d->sp_t, b, xu);
      ks_jtree_solve(T, xu, xu);
    } else {
      ks_jtree_solve(T, bu, xu);
    }
    for (int k = 0; k < T->nu; k++) xu[k] /= cj;
    if (d->ns && springs_correct(d, cj, xu)) return SUNLS_PACKAGE_FAIL_REC;
  }
  /* c_j δq − K w − 2 p δμ = b_q, 2 pᵀ δp = b_μ */
  ks_jtree_qdot(T, y, w, x);
  for (int i = 0; i < T->n; i++) {
    int oq = T->node_qadr[i], nl = T->node_nlin[i], kq = T->node_quat[i];
    for (int k = 0; k < nl; k++) x[oq + k] = (b[oq + k] + x[oq + k]) / cj;
    if (kq < 0) continue;
    const double *p = y + oq + nl;
    double *xp = x + oq + nl, r[4], pr = 0, pp = 0;
    for (int a = 0; a < 4; a++) {
      r[a] = b[oq + nl + a] + xp[a];
      pr += p[a] * r[a];
      pp += p[a] * p[a];
    }
    double dmu = (cj * bmu[kq] - 2 * pr) / (4 * pp);
    xmu[kq] = dmu;
    for (int a = 0; a < 4; a++) xp[a] = (r[a] + 2 * p[a] * dmu) / cj;
  }
  return SUNLS_SUCCESS;
}

static const struct _generic_SUNLinearSolver_Ops jlinsol_ops = {
    .gettype = ls_gettype, .getid = ls_getid, .setup = ls_setup,
    .solve = ls_solve, .numiters = ls_numiters, .free = ls_free};

/* The SUNLinearSolver on content d. */
SUNLinearSolver ks_jlinsol_new(SUNContext ctx, ks_jlinsol *d) {
  SUNLinearSolver S = ks_linsol_new(ctx, d, &jlinsol_ops);
  if (!S) return NULL;
  snprintf(d->dense_drop, sizeof d->dense_drop, "%s", ks_tuning_from_env().joint_dense_drop);
  d->fresh = 0;
  return S;
}

/* Switch mode (allocating the dense workspaces for the exact one). */
int ks_jlinsol_set_mode(ks_jlinsol *d, int mode) {
  if (mode == KS_JNEWTON_DENSE_FD && !d->J) {
    size_t n = (size_t)d->ny;
    d->J = malloc(sizeof(double) * n * n);
    if (!d->F0) {
      d->F0 = malloc(sizeof(double) * (n + 1));
      d->F1 = malloc(sizeof(double) * (n + 1));
      d->ytmp = malloc(sizeof(double) * (n + 1));
      d->yptmp = malloc(sizeof(double) * (n + 1));
    }
    d->ipiv = malloc(sizeof(int) * n);
    if (!d->J || !d->F0 || !d->F1 || !d->ytmp || !d->yptmp || !d->ipiv) {
      ks_jlinsol_free(d);
      return KS_ERR_MEMORY;
    }
  }
  d->mode = mode;
  d->fresh = 0;
  return 0;
}

/* Carry the model's springs in the Newton matrix (at most KS_JLINSOL_MAX_SPRINGS). */
int ks_jlinsol_init_springs(ks_jlinsol *d) {
  const ks_model *m = d->T->m;
  int ns = 0;
  for (int k = 0; k < m->nforce; k++)
    if (m->force_type[k] == KS_FORCE_SPRING && (m->force_spring[3 * k] > 0 || m->force_spring[3 * k + 1] > 0) &&
        (m->force_body[2 * k] >= 0 || m->force_body[2 * k + 1] >= 0))
      ns++;
  d->ns_model = ns;
  if (ns == 0 || ns > KS_JLINSOL_MAX_SPRINGS) return 0;
  if (!ks_tuning_from_env().joint_springs) return 0; /* experiments: drop them */
  size_t n3 = 3 * (size_t)ns, nu = (size_t)d->T->nu + 1;
  d->sp_force = malloc(sizeof(int) * (size_t)ns);
  d->sp_x = malloc(sizeof(double) * 6 * (size_t)ns);
  d->sp_C = malloc(sizeof(double) * 9 * (size_t)ns);
  d->sp_S = malloc(sizeof(double) * 9 * (size_t)ns);
  d->sp_W = malloc(sizeof(double) * 9 * (size_t)ns);
  d->Z = malloc(sizeof(double) * n3 * nu);
  d->H = malloc(sizeof(double) * n3 * n3);
  d->sp_A = malloc(sizeof(double) * n3 * n3);
  d->sp_h = malloc(sizeof(double) * n3);
  d->sp_t = malloc(sizeof(double) * nu);
  d->sp_piv = malloc(sizeof(int) * n3);
  if (!d->sp_force || !d->sp_x || !d->sp_C || !d->sp_S || !d->sp_W || !d->Z || !d->H || !d->sp_A || !d->sp_h ||
      !d->sp_t || !d->sp_piv)
    return KS_ERR_MEMORY;
  ns = 0;
  for (int k = 0; k < m->nforce; k++)
    if (m->force_type[k] == KS_FORCE_SPRING && (m->force_spring[3 * k] > 0 || m->force_spring[3 * k + 1] > 0) &&
        (m->force_body[2 * k] >= 0 || m->force_body[2 * k + 1] >= 0))
      d->sp_force[ns++] = k;
  d->ns = ns;
  return 0;
}

/* Carry the loop-closure rows of L in the recursive Newton matrix. */
int ks_jlinsol_init_loops(ks_jlinsol *d, ks_jloops *L, int off_lam, int off_muc) {
  if (!L || L->nc == 0) return 0;
  size_t nc = (size_t)L->nc, nu = (size_t)d->T->nu + 1;
  d->L = L;
  d->nc = L->nc;
  d->off_lam = off_lam;
  d->off_muc = off_muc;
  d->Y = malloc(sizeof(double) * nu * nc);
  d->Sc = malloc(sizeof(double) * nc * nc);
  d->Gc = malloc(sizeof(double) * nc * nc);
  d->s0 = malloc(sizeof(double) * nc);
  if (ks_jrank_init(&d->rk, L->nc)) return KS_ERR_MEMORY;
  d->Sc_piv = malloc(sizeof(int) * nc);
  d->Gc_piv = malloc(sizeof(int) * nc);
  d->lt = malloc(sizeof(double) * nu);
  d->lw = malloc(sizeof(double) * nu);
  d->lr = malloc(sizeof(double) * 4 * nc);
  d->HJ = malloc(sizeof(double) * nc * nc);
  d->HY = malloc(sizeof(double) * nc * nc);
  d->S2 = malloc(sizeof(double) * nc * nc);
  d->GB = malloc(sizeof(double) * nc * nc);
  d->S2_piv = malloc(sizeof(int) * nc);
  d->qref = malloc(sizeof(double) * ((size_t)d->T->nq + 1));
  d->qtmp = malloc(sizeof(double) * ((size_t)d->T->nq + 1));
  d->uref = malloc(sizeof(double) * nu);
  d->vref = malloc(sizeof(double) * nc);
  d->cj_S = d->cj_S2 = 0;
  d->hfull = ks_tuning_from_env().joint_hfull; /* experiments */
  if (!d->Y || !d->Sc || !d->Gc || !d->s0 || !d->Sc_piv || !d->Gc_piv || !d->lt || !d->lw || !d->lr || !d->HJ || !d->HY ||
      !d->S2 || !d->GB || !d->S2_piv || !d->qref || !d->qtmp || !d->uref || !d->vref)
    return KS_ERR_MEMORY;
  return 0;
}

/* Carry the loop rows by elimination (the reduced formulation): only O(nc + nu) workspaces. */
int ks_jlinsol_init_loops_reduced(ks_jlinsol *d, ks_jloops *L, ks_jelim *E, ks_jelim *EI, int off_lam, int off_muc) {
  if (!L || L->nc == 0) return 0;
  size_t nc = (size_t)L->nc, nu = (size_t)d->T->nu + 1;
  d->L = L;
  d->E = E;
  d->EI = EI;
  d->nc = L->nc;
  d->off_lam = off_lam;
  d->off_muc = off_muc;
  memset(&d->rk, 0, sizeof d->rk);
  d->rk.nc = L->nc;
  d->rk.rho_lam = ks_tuning_from_env().joint_rho_lam;
  d->rk.rho_min = 1;
  d->rk.rho = malloc(sizeof(double) * nc);
  d->lt = malloc(sizeof(double) * nu);
  d->lw = malloc(sizeof(double) * nu);
  d->lr = malloc(sizeof(double) * 4 * nc);
  d->qref = malloc(sizeof(double) * ((size_t)d->T->nq + 1));
  d->qtmp = malloc(sizeof(double) * ((size_t)d->T->nq + 1));
  d->uref = malloc(sizeof(double) * nu);
  d->vref = malloc(sizeof(double) * nc);
  d->bu2 = malloc(sizeof(double) * nu);
  size_t n3 = 3 * (size_t)d->ns + 1;
  d->ZK = malloc(sizeof(double) * nu * n3);
  d->LK = malloc(sizeof(double) * nc * n3);
  d->HK = malloc(sizeof(double) * n3 * n3);
  if (!d->rk.rho || !d->lt || !d->lw || !d->lr || !d->qref || !d->qtmp || !d->uref || !d->vref || !d->bu2 || !d->ZK ||
      !d->LK || !d->HK)
    return KS_ERR_MEMORY;
  for (size_t k = 0; k < nc; k++) d->rk.rho[k] = 1;
  return 0;
}

/* Make the next solve refresh. */
void ks_jlinsol_invalidate(ks_jlinsol *d) { d->fresh = 0; }

/* Free the dense and spring workspaces. */
void ks_jlinsol_free(ks_jlinsol *d) {
  free(d->J); free(d->F0); free(d->F1); free(d->ytmp); free(d->yptmp); free(d->ipiv);
  d->J = d->F0 = d->F1 = d->ytmp = d->yptmp = NULL;
  d->ipiv = NULL;
  free(d->sp_force); free(d->sp_x); free(d->sp_C); free(d->sp_S); free(d->sp_W); free(d->Z); free(d->H);
  free(d->sp_A); free(d->sp_h); free(d->sp_t); free(d->sp_piv);
  d->sp_force = d->sp_piv = NULL;
  d->sp_x = d->sp_C = d->sp_S = d->sp_W = d->Z = d->H = d->sp_A = d->sp_h = d->sp_t = NULL;
  d->ns = 0;
  free(d->Y); free(d->Sc); free(d->Gc); free(d->Sc_piv); free(d->Gc_piv); free(d->lt); free(d->lw); free(d->lr);
  free(d->HJ); free(d->HY); free(d->S2); free(d->GB); free(d->S2_piv); free(d->qref); free(d->qtmp); free(d->uref);
  free(d->vref); free(d->s0); free(d->ZK); free(d->LK); free(d->HK); free(d->bu2);
  d->ZK = d->LK = d->HK = d->bu2 = NULL;
  ks_jrank_free(&d->rk);
  d->s0 = NULL;
  d->Y = d->Sc = d->Gc = d->lt = d->lw = d->lr = d->HJ = d->HY = d->S2 = d->GB = NULL;
  d->qref = d->qtmp = d->uref = d->vref = NULL;
  d->Sc_piv = d->Gc_piv = d->S2_piv = NULL;
  d->L = NULL;
  d->nc = 0;
}
