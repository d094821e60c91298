/* The joint path's Newton solver (lib/src joint_linsol.c) inside a real IDA
 * run: a chain (revolute, spherical, prismatic, universal; gravity)
 * integrated by IDA on the joint residual of joint_linsol.h written here from
 * the tree's recursions (F_q = q̇ - K u - 2 p μ, F_u = M u̇ + C - f,
 * F_μ = |p|² - 1), with a spy linear solver that hands every solve to the
 * module and checks it at IDA's own iterate and c_j:
 *   the recursive mode's backward error in the documented matrix
 *   [[c_j I, -K, -2P], [0, c_j M, 0], [2Pᵀ, 0, 0]] assembled from inverse-
 *   dynamics columns (M), q̇ columns (K) and the quaternion (P);
 *   the dense mode's backward error in the exact Newton matrix
 *   ∂F/∂y + c_j ∂F/∂ẏ by central differences of the residual;
 *   the dropped terms (exact minus documented matrix) stay O(1) while c_j
 *   runs from 1e9 down (beside c_j M);
 * and the run's end state against a fourth-order Runge-Kutta integration of
 * the tree's forward dynamics; the solver's counters. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>

#include "joint_linsol.h"
#include "joint_tree.h"
#include "spatial.h"
#include "testutil.h"

static const char chain_scene[] =
    "{\"name\": \"chain\", \"gravity\": [0, -9.81, 0], \"bodies\": [\n"
    " {\"name\": \"A\", \"mass\": 1.0, \"inertia\": [0.002, 0.08, 0.08]},\n"
    " {\"name\": \"B\", \"mass\": 0.8, \"inertia\": [0.03, 0.05, 0.04, 0.002, 0, 0.001]},\n"
    " {\"name\": \"C\", \"mass\": 0.5, \"inertia\": [0.01, 0.02, 0.015]},\n"
    " {\"name\": \"D\", \"mass\": 0.6, \"inertia\": [0.02, 0.025, 0.03]}],\n"
    " \"joints\": [\n"
    " {\"name\": \"j1\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"A\","
    "  \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"q0\": 0.4, \"u0\": 1.0},\n"
    " {\"name\": \"j2\", \"type\": \"spherical\", \"parent\": \"A\", \"child\": \"B\","
    "  \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [-0.3, 0, 0]},"
    "  \"q0\": [0.9689124217106447, 0.14844237555271375, 0.19792316740361837, 0], \"u0\": [0.5, -1.0, 2.0]},\n"
    " {\"name\": \"j3\", \"type\": \"prismatic\", \"parent\": \"B\", \"child\": \"C\","
    "  \"parent_frame\": {\"position\": [0.3, 0, 0], \"rotation\": [0.7071067811865476, 0, 0.7071067811865476, 0]},"
    "  \"child_frame\": {\"position\": [0, 0, -0.2]}, \"q0\": 0.1, \"u0\": -0.3},\n"
    " {\"name\": \"j4\", \"type\": \"universal\", \"parent\": \"C\", \"child\": \"D\","
    "  \"parent_frame\": {\"position\": [0, 0.1, 0.1]}, \"child_frame\": {\"position\": [-0.2, 0, 0]},"
    "  \"q0\": [0.3, -0.2], \"u0\": [0.7, 0.4]}],\n"
    " \"forces\": [], \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}\n";

typedef struct {
  const ks_model *m;
  ks_jtree Tres, Tref, Tls; /* the residual's, the reference's, the solver's */
  int nq, nu, nquat, ny;
  ks_jlinsol ls, dense;   /* the module's recursive and dense solvers */
  SUNLinearSolver S, Sd;
  void *ida;
  int checks;             /* solves checked */
  long solves;
  double worst_rec, worst_dense, worst_dropped; /* backward errors; largest dropped entry */
  double cj_min, cj_max;
  double *P, *J, *F0, *F1, *yt, *ypt, *e, *t0, *col;
} fixture;

/* The joint residual of joint_linsol.h on tree T. */
static void residual_on(fixture *f, ks_jtree *T, const double *y, const double *yp, double *F) {
  const double *q = y, *u = y + f->nq, *mu = y + f->nq + f->nu;
  ks_jtree_positions(T, q);
  ks_jtree_velocities(T, q, u);
  ks_jtree_applied(T, 0.0);
  ks_jtree_inverse_dynamics(T, q, u, yp + f->nq, F + f->nq);
  ks_jtree_qdot(T, q, u, F);
  for (int k = 0; k < f->nq; k++) F[k] = yp[k] - F[k];
  for (int k = 0; k < f->nquat; k++) {
    int i = T->quat_node[k];
    const double *p = q + T->node_qadr[i] + T->node_nlin[i];
    double *Fp = F + T->node_qadr[i] + T->node_nlin[i];
    for (int a = 0; a < 4; a++) Fp[a] -= 2 * p[a] * mu[k];
    F[f->nq + f->nu + k] = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3] - 1;
  }
}

static int res_fn(void *data, double t, const double *y, const double *yp, double *F) {
  fixture *f = data;
  (void)t;
  residual_on(f, &f->Tres, y, yp, F);
  return 0;
}

static int ida_res(realtype t, N_Vector y, N_Vector yp, N_Vector r, void *data) {
  return res_fn(data, t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r));
}

/* Backward error of x in A x = b: |A x - b| / (|A| |x| + |b|), max norms. */
static double backward(int n, const double *A, const double *x, const double *b) {
  double r = 0, an = 0, xn = 0, bn = 0;
  for (int i = 0; i < n; i++) {
    double s = -b[i], a = 0;
    for (int k = 0; k < n; k++) {
      s += A[(size_t)k * n + i] * x[k];
      a += fabs(A[(size_t)k * n + i]);
    }
    r = fmax(r, fabs(s));
    an = fmax(an, a);
    xn = fmax(xn, fabs(x[i]));
    bn = fmax(bn, fabs(b[i]));
  }
  return r / (an * xn + bn);
}

static double rel(const double *a, const double *b, int n) {
  double d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    d = fmax(d, fabs(a[i] - b[i]));
    s = fmax(s, fabs(b[i]));
  }
  return s > 0 ? d / s : d;
}

/* The documented recursive matrix at y for c_j (column-major). */
static void recursive_matrix(fixture *f, const double *y, double cj, double *P) {
  ks_jtree *T = &f->Tref;
  int ny = f->ny, nq = f->nq, nu = f->nu;
  const double *q = y, *u = y + nq;
  memset(P, 0, sizeof(double) * (size_t)ny * ny);
  for (int k = 0; k < nq; k++) P[(size_t)k * ny + k] = cj;
  /* -K: columns of q̇ for unit speeds */
  memset(f->e, 0, sizeof(double) * (size_t)nu);
  for (int k = 0; k < nu; k++) {
    f->e[k] = 1;
    ks_jtree_qdot(T, q, f->e, f->col);
    f->e[k] = 0;
    for (int i = 0; i < nq; i++) P[(size_t)(nq + k) * ny + i] = -f->col[i];
  }
  /* c_j M: inverse-dynamics columns */
  ks_jtree_positions(T, q);
  ks_jtree_velocities(T, q, u);
  ks_jtree_applied(T, 0.0);
  ks_jtree_inverse_dynamics(T, q, u, f->e, f->t0);
  for (int k = 0; k < nu; k++) {
    f->e[k] = 1;
    ks_jtree_inverse_dynamics(T, q, u, f->e, f->col);
    f->e[k] = 0;
    for (int i = 0; i < nu; i++) P[(size_t)(nq + k) * ny + nq + i] = cj * (f->col[i] - f->t0[i]);
  }
  /* quaternions: -2p in F_q, 2pᵀ in F_μ */
  for (int k = 0; k < f->nquat; k++) {
    int i = T->quat_node[k], o = T->node_qadr[i] + T->node_nlin[i];
    for (int a = 0; a < 4; a++) {
      P[(size_t)(nq + nu + k) * ny + o + a] = -2 * y[o + a];
      P[(size_t)(o + a) * ny + nq + nu + k] = 2 * y[o + a];
    }
  }
}

/* The exact Newton matrix ∂F/∂y + c_j ∂F/∂ẏ by central differences. */
static void exact_matrix(fixture *f, const double *y, const double *yp, double cj, double *J) {
  int ny = f->ny;
  memcpy(f->yt, y, sizeof(double) * (size_t)ny);
  memcpy(f->ypt, yp, sizeof(double) * (size_t)ny);
  for (int k = 0; k < ny; k++) {
    double h = 1e-6 * fmax(1.0, fabs(y[k]));
    f->yt[k] = y[k] + h;
    f->ypt[k] = yp[k] + cj * h;
    residual_on(f, &f->Tref, f->yt, f->ypt, f->F1);
    f->yt[k] = y[k] - h;
    f->ypt[k] = yp[k] - cj * h;
    residual_on(f, &f->Tref, f->yt, f->ypt, f->F0);
    f->yt[k] = y[k];
    f->ypt[k] = yp[k];
    for (int i = 0; i < ny; i++) J[(size_t)k * ny + i] = (f->F1[i] - f->F0[i]) / (2 * h);
  }
}

/* ------------------------------------------------------------ the spy */

static SUNLinearSolver_Type spy_type(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_MATRIX_EMBEDDED; }
static SUNLinearSolver_ID spy_id(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_CUSTOM; }
static int spy_setup(SUNLinearSolver S, SUNMatrix A) {
  fixture *f = S->content;
  return f->S->ops->setup(f->S, A);
}

#define CHECKED_SOLVES 40

static int spy_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  fixture *f = S->content;
  f->solves++;
  if (f->checks < CHECKED_SOLVES) {
    realtype cj = 0, t = 0;
    N_Vector yv, ypv;
    IDAGetCurrentCj(f->ida, &cj);
    IDAGetCurrentY(f->ida, &yv);
    IDAGetCurrentYp(f->ida, &ypv);
    IDAGetCurrentTime(f->ida, &t);
    const double *y = N_VGetArrayPointer(yv), *yp = N_VGetArrayPointer(ypv), *bb = N_VGetArrayPointer(b);
    int ny = f->ny;
    /* the dense mode against the exact matrix: backward error (the matrix's
     * condition grows as c_j², 1e19 at IDA's first steps: forward errors mean
     * nothing there) */
    N_Vector x2 = N_VClone(x);
    ks_jlinsol_invalidate(&f->dense);
    int rc = f->Sd->ops->solve(f->Sd, A, x2, b, tol);
    CHECK(rc == 0, "dense solve: %d", rc);
    exact_matrix(f, y, yp, cj, f->J);
    double ed = backward(ny, f->J, N_VGetArrayPointer(x2), bb);
    CHECK(ed < 1e-10, "t %g c_j %g: dense mode's backward error in the exact matrix: %g", t, cj, ed);
    f->worst_dense = fmax(f->worst_dense, ed);
    /* the recursive mode against the documented matrix at this iterate */
    recursive_matrix(f, y, cj, f->P);
    ks_jlinsol_invalidate(&f->ls); /* M at this iterate (else: at the step attempt's first) */
    rc = f->S->ops->solve(f->S, A, x, b, tol);
    CHECK(rc == 0, "recursive solve: %d", rc);
    double er = backward(ny, f->P, N_VGetArrayPointer(x), bb);
    CHECK(er < 1e-14, "t %g c_j %g: recursive mode's backward error in [[c_j I, -K, -2P], [0, c_j M, 0], [2P^T, 0, 0]]: %g",
          t, cj, er);
    f->worst_rec = fmax(f->worst_rec, er);
    /* the dropped terms: exact minus recursive matrix, independent of c_j (O(1)
     * beside c_j M) */
    double dmax = 0, mmax = 0;
    for (int i = 0; i < ny * ny; i++) {
      dmax = fmax(dmax, fabs(f->J[i] - f->P[i]));
      mmax = fmax(mmax, fabs(f->P[i]));
    }
    f->worst_dropped = fmax(f->worst_dropped, dmax);
    f->cj_min = f->checks ? fmin(f->cj_min, cj) : cj;
    f->cj_max = fmax(f->cj_max, cj);
    N_VDestroy(x2);
    f->checks++;
    return rc;
  }
  return f->S->ops->solve(f->S, A, x, b, tol);
}

static int spy_free(SUNLinearSolver S) {
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return 0;
}

/* ------------------------------------------------------------ reference motion */

/* ẋ = (K u, forward dynamics) for x = (q, u). */
static void ode(fixture *f, const double *x, double *dx) {
  ks_jtree_qdot(&f->Tref, x, x + f->nq, dx);
  CHECK(!ks_jtree_forward_dynamics(&f->Tref, 0.0, x, x + f->nq, dx + f->nq), "forward dynamics");
}

static void rk4(fixture *f, double *x, double tend, int steps) {
  int n = f->nq + f->nu;
  double h = tend / steps, *k1 = malloc(sizeof(double) * n * 5), *k2 = k1 + n, *k3 = k2 + n, *k4 = k3 + n, *xt = k4 + n;
  for (int s = 0; s < steps; s++) {
    ode(f, x, k1);
    for (int i = 0; i < n; i++) xt[i] = x[i] + 0.5 * h * k1[i];
    ode(f, xt, k2);
    for (int i = 0; i < n; i++) xt[i] = x[i] + 0.5 * h * k2[i];
    ode(f, xt, k3);
    for (int i = 0; i < n; i++) xt[i] = x[i] + h * k3[i];
    ode(f, xt, k4);
    for (int i = 0; i < n; i++) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  free(k1);
}

int main(void) {
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  int rc = ks_scene_load_string(chain_scene, "chain", &sc, &err);
  if (!rc) rc = ks_model_compile(sc, &m, &err);
  CHECK(!rc, "scene: %s", err.text);
  if (rc) return tu_result("joint_linsol");
  fixture f;
  memset(&f, 0, sizeof f);
  f.m = m;
  CHECK(!ks_jtree_init(&f.Tres, m) && !ks_jtree_init(&f.Tref, m) && !ks_jtree_init(&f.Tls, m), "trees");
  f.nq = f.Tres.nq;
  f.nu = f.Tres.nu;
  f.nquat = f.Tres.nquat;
  f.ny = f.nq + f.nu + f.nquat;
  CHECK(f.nq == 8 && f.nu == 7 && f.nquat == 1, "chain: nq %d nu %d nquat %d", f.nq, f.nu, f.nquat);
  int ny = f.ny;
  f.P = malloc(sizeof(double) * ny * ny);
  f.J = malloc(sizeof(double) * ny * ny);
  f.F0 = malloc(sizeof(double) * ny);
  f.F1 = malloc(sizeof(double) * ny);
  f.yt = malloc(sizeof(double) * ny);
  f.ypt = malloc(sizeof(double) * ny);
  f.e = calloc(ny, sizeof(double));
  f.t0 = malloc(sizeof(double) * ny);
  f.col = malloc(sizeof(double) * ny);

  SUNContext ctx;
  SUNContext_Create(NULL, &ctx);
  N_Vector yy = N_VNew_Serial(ny, ctx), yp = N_VNew_Serial(ny, ctx), id = N_VNew_Serial(ny, ctx);
  double *y = N_VGetArrayPointer(yy), *ypd = N_VGetArrayPointer(yp), *idd = N_VGetArrayPointer(id);
  /* the initial joint state (the scene's q0 / u0 in tree order), consistent ẏ */
  memset(y, 0, sizeof(double) * ny);
  for (int i = 0; i < f.Tres.n; i++) {
    int j = f.Tres.node_joint[i];
    const ks_scene_joint *jd = &sc->joints[j];
    memcpy(y + f.Tres.node_qadr[i], jd->q0, sizeof(double) * f.Tres.node_nq[i]);
    memcpy(y + f.nq + f.Tres.node_uadr[i], jd->u0, sizeof(double) * f.Tres.node_nu[i]);
  }
  memset(ypd, 0, sizeof(double) * ny);
  ode(&f, y, ypd);
  double *x0 = malloc(sizeof(double) * (f.nq + f.nu));
  memcpy(x0, y, sizeof(double) * (f.nq + f.nu));
  for (int i = 0; i < ny; i++) idd[i] = i < f.nq + f.nu ? 1.0 : 0.0;

  f.ida = IDACreate(ctx);
  CHECK(!IDAInit(f.ida, ida_res, 0.0, yy, yp), "IDAInit");
  IDASStolerances(f.ida, 1e-10, 1e-10);
  IDASetUserData(f.ida, &f);
  IDASetId(f.ida, id);
  IDASetSuppressAlg(f.ida, SUNTRUE);
  IDASetMaxNumSteps(f.ida, 100000);
  /* the module's solvers: recursive (IDA's), dense (checked beside it) */
  f.ls.T = &f.Tls;
  f.ls.ida = f.ida;
  f.ls.ny = ny;
  f.ls.off_u = f.nq;
  f.ls.off_mu = f.nq + f.nu;
  f.ls.res = res_fn;
  f.ls.res_data = &f;
  f.ls.every = 1;
  f.dense = f.ls;
  CHECK(!ks_jlinsol_set_mode(&f.ls, KS_JNEWTON_RECURSIVE) && !ks_jlinsol_set_mode(&f.dense, KS_JNEWTON_DENSE_FD),
        "modes");
  f.S = ks_jlinsol_new(ctx, &f.ls);
  f.Sd = ks_jlinsol_new(ctx, &f.dense);
  SUNLinearSolver spy = SUNLinSolNewEmpty(ctx);
  spy->ops->gettype = spy_type;
  spy->ops->getid = spy_id;
  spy->ops->setup = spy_setup;
  spy->ops->solve = spy_solve;
  spy->ops->free = spy_free;
  spy->content = &f;
  CHECK(!IDASetLinearSolver(f.ida, spy, NULL), "IDASetLinearSolver");

  const double tend = 0.5;
  realtype tret = 0;
  int flag = IDASolve(f.ida, tend, &tret, yy, yp, IDA_NORMAL);
  CHECK(flag >= 0 && fabs(tret - tend) < 1e-12, "IDASolve: flag %d at t = %g", flag, tret);
  long steps = 0, iters = 0;
  IDAGetNumSteps(f.ida, &steps);
  IDAGetNumNonlinSolvIters(f.ida, &iters);
  CHECK(f.checks == CHECKED_SOLVES, "%d solves checked", f.checks);
  CHECK(f.ls.nsolve == f.solves, "recursive solver: %ld solves, the spy saw %ld", f.ls.nsolve, f.solves);
  CHECK(f.ls.nrefresh >= steps && f.ls.nrefresh <= f.ls.nsolve, "recursive solver: %ld refreshes for %ld steps, %ld solves",
        f.ls.nrefresh, steps, f.ls.nsolve);
  CHECK(f.dense.nsolve == CHECKED_SOLVES && f.dense.nrefresh == CHECKED_SOLVES && f.dense.nres_fd == (long)CHECKED_SOLVES * ny,
        "dense solver: %ld solves, %ld refreshes, %ld residuals", f.dense.nsolve, f.dense.nrefresh, f.dense.nres_fd);
  CHECK(f.worst_dropped < 100 && f.cj_max > 1e8 && f.cj_min < 1e5, "the dropped terms: entries up to %g for c_j %g .. %g",
        f.worst_dropped, f.cj_min, f.cj_max);
  printf("joint_linsol: %ld steps, %ld Newton iterations, %ld solves (%ld refreshes); checked %d: recursive %.2e, "
         "dense %.2e (backward errors), dropped terms up to %.3g for c_j %.3g .. %.3g\n", steps, iters, f.solves,
         f.ls.nrefresh, f.checks, f.worst_rec, f.worst_dense, f.worst_dropped, f.cj_min, f.cj_max);
  /* the end state against RK4 of the forward dynamics */
  rk4(&f, x0, tend, 5000);
  double e = rel(y, x0, f.nq + f.nu);
  CHECK(e < 1e-7, "end state vs RK4: %g", e);
  printf("joint_linsol: end state vs RK4 %.2e\n", e);

  IDAFree(&f.ida);
  SUNLinSolFree(spy);
  SUNLinSolFree(f.S);
  SUNLinSolFree(f.Sd);
  ks_jlinsol_free(&f.ls);
  ks_jlinsol_free(&f.dense);
  N_VDestroy(yy);
  N_VDestroy(yp);
  N_VDestroy(id);
  SUNContext_Free(&ctx);
  ks_jtree_free(&f.Tres);
  ks_jtree_free(&f.Tref);
  ks_jtree_free(&f.Tls);
  free(f.P); free(f.J); free(f.F0); free(f.F1); free(f.yt); free(f.ypt); free(f.e); free(f.t0);
  free(f.col); free(x0);
  ks_model_free(&m);
  ks_scene_free(&sc);
  return tu_result("joint_linsol");
}
