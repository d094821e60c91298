/* IDA's Newton iteration with our convergence test (lib/src
 * newton_convergence.c) on scalar problems. The test function the module
 * installs in SUNDIALS' Newton solver is called directly with one-unknown
 * corrections whose weighted norms are known, against the rule of
 * newton_convergence.h worked out by hand:
 *   after attach or a matrix refresh ss = 20; the first iteration accepts
 *   when max(ss, floor) |δ| <= tol (floor 0.1 by default, the caller's when
 *   set) or |δ| <= 1e-8 tol; later ones measure rate = (|δ_m| / |δ_0|)^(1/m),
 *   give up above 0.9 (recoverable) and accept when rate / (1 - rate) |δ| <= tol;
 *   with an absolute floor per unknown the norm uses 1 / (1/ewt + floor);
 * then a scalar DAE (y' = -y with an algebraic z = 2 y) integrated by IDA with
 * the iteration attached, against e^-t. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include "newton_convergence.h"
#include "testutil.h"

/* y' + y = 0, z - 2 y = 0 */
static int res(realtype t, N_Vector y, N_Vector yp, N_Vector r, void *data) {
  double *Y = N_VGetArrayPointer(y), *P = N_VGetArrayPointer(yp), *R = N_VGetArrayPointer(r);
  R[0] = P[0] + Y[0];
  R[1] = Y[1] - 2 * Y[0];
  (void)t;
  (void)data;
  return 0;
}

typedef struct {
  SUNNonlinearSolver nls;
  N_Vector ycor, del, ewt;
} probe;

/* The module's test at iteration m on correction d (one unknown), weight ewt. */
static int call(probe *p, int m, double d, double ewt, double tol) {
  SUNNonlinearSolverContent_Newton c = p->nls->content;
  c->curiter = m;
  N_VGetArrayPointer(p->del)[0] = d;
  N_VGetArrayPointer(p->ewt)[0] = ewt;
  return c->CTest(p->nls, p->ycor, p->del, tol, p->ewt, c->ctest_data);
}

static const char *name(int rc) {
  return rc == SUN_NLS_SUCCESS ? "SUCCESS" : rc == SUN_NLS_CONTINUE ? "CONTINUE" : rc == SUN_NLS_CONV_RECVR ? "CONV_RECVR" : "?";
}

#define EXPECT(m, d, ewt, tol, want)                                                                       \
  do {                                                                                                     \
    int rc_ = call(&p, m, d, ewt, tol);                                                                \
    CHECK(rc_ == (want), "iteration %d, |d| %g, ewt %g, tol %g: %s, expected %s (ss %g)", m, (double)(d), \
          (double)(ewt), (double)(tol), name(rc_), name(want), t.ss);                                      \
  } while (0)

static void check_rule(SUNContext ctx) {
  N_Vector y = N_VNew_Serial(2, ctx);
  N_VConst(0.0, y);
  void *ida = IDACreate(ctx);
  N_Vector yp = N_VClone(y);
  N_VConst(0.0, yp);
  IDAInit(ida, res, 0.0, y, yp);
  /* the module's test on a scalar: one-unknown vectors */
  N_Vector s = N_VNew_Serial(1, ctx);
  ks_newton_convergence t;
  memset(&t, 0, sizeof t);
  CHECK(!ks_newton_convergence_attach(&t, ida, y, ctx), "attach");
  CHECK(t.ss == 20.0 && t.ss_floor == 0.1, "after attach: ss %g, floor %g (expected 20, 0.1)", t.ss, t.ss_floor);
  probe p = {t.nls, N_VClone(s), N_VClone(s), N_VClone(s)};
  N_VConst(0.0, p.ycor);

  /* fresh matrix: ss = 20 */
  EXPECT(0, 0.06, 1.0, 1.0, SUN_NLS_CONTINUE); /* 20 x 0.06 = 1.2 > 1 */
  CHECK(t.oldnrm == 0.06, "oldnrm %g", t.oldnrm);
  EXPECT(0, 0.05, 1.0, 1.0, SUN_NLS_SUCCESS); /* 20 x 0.05 = 1: accepted (<=) */
  /* rate: (0.0006 / 0.05)^(1/1) = 0.012, ss = 0.012 / 0.988 */
  EXPECT(1, 0.0006, 1.0, 7.0e-6, SUN_NLS_CONTINUE); /* 0.012146 x 6e-4 = 7.29e-6 > 7e-6 */
  EXPECT(1, 0.0006, 1.0, 7.3e-6, SUN_NLS_SUCCESS);
  double want_ss = 0.012 / 0.988;
  CHECK(fabs(t.ss - want_ss) < 1e-15, "ss after iteration 1: %.17g, expected %.17g", t.ss, want_ss);
  /* two iterations in: rate = (|d_2| / |d_0|)^(1/2) = (0.0125 / 0.05)^(1/2) = 0.5, ss = 1 */
  EXPECT(2, 0.0125, 1.0, 0.0125, SUN_NLS_SUCCESS);
  CHECK(fabs(t.ss - 1.0) < 1e-15, "ss after iteration 2: %.17g, expected 1", t.ss);
  EXPECT(2, 0.0125, 1.0, 0.0124, SUN_NLS_CONTINUE);
  /* divergence: rate (0.046 / 0.05) = 0.92 > 0.9 */
  EXPECT(1, 0.046, 1.0, 1.0, SUN_NLS_CONV_RECVR);
  EXPECT(1, 0.044, 1.0, 1.0, SUN_NLS_SUCCESS); /* rate 0.88: ss 7.33, 0.323 <= 1 */

  /* the floor on the first iteration: measured ss 0.01 would accept 50 x tol, the floor 0.1 only 10 x */
  EXPECT(0, 1.0, 1.0, 1.0, SUN_NLS_CONTINUE); /* oldnrm 1 */
  EXPECT(1, 0.01, 1.0, 1.0, SUN_NLS_SUCCESS); /* rate 0.01, ss = 1/99 */
  CHECK(fabs(t.ss - 1.0 / 99) < 1e-15, "ss %.17g, expected 1/99", t.ss);
  EXPECT(0, 9.9, 1.0, 1.0, SUN_NLS_SUCCESS);  /* 0.1 x 9.9 <= 1 */
  EXPECT(0, 10.1, 1.0, 1.0, SUN_NLS_CONTINUE); /* 0.1 x 10.1 > 1, though ss 1/99 x 10.1 < 1 */
  /* a tiny first correction is accepted outright */
  ks_newton_convergence_matrix_updated(&t);
  CHECK(t.ss == 20.0, "after a refresh: ss %g", t.ss);
  EXPECT(0, 1e-9, 1.0, 1.0, SUN_NLS_SUCCESS); /* <= 1e-8 tol */
  EXPECT(0, 2e-8, 1.0, 1.0, SUN_NLS_SUCCESS); /* 20 x 2e-8 <= 1 */
  EXPECT(0, 0.2, 1.0, 1.0, SUN_NLS_CONTINUE); /* 20 x 0.2 = 4 */
  /* the weights: |d| ewt */
  EXPECT(0, 0.2, 0.25, 1.0, SUN_NLS_SUCCESS); /* 20 x 0.05 = 1 */
  EXPECT(0, 0.2, 0.26, 1.0, SUN_NLS_CONTINUE);

  /* an absolute floor: weight 1 / (1/ewt + floor) = 1 / (4 + 6) for ewt 0.25, floor 6 */
  N_Vector fl = N_VClone(s);
  N_VConst(6.0, fl);
  CHECK(!ks_newton_convergence_set_floor(&t, fl), "set_floor");
  ks_newton_convergence_matrix_updated(&t);
  EXPECT(0, 0.5, 0.25, 1.0, SUN_NLS_SUCCESS);  /* 20 x 0.5 / 10 = 1 */
  EXPECT(0, 0.52, 0.25, 1.0, SUN_NLS_CONTINUE); /* 1.04 */
  CHECK(fabs(t.oldnrm - 0.052) < 1e-16, "oldnrm with the floor: %.17g, expected 0.052", t.oldnrm);
  /* later iterations keep the first iteration's weights (ewt is the same within a solve) */
  EXPECT(1, 0.26, 123.0, 1.0, SUN_NLS_SUCCESS); /* with the first's weights 0.026: rate 0.5, ss 1 */
  CHECK(fabs(t.ss - 1.0) < 1e-15, "ss with the floor: %.17g, expected 1", t.ss);

  /* the caller's floor on ss is kept */
  ks_newton_convergence_free(&t);
  IDAFree(&ida);
  ida = IDACreate(ctx);
  IDAInit(ida, res, 0.0, y, yp);
  memset(&t, 0, sizeof t);
  t.ss_floor = 0.5;
  CHECK(!ks_newton_convergence_attach(&t, ida, y, ctx) && t.ss_floor == 0.5, "caller's floor: %g", t.ss_floor);
  p.nls = t.nls;
  EXPECT(0, 1.0, 1.0, 1.0, SUN_NLS_CONTINUE);
  EXPECT(1, 0.001, 1.0, 1.0, SUN_NLS_SUCCESS);
  EXPECT(0, 2.0, 1.0, 1.0, SUN_NLS_SUCCESS);  /* 0.5 x 2 <= 1 */
  EXPECT(0, 2.1, 1.0, 1.0, SUN_NLS_CONTINUE);
  ks_newton_convergence_free(&t);
  IDAFree(&ida);
  /* a floor so high that only the 1e-8 tol rule can accept a first correction */
  ida = IDACreate(ctx);
  IDAInit(ida, res, 0.0, y, yp);
  memset(&t, 0, sizeof t);
  t.ss_floor = 1e10;
  CHECK(!ks_newton_convergence_attach(&t, ida, y, ctx), "attach");
  p.nls = t.nls;
  EXPECT(0, 1e-8, 1.0, 1.0, SUN_NLS_SUCCESS);  /* <= 1e-8 tol, though 1e10 x 1e-8 > 1 */
  EXPECT(0, 2e-8, 1.0, 1.0, SUN_NLS_CONTINUE); /* 200 > 1 */
  ks_newton_convergence_free(&t);
  CHECK(t.nls == NULL && t.w == NULL && t.floor == NULL, "free");
  IDAFree(&ida);
  N_VDestroy(fl);
  N_VDestroy(p.ycor);
  N_VDestroy(p.del);
  N_VDestroy(p.ewt);
  N_VDestroy(s);
  N_VDestroy(y);
  N_VDestroy(yp);
}

/* The Newton matrix [[c_j + 1, 0], [-2, 1]] solved exactly (matrix-embedded). */
static void *g_ida;
static SUNLinearSolver_Type ls_type(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_MATRIX_EMBEDDED; }
static int ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  realtype cj = 1;
  IDAGetCurrentCj(g_ida, &cj);
  double *X = N_VGetArrayPointer(x), *B = N_VGetArrayPointer(b);
  X[0] = B[0] / (cj + 1);
  X[1] = B[1] + 2 * X[0];
  (void)S; (void)A; (void)tol;
  return 0;
}
static int ls_free(SUNLinearSolver S) { SUNLinSolFreeEmpty(S); return 0; }

/* A scalar DAE through IDA with the iteration attached, against e^-t. */
static void check_run(SUNContext ctx) {
  N_Vector y = N_VNew_Serial(2, ctx), yp = N_VClone(y), id = N_VClone(y);
  double *Y = N_VGetArrayPointer(y), *P = N_VGetArrayPointer(yp), *I = N_VGetArrayPointer(id);
  Y[0] = 1; Y[1] = 2; P[0] = -1; P[1] = 0; I[0] = 1; I[1] = 0;
  void *ida = IDACreate(ctx);
  IDAInit(ida, res, 0.0, y, yp);
  IDASStolerances(ida, 1e-10, 1e-12);
  IDASetId(ida, id);
  g_ida = ida;
  SUNLinearSolver LS = SUNLinSolNewEmpty(ctx);
  LS->ops->gettype = ls_type;
  LS->ops->solve = ls_solve;
  LS->ops->free = ls_free;
  CHECK(!IDASetLinearSolver(ida, LS, NULL), "IDASetLinearSolver");
  ks_newton_convergence t;
  memset(&t, 0, sizeof t);
  CHECK(!ks_newton_convergence_attach(&t, ida, y, ctx), "attach");
  double worst = 0;
  for (int k = 1; k <= 10; k++) {
    realtype tret;
    int flag = IDASolve(ida, 0.5 * k, &tret, y, yp, IDA_NORMAL);
    CHECK(flag >= 0, "IDASolve: %d", flag);
    worst = fmax(worst, fmax(fabs(Y[0] - exp(-tret)), fabs(Y[1] - 2 * exp(-tret))));
  }
  long nni = 0, nst = 0, ncf = 0;
  IDAGetNumNonlinSolvIters(ida, &nni);
  IDAGetNumSteps(ida, &nst);
  IDAGetNumNonlinSolvConvFails(ida, &ncf);
  CHECK(worst < 1e-8, "y' = -y to t = 5: error %g", worst);
  CHECK(nni >= nst && ncf == 0, "%ld Newton iterations for %ld steps, %ld convergence failures", nni, nst, ncf);
  printf("newton_convergence: y' = -y to t = 5 in %ld steps, %ld Newton iterations; error %.2e\n", nst, nni, worst);
  IDAFree(&ida);
  ks_newton_convergence_free(&t);
  SUNLinSolFree(LS);
  N_VDestroy(y);
  N_VDestroy(yp);
  N_VDestroy(id);
}

int main(void) {
  SUNContext ctx;
  SUNContext_Create(NULL, &ctx);
  check_rule(ctx);
  check_run(ctx);
  SUNContext_Free(&ctx);
  return tu_result("newton_convergence");
}
