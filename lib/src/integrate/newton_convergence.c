/* IDA's Newton iteration with our own convergence test (newton_convergence.h). */
#include "integrate/newton_convergence.h"

#include <math.h>
#include <stdlib.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

/* Largest rate before the iteration is called divergent (IDA's RATEMAX). */
#define RATE_MAX 0.9
/* ss after a Newton-matrix refresh, before a rate is measured (IDA's). */
#define SS_FRESH 20.0

/* Converged when ss x |δ| ≤ tol, with ss floored on the first iteration. */
static int convergence_test(SUNNonlinearSolver nls, N_Vector ycor, N_Vector del, realtype tol, N_Vector ewt,
                            void *data) {
  ks_newton_convergence *t = data;
  int m = 0;
  SUNNonlinSolGetCurIter(nls, &m);
  if (t->floor) {
    if (m == 0) { /* ewt is the same for every iteration of a solve */
      N_VInv(ewt, t->w);
      N_VLinearSum(1.0, t->w, 1.0, t->floor, t->w);
      N_VInv(t->w, t->w);
    }
    ewt = t->w;
  }
  double delnrm = N_VWrmsNorm(del, ewt);
  double ss = t->ss;
  if (m == 0) {
    t->oldnrm = delnrm;
    if (delnrm <= 1e-8 * tol) return SUN_NLS_SUCCESS;
    ss = fmax(ss, t->ss_floor);
  } else {
    double rate = pow(delnrm / t->oldnrm, 1.0 / m);
    if (rate > RATE_MAX) return SUN_NLS_CONV_RECVR;
    ss = t->ss = rate / (1.0 - rate);
  }
  (void)ycor;
  return ss * delnrm <= tol ? SUN_NLS_SUCCESS : SUN_NLS_CONTINUE;
}

/* Attach a Newton iteration with this convergence test to ida. */
int ks_newton_convergence_attach(ks_newton_convergence *t, void *ida, N_Vector y, SUNContext ctx) {
  t->ss = SS_FRESH;
  t->oldnrm = 0;
  if (t->ss_floor <= 0) t->ss_floor = 0.1; /* the caller's (ks_tuning.ss_floor) where set */
  t->nls = SUNNonlinSol_Newton(y, ctx);
  if (!t->nls) return -1;
  if (IDASetNonlinearSolver(ida, t->nls)) return -1;
  /* after IDASetNonlinearSolver, which installs IDA's own test */
  if (SUNNonlinSolSetConvTestFn(t->nls, convergence_test, t)) return -1;
  return 0;
}

/* The test's weights with an absolute floor per unknown. */
int ks_newton_convergence_set_floor(ks_newton_convergence *t, N_Vector floor) {
  if (!t->w) t->w = N_VClone(floor);
  if (!t->w) return -1;
  t->floor = floor;
  return 0;
}

/* The Newton matrix was just refreshed. */
void ks_newton_convergence_matrix_updated(ks_newton_convergence *t) { t->ss = SS_FRESH; }

/* Free the iteration. */
void ks_newton_convergence_free(ks_newton_convergence *t) {
  if (t->nls) SUNNonlinSolFree(t->nls);
  if (t->w) N_VDestroy(t->w);
  t->nls = NULL;
  t->w = t->floor = NULL;
}
