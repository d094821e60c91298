/* The explicit ERKStep driver (erk_driver.h). */
#include "integrate/erk_driver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>

#include "base/tuning.h"
#include "integrate/driver_report.h"
#include "integrate/error_weights.h"
#include "solver/parallel.h"

/* The Butcher table: Dormand–Prince 5(4) at every tolerance, by a
 * work–precision measurement on gen chain (N = 100 and 1000, 1 s, tip error
 * against an rtol 1e-11 BDF run, atol 1e-8; bench/results/erk.md): for each
 * tip error from 1e-6 down to 5e-10 DP5 needs the fewest right-hand sides
 * (N = 1000: 895 for 1.4e-6, 1441 for 4.2e-8, 2197 for 5.8e-10), Verner 6(5)
 * 1.3-3.5x more (2846 for 1.3e-6, 3903 for 4.5e-8, with 44 error-test failures
 * at rtol 1e-4), Fehlberg 8(7) a flat ~2500 from rtol 1e-2 to 1e-8 (2479 for
 * 3.5e-10: it wins only below the errors DP5 reaches at rtol 1e-8). The long
 * chain's steps are set by stability more than accuracy (DP5: 101 steps at rtol
 * 1e-2, 140 at 1e-3), where DP5's real stability limit 3.31 per 6 new stages
 * (FSAL) beats Verner's 4.06 per 8 and Fehlberg's 5.0 per 13. */
int ks_erk_default_table(double rtol) {
  (void)rtol;
  return ARKODE_DORMAND_PRINCE_7_4_5;
}

/* Merson's 4(5) table (Hairer, Nørsett, Wanner I, II.4, table 4.1): five
 * stages, the fourth-order solution, the error against Merson's estimator. */
static ARKodeButcherTable merson_table(void) {
  const realtype c[5] = {0, 1.0 / 3, 1.0 / 3, 0.5, 1};
  const realtype A[25] = {0, 0, 0, 0, 0,
                          1.0 / 3, 0, 0, 0, 0,
                          1.0 / 6, 1.0 / 6, 0, 0, 0,
                          1.0 / 8, 0, 3.0 / 8, 0, 0,
                          0.5, 0, -1.5, 2, 0};
  const realtype b[5] = {1.0 / 6, 0, 0, 2.0 / 3, 1.0 / 6};
  const realtype e[5] = {0.1, 0, 0.3, 0.4, 0.2};
  return ARKodeButcherTable_Create(5, 4, 3, (realtype *)c, (realtype *)A, (realtype *)b, (realtype *)e);
}

/* The table of an id: ARKODE's, or KS_ERK_MERSON. */
static ARKodeButcherTable load_table(int table) {
  return table == KS_ERK_MERSON ? merson_table() : ARKodeButcherTable_LoadERK((ARKODE_ERKTableID)table);
}

/* |R(-x)| of an explicit table at -x: R(z) = 1 + z bᵀ (I − z A)⁻¹ 1 by its
 * stage recursion k_i = 1 + z Σ_j<i a_ij k_j. */
static double stability_at(ARKodeButcherTable B, double z) {
  double k[32], r = 1;
  int s = B->stages < 32 ? B->stages : 32;
  for (int i = 0; i < s; i++) {
    k[i] = 1;
    for (int j = 0; j < i; j++) k[i] += z * B->A[i][j] * k[j];
    r += z * B->b[i] * k[i];
  }
  return fabs(r);
}

/* The real-axis stability limit, scanned in steps of 1e-3. */
double ks_erk_real_stability(int table) {
  ARKodeButcherTable B = load_table(table);
  if (!B) return 0;
  double x = 0;
  while (x < 50 && stability_at(B, -(x + 1e-3)) <= 1 + 1e-12) x += 1e-3;
  ARKodeButcherTable_Free(B);
  return x;
}

/* ERKStep's right-hand side: the engine's. */
static int rhs_cb(realtype t, N_Vector y, N_Vector ydot, void *data) {
  ks_erk_driver *d = data;
  return d->eng.ops->rhs(d->eng.data, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

/* After each accepted step: the engine's projection onto its constraints (ARKODE
 * then evaluates the right-hand side afresh at the projected state). */
static int project_cb(realtype t, N_Vector y, void *data) {
  ks_erk_driver *d = data;
  (void)t;
  if (d->eng.ops->project(d->eng.data, N_VGetArrayPointer(y))) {
    d->project_failed = 1;
    return -1;
  }
  return 0;
}

/* The explicit stability bound on the step. */
static int stability_cb(N_Vector y, realtype t, realtype *hstab, void *data) {
  ks_erk_driver *d = data;
  (void)y; (void)t;
  *hstab = d->h_stab;
  return 0;
}

/* Keep ARKODE's messages for our own error line instead of printing them. */
static void error_cb(int code, const char *module, const char *function, char *msg, void *data) {
  ks_erk_driver *d = data;
  snprintf(d->msg, sizeof d->msg, "%s", msg);
  (void)code; (void)module; (void)function;
}

/* The differential unknowns of y (off_alg) into the engine's full state (ny; algebraic ones zero). */
static void to_full(const ks_erk_driver *d, N_Vector y) {
  memcpy(N_VGetArrayPointer(d->yout), N_VGetArrayPointer(y), sizeof(double) * (size_t)d->eng.off_alg);
}

/* Create at the model's initial state. */
int ks_erk_driver_create(const ks_engine *eng, const ks_sim_options *o, int table, double h_stab, ks_erk_driver **out,
                         ks_error *err) {
  *out = NULL;
  if (!eng->ops->rhs)
    return ks_error_set(err, KS_ERR_UNSUPPORTED, "%s: the %s engine gives no right-hand side for an explicit integrator",
                        eng->m->scene->source, eng->ops->name);
  ks_erk_driver *d = calloc(1, sizeof *d);
  if (!d) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  d->eng = *eng;
  d->opt = *o;
  ks_tuning tune = ks_tuning_from_env();
  d->table = table != -1 ? table : tune.erk_table != -1 ? tune.erk_table : ks_erk_default_table(o->rtol);
  d->h_stab = h_stab;
  sunindextype ny = eng->ny, n = eng->off_alg;
  if (SUNContext_Create(NULL, &d->ctx)) goto fail;
  d->yout = ks_parallel_vector(ny, d->opt.threads, d->ctx);
  d->y = ks_parallel_vector(n, d->opt.threads, d->ctx);
  d->ydky = ks_parallel_vector(n, d->opt.threads, d->ctx);
  d->work = ks_parallel_vector(n, d->opt.threads, d->ctx);
  if (!d->yout || !d->y || !d->ydky || !d->work) goto fail;
  double *yo = N_VGetArrayPointer(d->yout);
  if (ny > 0) memset(yo, 0, sizeof(double) * (size_t)ny);
  eng->ops->initial(eng->data, yo);
  /* the consistent state's multipliers are the BDF path's business; here only
   * that the acceleration-level system at t = 0 is regular */
  double *yp = ny > 0 ? calloc((size_t)ny, sizeof(double)) : NULL;
  if (ny > 0 && !yp) goto fail;
  int singular = eng->ops->consistent(eng->data, 0.0, yo, yp);
  free(yp);
  if (singular) {
    int rc = ks_driver_singular(eng, 0.0, err);
    ks_erk_driver_free(&d);
    return rc;
  }
  if (ny > eng->off_alg) memset(yo + eng->off_alg, 0, sizeof(double) * (size_t)(ny - eng->off_alg));
  if (n == 0) { /* nothing moves: no integrator */
    *out = d;
    return 0;
  }
  memcpy(N_VGetArrayPointer(d->y), yo, sizeof(double) * (size_t)n);
  d->ark = ERKStepCreate(rhs_cb, 0.0, d->y, d->ctx);
  if (!d->ark) goto fail;
  ERKStepSetErrHandlerFn(d->ark, error_cb, d);
  ARKodeButcherTable B = load_table(d->table);
  int bad = !B || ERKStepSetUserData(d->ark, d) || ERKStepSetTable(d->ark, B);
  ARKodeButcherTable_Free(B); /* ERKStep keeps its own copy */
  if (bad) goto fail;
  if (tune.erk_adapt >= 0 && ERKStepSetAdaptivityMethod(d->ark, tune.erk_adapt, 1, 0, NULL)) goto fail;
  /* the IDA driver's tolerances on the coordinates and speeds (set_tolerances, IDA's weights) */
  if (ERKStepSStolerances(d->ark, d->opt.rtol, d->opt.atol)) goto fail;
  ERKStepSetMaxNumSteps(d->ark, -1); /* one step per call; max_steps is ours */
  if (d->opt.t_stop > 0) ERKStepSetStopTime(d->ark, d->opt.t_stop);
  if (eng->ops->project && ERKStepSetPostprocessStepFn(d->ark, project_cb)) goto fail;
  if (h_stab > 0 && (ERKStepSetStabilityFn(d->ark, stability_cb, d) || ERKStepSetCFLFraction(d->ark, 1.0))) goto fail;
  *out = d;
  return 0;
fail:
  ks_erk_driver_free(&d);
  return ks_error_set(err, KS_ERR_SOLVER, "cannot set up the integrator (SUNDIALS ARKODE ERKStep)");
}

/* The unknown with the largest weighted local error, else the first with a
 * non-finite derivative, -1 if none. */
static int64_t most_involved(ks_erk_driver *d) {
  long nst = 0;
  int64_t n = d->eng.off_alg, best = -1;
  ERKStepGetNumStepAttempts(d->ark, &nst);
  if (nst > 0 && !ERKStepGetErrWeights(d->ark, d->work) && !ERKStepGetEstLocalErrors(d->ark, d->ydky))
    best = ks_driver_most_weighted(N_VGetArrayPointer(d->ydky), N_VGetArrayPointer(d->work), n);
  if (best >= 0) return best;
  double *f = N_VGetArrayPointer(d->work);
  d->eng.ops->rhs(d->eng.data, d->t_ark, N_VGetArrayPointer(d->y), f);
  for (int64_t i = 0; i < n; i++)
    if (!isfinite(f[i])) return i;
  return -1;
}

/* The failure line of ERKStep's flag at its current time. */
static int failure(ks_erk_driver *d, int flag, ks_error *err) {
  realtype tcur = d->t_ark;
  ERKStepGetCurrentTime(d->ark, &tcur);
  if (d->project_failed) {
    snprintf(d->msg, sizeof d->msg, "the state could not be projected back onto its constraints");
  } else if (!d->msg[0]) { /* ERKStep 6.4 returns some flags without a message */
    realtype h = 0;
    ERKStepGetCurrentStep(d->ark, &h);
    snprintf(d->msg, sizeof d->msg, "At t = %.9g and h = %.3g, %s", tcur, h,
             flag == ARK_ERR_FAILURE ? "the error test failed repeatedly or with |h| = hmin."
             : flag == ARK_TOO_CLOSE ? "tout is too close to t to start."
             : flag == ARK_RHSFUNC_FAIL || flag == ARK_UNREC_RHSFUNC_ERR ? "the right-hand side failed."
             : flag == ARK_REPTD_RHSFUNC_ERR ? "the right-hand side failed recoverably, repeatedly."
                                             : "the step failed.");
  }
  int64_t i = most_involved(d);
  char *flagname = ERKStepGetReturnFlagName(flag); /* malloc'd by SUNDIALS */
  int rc = ks_driver_failure(&d->eng, tcur, flagname, d->msg, i, err);
  free(flagname);
  return rc;
}

/* Integrate to tout. */
int ks_erk_driver_advance(ks_erk_driver *d, double tout, ks_error *err) {
  const ks_engine *e = &d->eng;
  double t0 = ks_driver_wall_now();
  int rc = 0;
  if (!d->ark) { /* nothing moves */
    d->t = tout;
    return 0;
  }
  while (d->t_ark < tout * (1 - 1e-15) - 1e-300) {
    if (d->opt.cancel && *d->opt.cancel) {
      rc = ks_driver_interrupted(d->t_ark, err);
      break;
    }
    long nst = 0;
    ERKStepGetNumSteps(d->ark, &nst);
    if (d->opt.max_steps > 0 && nst >= d->opt.max_steps) {
      rc = ks_driver_max_steps(e, d->t_ark, d->opt.max_steps, err);
      break;
    }
    ERKStepSetMinStep(d->ark, ks_min_step(d->t_ark, tout));
    realtype tret = d->t_ark;
    d->msg[0] = 0;
    int flag = ERKStepEvolve(d->ark, tout, d->y, &tret, ARK_ONE_STEP);
    if (flag < 0) {
      rc = failure(d, flag, err);
      break;
    }
    d->t_ark = tret;
    if (flag == ARK_TSTOP_RETURN) break;
  }
  if (!rc) {
    if (fabs(d->t_ark - tout) <= 1e-12 * fmax(1.0, fabs(tout))) {
      to_full(d, d->y);
    } else {
      ERKStepGetDky(d->ark, tout, 0, d->ydky);
      /* the interpolated state meets the constraints only to the step's
       * error: output rows are projected as the steps are */
      if (e->ops->project && e->ops->project(e->data, N_VGetArrayPointer(d->ydky)))
        rc = ks_error_set(err, KS_ERR_SOLVER, "%s: at t = %.9g%s the interpolated state could not be projected onto "
                          "its constraints", e->m->scene->source, tout, e->ops->mode_note);
      to_full(d, d->ydky);
    }
    d->t = tout;
  }
  d->st.wall_s += ks_driver_wall_now() - t0;
  return rc;
}

/* Statistics so far. */
void ks_erk_driver_stats(const ks_erk_driver *d, ks_sim_stats *st) {
  *st = d->st;
  if (d->ark) {
    ERKStepGetNumSteps(d->ark, &st->steps);
    ERKStepGetNumRhsEvals(d->ark, &st->res_evals);
    ERKStepGetNumErrTestFails(d->ark, &st->error_test_fails);
  }
  st->t = d->t;
  st->unknowns = d->eng.off_alg;
  st->newton_nnz = 0;
  st->ordering = -1;
  d->eng.ops->stats(d->eng.data, st);
}

/* Free and set to NULL. */
void ks_erk_driver_free(ks_erk_driver **pd) {
  if (!pd || !*pd) return;
  ks_erk_driver *d = *pd;
  if (d->ark) ERKStepFree(&d->ark);
  if (d->y) N_VDestroy(d->y);
  if (d->ydky) N_VDestroy(d->ydky);
  if (d->yout) N_VDestroy(d->yout);
  if (d->work) N_VDestroy(d->work);
  if (d->ctx) SUNContext_Free(&d->ctx);
  free(d);
  *pd = NULL;
}
