/* The IDA driver of the GGL engines (ida_driver.h). */
#include "integrate/ida_driver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "integrate/driver_report.h"
#include "integrate/error_weights.h"
#include "solver/klu_solver.h"
#include "solver/newton_sunmatrix.h"
#include "solver/parallel.h"

/* IDA residual callback. */
static int residual_cb(realtype t, N_Vector y, N_Vector yp, N_Vector r, void *data) {
  ks_ida_driver *d = data;
  return d->eng.ops->residual(d->eng.data, t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                              N_VGetArrayPointer(r));
}

/* IDA Jacobian callback: the Newton matrix in its fixed pattern (J holds the
 * pattern since ks_newton_sunmatrix; IDA's zeroing keeps it). */
static int jacobian_cb(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J, void *data,
                       N_Vector t1, N_Vector t2, N_Vector t3) {
  ks_ida_driver *d = data;
  ks_newton_convergence_matrix_updated(&d->newton);
  d->eng.ops->newton(d->eng.data, t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r),
                     SUNSparseMatrix_Data(J));
  (void)t1; (void)t2; (void)t3;
  return 0;
}

/* Keep IDA's messages for our own error line instead of printing them. */
static void error_cb(int code, const char *module, const char *function, char *msg, void *data) {
  ks_ida_driver *d = data;
  snprintf(d->ida_msg, sizeof d->ida_msg, "%s", msg);
  (void)code; (void)module; (void)function;
}

/* Per-component absolute tolerances. Coordinates and speeds get atol. The
 * multipliers are out of the error test (IDASetSuppressAlg) but in the Newton
 * convergence test, an RMS over all unknowns: a loose atol on them dilutes the
 * test and costs accuracy (the IFToMM pendulum over 2000 s at rtol 1e-10: 3e-3 m
 * with λ at 1e-8 of the force scale, 4.3e-4 m at rtol), a tight one meets their
 * round-off at small h (eps F / h), which stalls Newton. λ gets rtol x the force
 * scale (the engine's lam_tolerances: the weight of the mechanism or its largest
 * constraint load at the start; times the length scale for moment rows), raised
 * 100-fold each time Newton stalls (retry_looser); μ, zero on the exact
 * solution, gets 1e6 x the length scale: Andrews' squeezer fails at t = 0 below
 * that at rtol 1e-10, and with it reaches the Test Set reference to 1e-8 (issue
 * #3/#5 notes); the engine's alg_tolerances sets both. Steps below h_lam also
 * scale the multipliers' weights by h (error_weights_cb). */
static void set_tolerances(ks_ida_driver *d) {
  const ks_engine *e = &d->eng;
  for (int64_t i = 0; i < e->off_alg; i++) d->atol[i] = d->opt.atol;
  e->ops->alg_tolerances(e->data, N_VGetArrayPointer(d->yy), d->opt.rtol, d->lam_relax, d->atol + e->off_alg);
}

/* IDA's error weights (error_weights.h). */
static int error_weights_cb(N_Vector y, N_Vector ewt, void *data) {
  ks_ida_driver *d = data;
  double h = 0;
  IDAGetCurrentStep(d->ida, &h);
  if (d->eng.ops->weights) {
    d->eng.ops->weights(d->eng.data, N_VGetArrayPointer(y), d->atol, h, N_VGetArrayPointer(ewt));
    return 0;
  }
  ks_error_weights(N_VGetArrayPointer(y), N_VGetArrayPointer(ewt), d->eng.ny, d->eng.off_alg, d->opt.rtol, d->atol,
                   h, d->h_lam);
  if (d->floor) ks_error_weights_floor(N_VGetArrayPointer(ewt), N_VGetArrayPointer(d->floor), d->eng.off_alg);
  return 0;
}

/* The singular-acceleration-system error at time t. */
static int singular_error(const ks_ida_driver *d, double t, ks_error *err) { return ks_driver_singular(&d->eng, t, err); }

/* Create at the model's initial state. */
int ks_ida_driver_create(const ks_engine *eng, const ks_sim_options *o, ks_ida_driver **out, ks_error *err) {
  *out = NULL;
  ks_ida_driver *d = calloc(1, sizeof *d);
  if (!d) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  d->eng = *eng;
  d->opt = *o;
  d->tune = ks_tuning_from_env();
  d->lam_relax = 1.0;
  const ks_engine_ops *ops = eng->ops;
  sunindextype ny = eng->ny;
  if (SUNContext_Create(NULL, &d->ctx)) goto fail;
  d->yy = ks_parallel_vector(ny, d->opt.threads, d->ctx);
  d->yp = ks_parallel_vector(ny, d->opt.threads, d->ctx);
  d->yout = ks_parallel_vector(ny, d->opt.threads, d->ctx);
  d->work = ks_parallel_vector(ny, d->opt.threads, d->ctx);
  if (!d->yy || !d->yp || !d->yout || !d->work) goto fail;
  double *y = N_VGetArrayPointer(d->yy);
  if (ny > 0) memset(y, 0, sizeof(double) * (size_t)ny); /* no unknowns: no arrays (NULL) */
  ops->initial(eng->data, y);
  if (ops->consistent(eng->data, 0.0, y, N_VGetArrayPointer(d->yp))) {
    int rc = singular_error(d, 0.0, err);
    ks_ida_driver_free(&d);
    return rc;
  }
  N_VScale(1.0, d->yy, d->yout);
  if (ny == 0) { /* nothing moves (every body welded to the ground): no integrator */
    *out = d;
    return 0;
  }
  d->ida = IDACreate(d->ctx);
  if (!d->ida) goto fail;
  IDASetErrHandlerFn(d->ida, error_cb, d);
  if (IDAInit(d->ida, residual_cb, 0.0, d->yy, d->yp)) goto fail;
  d->atol = malloc(sizeof(double) * ((size_t)ny + 1));
  if (!d->atol) goto fail;
  d->h_lam = ks_lam_step_scale(d->tune.h_lam, &d->opt, 0.0);
  set_tolerances(d);
  if (IDAWFtolerances(d->ida, error_weights_cb)) goto fail;
  IDASetUserData(d->ida, d);
  double *id = N_VGetArrayPointer(d->work); /* IDA keeps its own copy of the differential / algebraic flags */
  for (sunindextype i = 0; i < ny; i++) id[i] = i < eng->off_alg ? 1.0 : 0.0;
  if (IDASetId(d->ida, d->work)) goto fail;
  /* no algebraic unknowns: the error test's mask would be all ones, the same
   * norm at the cost of a masked sweep */
  IDASetSuppressAlg(d->ida, ny > eng->off_alg ? SUNTRUE : SUNFALSE);
  if (!isnan(d->tune.nlconv)) IDASetNonlinConvCoef(d->ida, d->tune.nlconv); /* experiments */
  if (!isnan(d->tune.dcj)) IDASetDeltaCjLSetup(d->ida, d->tune.dcj);
  if (d->tune.noscale) IDASetLinearSolutionScaling(d->ida, SUNFALSE);
  if (d->opt.t_stop > 0) IDASetStopTime(d->ida, d->opt.t_stop);
  IDASetMaxNumSteps(d->ida, d->opt.max_steps > 0 ? d->opt.max_steps : 100000000L);
  ks_csc *A = ops->pattern ? ops->pattern(eng->data) : NULL;
  if (A) {
    d->nnz = A->nnz;
    d->J = ks_newton_sunmatrix(A, d->ctx);
    if (!d->J) goto fail;
    /* the pattern is held once: the engine's pattern uses J's index arrays from now on */
    ks_csc_move_into(A, SUNSparseMatrix_IndexPointers(d->J), SUNSparseMatrix_IndexValues(d->J));
  }
  d->LS = ops->linsol(eng->data, d->ctx, d->ida);
  if (!d->LS || IDASetLinearSolver(d->ida, d->LS, d->J)) goto fail;
  if (d->J) IDASetJacFn(d->ida, jacobian_cb);
  /* tune.ida_test: IDA's own Newton convergence test (experiments; newton_convergence.h) */
  d->newton.ss_floor = d->tune.ss_floor;
  if (eng->newton_test && !d->tune.ida_test && ks_newton_convergence_attach(&d->newton, d->ida, d->yy, d->ctx))
    goto fail;
  *out = d;
  return 0;
fail:
  ks_ida_driver_free(&d);
  return ks_error_set(err, KS_ERR_SOLVER, "cannot set up the integrator (SUNDIALS IDA / KLU)");
}

/* The unknown with the largest weighted local error (else the largest residual), -1 if none. */
static int64_t most_involved(ks_ida_driver *d) {
  N_Vector ele = N_VClone(d->work);
  int64_t best = -1;
  double worst = 0;
  if (!ele) return -1;
  long nst = 0; /* before the first step IDA's local-error vector holds no estimate (uninitialised) */
  IDAGetNumSteps(d->ida, &nst);
  if (nst > 0 && !IDAGetErrWeights(d->ida, d->work) && !IDAGetEstLocalErrors(d->ida, ele))
    best = ks_driver_most_weighted(N_VGetArrayPointer(ele), N_VGetArrayPointer(d->work), d->eng.ny);
  if (best < 0) { /* no error estimate: take the largest residual */
    d->eng.ops->residual(d->eng.data, d->t_ida, N_VGetArrayPointer(d->yy), N_VGetArrayPointer(d->yp),
                         N_VGetArrayPointer(ele));
    const double *F = N_VGetArrayPointer(ele);
    for (int64_t i = 0; i < d->eng.ny; i++) {
      double v = fabs(F[i]);
      if (!isfinite(v)) { best = i; break; }
      if (v > worst) { worst = v; best = i; }
    }
  }
  N_VDestroy(ele);
  return best;
}

/* IDA's counters (steps, residuals, Jacobians, setups, Newton iterations and
 * failures, error-test failures) added to c. */
static void ida_counters(const ks_ida_driver *d, long c[7]) {
  long v[7] = {0, 0, 0, 0, 0, 0, 0};
  IDAGetNumSteps(d->ida, &v[0]);
  IDAGetNumResEvals(d->ida, &v[1]);
  IDAGetNumJacEvals(d->ida, &v[2]);
  IDAGetNumLinSolvSetups(d->ida, &v[3]);
  IDAGetNumNonlinSolvIters(d->ida, &v[4]);
  IDAGetNumNonlinSolvConvFails(d->ida, &v[5]);
  IDAGetNumErrTestFails(d->ida, &v[6]);
  for (int i = 0; i < 7; i++) c[i] += v[i];
}

/* Steps taken since the start, across IDAReInit (IDA's own limit counts per
 * IDASolve call, and the loop below calls it once per step). */
static long steps_so_far(const ks_ida_driver *d) {
  long n = 0;
  IDAGetNumSteps(d->ida, &n);
  return d->base[0] + n;
}

/* Restart IDA at its current time from the state in yy (consistent λ and ẏ
 * first), at the last step size where the engine asks for it. */
static int restart(ks_ida_driver *d) {
  if (d->eng.ops->consistent(d->eng.data, d->t_ida, N_VGetArrayPointer(d->yy), N_VGetArrayPointer(d->yp)))
    return KS_ERR_SINGULAR;
  if (d->eng.ops->restart) d->eng.ops->restart(d->eng.data);
  ida_counters(d, d->base); /* IDAReInit resets IDA's counters: keep them */
  realtype hlast = 0;
  if (d->eng.restart_last_step) IDAGetLastStep(d->ida, &hlast);
  if (IDAReInit(d->ida, d->t_ida, d->yy, d->yp)) return KS_ERR_SOLVER;
  if (hlast > 0) IDASetInitStep(d->ida, hlast);
  return 0;
}

/* Rows were switched off or on: the equations changed, so project the state
 * onto the rows now enforced (a row coming back on may have drifted while it
 * was off), make multipliers and ẏ consistent, and restart IDA there. */
static int restart_after_switch(ks_ida_driver *d, ks_error *err) {
  if (d->eng.ops->project && d->eng.ops->project(d->eng.data, N_VGetArrayPointer(d->yy)))
    return ks_error_set(err, KS_ERR_SOLVER,
                        "%s: at t = %.9g%s a loop block changed rank and the state could not be "
                        "projected back onto its constraints", d->eng.m->scene->source, d->t_ida,
                        d->eng.ops->mode_note);
  if (restart(d)) return singular_error(d, d->t_ida, err);
  if (d->opt.t_stop > 0) IDASetStopTime(d->ida, d->opt.t_stop);
  return 0;
}

/* Whether a Newton stall at the current tolerances can still be retried looser. */
static int can_relax(const ks_ida_driver *d) {
  return (d->eng.nlam > 0 && d->lam_relax * d->opt.rtol < 0.99) || (d->eng.ops->floor && ks_floor_next(d->floor_k) > 0);
}

/* Raise the attainable-accuracy floor (1e3, 1e4, ... eps x each unknown's
 * scale, the engine's floor). Near a singular configuration the couplers'
 * rates of gen fourbars --n 40 (zero on the solution) carry 1e-11 rad/s of
 * round-off, 8-16 x atol at rtol 1e-10: no step size gets Newton or the error
 * test below that. */
static int raise_floor(ks_ida_driver *d) {
  if (!d->floor && !(d->floor = N_VClone(d->yy))) return KS_ERR_MEMORY;
  d->floor_k = ks_floor_next(d->floor_k);
  d->eng.ops->floor(d->eng.data, N_VGetArrayPointer(d->yy), d->floor_k * 2.220446049250313e-16,
                    N_VGetArrayPointer(d->floor));
  return ks_newton_convergence_set_floor(&d->newton, d->floor) ? KS_ERR_MEMORY : 0;
}

/* Newton stalled: loosen the multipliers' tolerance 100-fold (round-off in λ at
 * small h; see set_tolerances) up to the force scale, then raise the
 * attainable-accuracy floor (relax 0: neither, the engine has changed its own
 * settings, ks_engine_ops.stall), and restart IDA from its last accepted state,
 * projected onto the constraints first: IDA's solution meets them only to its
 * Newton tolerance, and a restart's first steps at h ~ 1e-16 correct that
 * remainder at every h, which the error test then rejects down to the step floor
 * (Andrews' squeezer, 3-D, rtol 1e-11: IDA_ERR_FAIL at t = 0.019 s). */
static int retry_looser(ks_ida_driver *d, int relax, ks_error *err) {
  if (relax && d->eng.nlam > 0 && d->lam_relax * d->opt.rtol < 0.99)
    d->lam_relax *= 100.0;
  else if (relax && raise_floor(d))
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  d->st.tolerance_relaxations++;
  if (d->eng.ops->project && d->eng.ops->project(d->eng.data, N_VGetArrayPointer(d->yy)))
    return ks_error_set(err, KS_ERR_SOLVER, "%s: at t = %.9g%s Newton stalled and the state could not be "
                        "projected back onto its constraints", d->eng.m->scene->source, d->t_ida,
                        d->eng.ops->mode_note);
  if (restart(d)) return singular_error(d, d->t_ida, err);
  set_tolerances(d);
  if (d->opt.t_stop > 0) IDASetStopTime(d->ida, d->opt.t_stop);
  return 0;
}

/* The failure line of IDA's flag at its current time. */
static int failure(ks_ida_driver *d, int flag, ks_error *err) {
  const ks_engine *e = &d->eng;
  realtype tcur = d->t_ida;
  IDAGetCurrentTime(d->ida, &tcur);
  ks_klu_counts kc = {0};
  if (flag == IDA_LSETUP_FAIL) ks_klu_solver_counts(d->LS, &kc);
  if (kc.out_of_memory)
    return ks_error_set(err, KS_ERR_MEMORY, "%s: integration failed at t = %.9g%s: out of memory factoring the "
                        "Newton matrix (%lld unknowns, %lld entries)", e->m->scene->source, tcur, e->ops->mode_note,
                        (long long)e->ny, (long long)d->nnz);
  int64_t i = most_involved(d);
  char *flagname = IDAGetReturnFlagName(flag); /* malloc'd by SUNDIALS */
  int rc = ks_driver_failure(e, tcur, flagname, d->ida_msg, i, err);
  free(flagname);
  return rc;
}

/* The rank monitor after a step; a switch restarts IDA. */
static int rank_check(ks_ida_driver *d, ks_error *err) {
  if (d->eng.ops->rank_update(d->eng.data, N_VGetArrayPointer(d->yy)) > 0) return restart_after_switch(d, err);
  return 0;
}

/* Integrate to tout. */
int ks_ida_driver_advance(ks_ida_driver *d, double tout, ks_error *err) {
  const ks_engine *e = &d->eng;
  double t0 = ks_driver_wall_now();
  int rc = 0;
  if (!d->ida) { /* nothing moves */
    d->t = tout;
    return 0;
  }
  while (d->t_ida < tout * (1 - 1e-15) - 1e-300) {
    realtype tret;
    if (d->opt.cancel && *d->opt.cancel) {
      rc = ks_driver_interrupted(d->t_ida, err);
      break;
    }
    if (d->opt.max_steps > 0 && steps_so_far(d) >= d->opt.max_steps) {
      rc = ks_driver_max_steps(e, d->t_ida, d->opt.max_steps, err);
      break;
    }
    IDASetMinStep(d->ida, ks_min_step(d->t_ida, tout));
    if (d->opt.t_stop <= 0) /* no end time given: λ's step scale follows the output time */
      d->h_lam = ks_lam_step_scale(d->tune.h_lam, &d->opt, fmax(fabs(tout), fabs(d->t_ida)));
    if (d->rank_pending) { /* the step that passed the last output time: checked after its output */
      d->rank_pending = 0;
      if ((rc = rank_check(d, err))) break;
    }
    int flag = IDASolve(d->ida, tout, &tret, d->yy, d->yp, IDA_ONE_STEP);
    /* up to λ's tolerance at the force scale (lam_relax x rtol = 1): the 1e6 cap
     * stopped gen fourbars --n 40 at rtol 1e-8 at its first singular passage
     * (t = 0.707 s); with four relaxations it runs the 20 s */
    /* a retry looser, or its own error (a projection or restart that fails), which stops the run */
    int retried = 0;
    if ((flag == IDA_CONV_FAIL || flag == IDA_ERR_FAIL) && e->ops->stall && e->ops->stall(e->data, flag))
      retried = 1, rc = retry_looser(d, 0, err);
    else if (flag == IDA_CONV_FAIL && can_relax(d))
      retried = 1, rc = retry_looser(d, 1, err);
    if (retried && !rc) continue;
    if (rc) break;
    if (flag < 0) {
      rc = failure(d, flag, err);
      break;
    }
    d->t_ida = tret;
    if (e->ops->after_step) e->ops->after_step(e->data, N_VGetArrayPointer(d->yy), &d->st);
    /* a restart drops IDA's history, and with it the interpolant to an output time
     * the step passed: the check of such a step waits until that output is taken
     * (restarting first left the output at the previous one, 0.01 s behind: gen
     * fourbars --n 40 at rtol 1e-7, 4.96e-2 rad off at the passage t = 3.22 s) */
    if (e->monitored && tret >= tout * (1 - 1e-15) - 1e-300)
      d->rank_pending = 1;
    else if (e->monitored && (rc = rank_check(d, err)))
      break;
    if (flag == IDA_TSTOP_RETURN) break;
  }
  if (!rc) {
    if (fabs(d->t_ida - tout) <= 1e-12 * fmax(1.0, fabs(tout)))
      N_VScale(1.0, d->yy, d->yout);
    else
      IDAGetDky(d->ida, tout, 0, d->yout);
    d->t = tout;
  }
  d->st.wall_s += ks_driver_wall_now() - t0;
  return rc;
}

/* Statistics so far. */
void ks_ida_driver_stats(const ks_ida_driver *d, ks_sim_stats *st) {
  *st = d->st;
  long c[7];
  for (int i = 0; i < 7; i++) c[i] = d->base[i];
  if (d->ida) ida_counters(d, c);
  st->steps = c[0];
  st->res_evals = c[1];
  st->jac_evals = c[2];
  st->lin_setups = c[3];
  st->newton_iters = c[4];
  st->newton_fails = c[5];
  st->error_test_fails = c[6];
  st->t = d->t;
  st->unknowns = d->eng.ny;
  st->newton_nnz = d->J ? d->nnz : 0;
  st->ordering = -1;
  if (d->J && d->LS) { /* KLU or the split solver */
    ks_klu_counts kc;
    ks_klu_solver_counts(d->LS, &kc);
    st->linsol = (ks_linsol_stats){kc.analyses, kc.factors, kc.refactors, kc.rejected, kc.solves,
                                   kc.analyse_s,  kc.factor_s, kc.refactor_s, kc.solve_s, (long long)kc.lu_nnz};
  }
  d->eng.ops->stats(d->eng.data, st);
}

/* Median of n doubles (sorted in place). */
static double median(double *x, int n) {
  for (int i = 1; i < n; i++)
    for (int k = i; k > 0 && x[k] < x[k - 1]; k--) {
      double t = x[k];
      x[k] = x[k - 1];
      x[k - 1] = t;
    }
  return x[n / 2];
}

/* Evaluation timings. */
void ks_ida_driver_time_evaluations(ks_ida_driver *d, int reps, double *residual_s, double *newton_s) {
  double t[64];
  reps = reps < 1 ? 1 : reps > 64 ? 64 : reps;
  *residual_s = *newton_s = -1;
  if (!d->ida) return;
  double *F = N_VGetArrayPointer(d->work);
  const double *y = N_VGetArrayPointer(d->yy), *yp = N_VGetArrayPointer(d->yp);
  for (int i = 0; i < reps; i++) {
    double t0 = ks_driver_wall_now();
    d->eng.ops->residual(d->eng.data, d->t_ida, y, yp, F);
    t[i] = ks_driver_wall_now() - t0;
  }
  *residual_s = median(t, reps);
  if (!d->J || !d->eng.ops->newton) return;
  double *val = SUNSparseMatrix_Data(d->J);
  for (int i = 0; i < reps; i++) {
    double t0 = ks_driver_wall_now();
    d->eng.ops->newton(d->eng.data, d->t_ida, 100.0, y, yp, F, val);
    t[i] = ks_driver_wall_now() - t0;
  }
  *newton_s = median(t, reps);
}

/* Free and set to NULL. */
void ks_ida_driver_free(ks_ida_driver **pd) {
  if (!pd || !*pd) return;
  ks_ida_driver *d = *pd;
  if (d->ida) IDAFree(&d->ida);
  ks_newton_convergence_free(&d->newton);
  if (d->LS) SUNLinSolFree(d->LS);
  if (d->J) SUNMatDestroy(d->J);
  if (d->yy) N_VDestroy(d->yy);
  if (d->yp) N_VDestroy(d->yp);
  if (d->yout) N_VDestroy(d->yout);
  if (d->work) N_VDestroy(d->work);
  if (d->floor) N_VDestroy(d->floor);
  if (d->ctx) SUNContext_Free(&d->ctx);
  free(d->atol);
  free(d);
  *pd = NULL;
}
