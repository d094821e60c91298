/* The IDA driver: GGL index-2 DAE in maximal coordinates, KLU Newton solves. */
#include "sim_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ida/ida_ls.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "error_weights.h"
#include "klu_solver.h"
#include "parallel.h"
#include "newton_analytic.h"
#include "newton_sunmatrix.h"
#include "planar.h"
#include "projection.h"
#include "kinematics.h"
#include "spatial.h"

/* Default options. */
void ks_sim_options_default(ks_sim_options *o) {
  memset(o, 0, sizeof *o);
  o->rtol = 1e-6;
  o->atol = 1e-8;
  o->threads = 1;
  o->fd_jacobian = getenv("KS_FD_JACOBIAN") ? atoi(getenv("KS_FD_JACOBIAN")) : 0;
}

/* Monotonic wall clock in seconds. */
static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* IDA residual callback. */
static int residual_cb(realtype t, N_Vector y, N_Vector yp, N_Vector r, void *data) {
  ks_sim *s = data;
  ks_maximal_residual(&s->eng, t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r));
  const double *F = N_VGetArrayPointer(r);
  for (int64_t i = 0; i < s->eng.ny; i++)
    if (!isfinite(F[i])) return 1; /* recoverable: IDA retries with a smaller step */
  return 0;
}

/* IDA Jacobian callback: the Newton matrix in its fixed pattern. */
static int jacobian_cb(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J,
                       void *data, N_Vector t1, N_Vector t2, N_Vector t3) {
  ks_sim *s = data;
  ks_newton_test_matrix_updated(&s->newton);
  /* J holds the pattern since ks_newton_sunmatrix (IDA's zeroing keeps it) */
  if (s->opt.fd_jacobian)
    ks_newton_matrix_fill(&s->nm, &s->eng, t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                          N_VGetArrayPointer(r), SUNSparseMatrix_Data(J));
  else
    ks_newton_matrix_fill_analytic(&s->nm, &s->eng, t, cj, N_VGetArrayPointer(y),
                                   N_VGetArrayPointer(yp), SUNSparseMatrix_Data(J));
  return 0;
}

/* Keep IDA's messages for our own error line instead of printing them. */
static void error_cb(int code, const char *module, const char *function, char *msg, void *data) {
  ks_sim *s = data;
  snprintf(s->ida_msg, sizeof s->ida_msg, "%s", msg);
}

/* Force scale of the mechanism: its weight, at least 1 N. */
static double force_scale(const ks_sim *s) {
  const ks_model *m = s->m;
  double w = 0;
  for (int b = 0; b < m->nbody; b++) w += m->body_mass[b];
  double F = w * ks_vec3_norm(m->gravity);
  /* the constraint loads at the start: a small, fast mechanism (Andrews' squeezer:
   * 0.1 kg, no gravity, 100 N joint loads) has forces far above its weight */
  const double *lam = N_VGetArrayPointer(s->yy) + s->eng.off_lam;
  for (int a = 0; a < m->nrow_active; a++) {
    int r = m->active_row[a];
    double l = fabs(lam[a]) / (m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0);
    if (l > F) F = l;
  }
  return F > 0 ? F : 1.0;
}

/* Per-component absolute tolerances. Coordinates and speeds get atol. The
 * multipliers are out of the error test (IDASetSuppressAlg) but in the Newton
 * convergence test, an RMS over all unknowns: a loose atol on them dilutes the
 * test and costs accuracy (the IFToMM pendulum over 2000 s at rtol 1e-10: 3e-3 m
 * with λ at 1e-8 of the force scale, 4.3e-4 m at rtol), a tight one meets their
 * round-off at small h (eps F / h), which stalls Newton. λ gets rtol x the force
 * scale (the weight of the mechanism or its largest constraint load at the
 * start; times the length scale for moment rows), raised 100-fold each time
 * Newton stalls (sim_retry_looser); μ, zero on the exact solution, gets 1e6 x
 * the length scale: Andrews' squeezer fails at t = 0 below that at rtol 1e-10,
 * and with it reaches the Test Set reference to 1e-8 (issue #3/#5 notes).
 * KS_ATOL_LAM / KS_ATOL_MU override the factors for experiments. Steps below
 * h_lam also scale the multipliers' weights by h (error_weights_cb). */
static void set_tolerances(ks_sim *s, double *a) {
  const ks_model *m = s->m;
  double F = force_scale(s);
  double fl = (getenv("KS_ATOL_LAM") ? atof(getenv("KS_ATOL_LAM")) : s->opt.rtol) * s->lam_relax;
  double fm = getenv("KS_ATOL_MU") ? atof(getenv("KS_ATOL_MU")) : 1e6;
  for (int64_t i = 0; i < s->eng.off_lam; i++) a[i] = s->opt.atol;
  for (int k = 0; k < m->nrow_active; k++) {
    int r = m->active_row[k];
    double scale = m->row_kind[r] == KS_ROW_ANGULAR ? F * m->length_scale : F;
    a[s->eng.off_lam + k] = fl * scale;
  }
  for (int64_t i = s->eng.off_mu; i < s->eng.ny; i++) a[i] = fm * m->length_scale;
}


/* IDA's error weights (error_weights.h). */
static int error_weights_cb(N_Vector y, N_Vector ewt, void *data) {
  ks_sim *s = data;
  double h = 0;
  IDAGetCurrentStep(s->ida, &h);
  ks_error_weights(N_VGetArrayPointer(y), N_VGetArrayPointer(ewt), s->eng.ny, s->eng.off_lam, s->opt.rtol,
                   s->atol, h, s->h_lam);
  if (s->floor) ks_error_weights_floor(N_VGetArrayPointer(ewt), N_VGetArrayPointer(s->floor), s->eng.off_lam);
  return 0;
}

/* Consistent multipliers and ẏ for the q, v already in s->yy at time t: λ and
 * v̇ from the acceleration-level system, μ = 0, ṙ = v, ṗ = ½ Gᵀ ω. */
static int consistent_vectors(ks_sim *s, double t, ks_error *err) {
  const ks_model *m = s->m;
  ks_maximal *e = &s->eng;
  double *y = N_VGetArrayPointer(s->yy), *yp = N_VGetArrayPointer(s->yp);
  memset(y + e->off_lam, 0, sizeof(double) * (size_t)(e->ny - e->off_lam));
  memset(yp, 0, sizeof(double) * (size_t)e->ny);
  int rc = ks_maximal_accelerations(e, t, y, y + e->off_v, yp + e->off_v, y + e->off_lam);
  if (rc)
    return ks_error_set(err, KS_ERR_SINGULAR,
                        "%s: singular acceleration system at t = %.9g (dependent constraints left?)",
                        m->scene->source, t);
  for (int b = 0; b < m->nbody; b++) {
    int oq = m->body_qadr[b], ov = m->body_vadr[b];
    memcpy(yp + oq, y + e->off_v + ov, 3 * sizeof(double));
    if (m->body_particle[b]) continue;
    double G[12];
    ks_quat_gmat(G, y + oq + 3);
    for (int i = 0; i < 4; i++) {
      double s4 = 0;
      for (int k = 0; k < 3; k++) s4 += G[4 * k + i] * y[e->off_v + ov + 3 + k];
      yp[oq + 3 + i] = 0.5 * s4;
    }
  }
  return 0;
}

/* The ordering option's value of a name; -1 if unknown. */
int ks_ordering_parse_name(const char *name) { return ks_ordering_parse(name); }

/* The maximal-coordinate copy of the state (jq, jv) and the output columns of a
 * simulation that another engine (joint path, planar mode) integrates. */
static int engine_state_init(ks_sim *s, ks_error *err) {
  const ks_model *m = s->m;
  s->jq = malloc(sizeof(double) * ((size_t)m->nq + 1));
  s->jv = malloc(sizeof(double) * ((size_t)m->nv + 1));
  if (!s->jq || !s->jv) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  return ks_sim_columns_init(s);
}

/* Create a simulation at the model's initial state. */
int ks_sim_create(const ks_model *m, const ks_sim_options *o, ks_sim **out, ks_error *err) {
  *out = NULL;
  ks_sim *s = calloc(1, sizeof *s);
  if (!s) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  s->m = m;
  s->lam_relax = 1.0;
  if (o) s->opt = *o; else ks_sim_options_default(&s->opt);
  int form = s->opt.formulation;
  if (form == KS_FORMULATION_AUTO) {
    char why[256];
    form = ks_formulation_choose(m, why, sizeof why);
  } else if (form == KS_FORMULATION_JOINT) {
    char why[256];
    if (!ks_joint_engine_supports(m, why, sizeof why)) {
      ks_sim_free(&s);
      return ks_error_set(err, KS_ERR_UNSUPPORTED, "%s: --formulation joint declines this scene: %s",
                          m->scene->source, why);
    }
  }
  s->st.formulation = form;
  int rc = ks_maximal_init(&s->eng, m); /* also for energies and the maximal state of the joint path */
  if (!rc && form == KS_FORMULATION_JOINT) {
    rc = ks_joint_engine_create(m, &s->opt, &s->je, err);
    if (!rc) rc = engine_state_init(s, err);
    if (rc) {
      ks_sim_free(&s);
      return rc;
    }
    ks_joint_engine_maximal_state(s->je, s->jq, s->jv);
    *out = s;
    return 0;
  }
  ks_plane plane; /* planar scenes: three coordinates per body (planar_engine.h) */
  if (!rc && form == KS_FORMULATION_MAXIMAL && !s->opt.no_planar && ks_planar_detect(m, &plane, NULL, 0)) {
    rc = ks_planar_engine_create(m, &plane, &s->opt, &s->pe, err);
    if (!rc) rc = engine_state_init(s, err);
    if (rc) {
      ks_sim_free(&s);
      return rc;
    }
    ks_planar_engine_maximal_state(s->pe, s->jq, s->jv);
    *out = s;
    return 0;
  }
  if (!rc) rc = ks_newton_matrix_init(&s->nm, &s->eng);
  if (!rc) rc = ks_rank_monitor_init(&s->rm, m);
  if (rc) {
    ks_sim_free(&s);
    return ks_error_set(err, rc, "out of memory setting up the simulation");
  }
  s->st.colours = s->opt.fd_jacobian ? s->nm.ncolour : 0;
  sunindextype ny = s->eng.ny;
  if (SUNContext_Create(NULL, &s->ctx)) goto fail;
  s->yy = ks_parallel_vector(ny, s->opt.threads, s->ctx);
  s->yp = ks_parallel_vector(ny, s->opt.threads, s->ctx);
  s->yout = ks_parallel_vector(ny, s->opt.threads, s->ctx);
  s->work = ks_parallel_vector(ny, s->opt.threads, s->ctx);
  if (!s->yy || !s->yp || !s->yout || !s->work) goto fail;
  memset(N_VGetArrayPointer(s->yy), 0, sizeof(double) * (size_t)ny);
  memcpy(N_VGetArrayPointer(s->yy), m->q0, sizeof(double) * (size_t)m->nq);
  memcpy(N_VGetArrayPointer(s->yy) + s->eng.off_v, m->v0, sizeof(double) * (size_t)m->nv);
  rc = consistent_vectors(s, 0.0, err);
  if (rc) {
    ks_sim_free(&s);
    return rc;
  }
  N_VScale(1.0, s->yy, s->yout);
  s->ida = IDACreate(s->ctx);
  if (!s->ida) goto fail;
  IDASetErrHandlerFn(s->ida, error_cb, s);
  if (IDAInit(s->ida, residual_cb, 0.0, s->yy, s->yp)) goto fail;
  s->atol = malloc(sizeof(double) * ((size_t)ny + 1));
  if (!s->atol) goto fail;
  s->h_lam = ks_lam_step_scale(&s->opt, 0.0);
  set_tolerances(s, s->atol);
  if (IDAWFtolerances(s->ida, error_weights_cb)) goto fail;
  IDASetUserData(s->ida, s);
  double *id = N_VGetArrayPointer(s->work);
  for (sunindextype i = 0; i < ny; i++) id[i] = i < s->eng.off_lam ? 1.0 : 0.0;
  IDASetId(s->ida, s->work);
  IDASetSuppressAlg(s->ida, SUNTRUE);
  if (getenv("KS_NLCONV")) IDASetNonlinConvCoef(s->ida, atof(getenv("KS_NLCONV"))); /* experiments */
  if (getenv("KS_DCJ")) IDASetDeltaCjLSetup(s->ida, atof(getenv("KS_DCJ")));
  if (getenv("KS_NOSCALE")) IDASetLinearSolutionScaling(s->ida, SUNFALSE);
  if (s->opt.t_stop > 0) IDASetStopTime(s->ida, s->opt.t_stop);
  IDASetMaxNumSteps(s->ida, s->opt.max_steps > 0 ? s->opt.max_steps : 100000000L);
  s->J = ks_newton_sunmatrix(&s->nm.A, s->ctx);
  if (!s->J) goto fail;
  /* the pattern is held once: s->nm.A uses J's index arrays from now on */
  ks_csc_move_into(&s->nm.A, SUNSparseMatrix_IndexPointers(s->J), SUNSparseMatrix_IndexValues(s->J));
  if (ks_parallel_split_wanted(ny, s->opt.threads)) /* two cores: parallel.h */
    s->LS = ks_parallel_split_maximal(s->ctx, &s->eng, &s->nm.A, s->opt.threads);
  if (!s->LS) {
    int ord = ks_ordering_resolve_model(s->opt.ordering, m);
    if (ks_newton_order_init(&s->nm_order, &s->eng, ord)) goto fail;
    s->nm_choice.ordering = ord;
    s->nm_choice.order = &s->nm_order;
    s->LS = ks_klu_solver_new(s->ctx, ny, ks_ordering_configure_klu, &s->nm_choice);
  }
  if (!s->LS) goto fail;
  if (IDASetLinearSolver(s->ida, s->LS, s->J)) goto fail;
  IDASetJacFn(s->ida, jacobian_cb);
  /* KS_IDA_TEST=1: IDA's own Newton convergence test (experiments; newton_test.h) */
  if (!getenv("KS_IDA_TEST") && ks_newton_test_attach(&s->newton, s->ida, s->yy, s->ctx)) goto fail;
  if (ks_sim_columns_init(s)) goto fail;
  *out = s;
  return 0;
fail:
  ks_sim_free(&s);
  return ks_error_set(err, KS_ERR_SOLVER, "cannot set up the integrator (SUNDIALS IDA / KLU)");
}

/* The body or joint an unknown belongs to, as text. */
static void describe_unknown(const ks_sim *s, int64_t i, char *buf, size_t n) {
  const ks_model *m = s->m;
  const ks_maximal *e = &s->eng;
  if (i < e->off_lam) {
    int64_t k = i < e->off_v ? i : i - e->off_v;
    const int *adr = i < e->off_v ? m->body_qadr : m->body_vadr;
    int b = 0;
    while (b + 1 < m->nbody && adr[b + 1] <= k) b++;
    snprintf(buf, n, "body '%s' (%s)", m->scene->bodies[b].name,
             i < e->off_v ? "coordinates" : "speeds");
  } else {
    int64_t a = i < e->off_mu ? i - e->off_lam : i - e->off_mu;
    if (a < m->nrow_active) {
      int r = m->active_row[a];
      snprintf(buf, n, "joint '%s' (constraint %s)", m->scene->joints[m->row_joint[r]].name,
               ks_comp_name(m->row_comp[r]));
    } else {
      int q = (int)(a - m->nrow_active), b = 0;
      while (b < m->nbody && m->body_quatrow[b] != q) b++;
      snprintf(buf, n, "body '%s' (quaternion norm)", b < m->nbody ? m->scene->bodies[b].name : "?");
    }
  }
}

/* The unknown with the largest weighted local error (or residual). */
static int64_t most_involved(ks_sim *s) {
  double *w = N_VGetArrayPointer(s->work);
  if (IDAGetErrWeights(s->ida, s->work)) return -1;
  N_Vector ele = N_VClone(s->work);
  if (!ele) return -1;
  IDAGetEstLocalErrors(s->ida, ele);
  const double *le = N_VGetArrayPointer(ele);
  int64_t best = -1;
  double worst = 0;
  for (int64_t i = 0; i < s->eng.ny; i++) {
    double v = fabs(le[i] * w[i]);
    if (isfinite(v) && v > worst) { worst = v; best = i; }
  }
  if (best < 0) { /* no error estimate: take the largest residual */
    ks_maximal_residual(&s->eng, s->t_ida, N_VGetArrayPointer(s->yy), N_VGetArrayPointer(s->yp),
                        N_VGetArrayPointer(ele));
    for (int64_t i = 0; i < s->eng.ny; i++) {
      double v = fabs(le[i]);
      if (!isfinite(v)) { best = i; break; }
      if (v > worst) { worst = v; best = i; }
    }
  }
  N_VDestroy(ele);
  return best;
}

/* Follow the joint angles and quaternion signs at every step, so that output
 * rows far apart still report continuous (never wrapped) angles. */
static void track_coordinates(ks_sim *s) {
  const ks_model *m = s->m;
  const double *y = N_VGetArrayPointer(s->yy);
  for (int j = 0; j < m->njoint; j++) {
    int t = m->joint_type[j];
    if (m->joint_nq[j] == 0 || t == KS_JOINT_PRISMATIC) continue;
    double qj[7];
    ks_joint_state(m, j, y, y + s->eng.off_v, s->qprev + 7 * j, qj, NULL);
    memcpy(s->qprev + 7 * j, qj, sizeof(double) * (size_t)m->joint_nq[j]);
  }
}

/* Track the constraint violations of IDA's own solution after a step. */
static void track_violation(ks_sim *s) {
  const double *y = N_VGetArrayPointer(s->yy);
  double p, v;
  ks_maximal_violation(&s->eng, y, y + s->eng.off_v, &p, &v);
  if (p > s->st.max_position_violation) s->st.max_position_violation = p;
  if (v > s->st.max_velocity_violation) s->st.max_velocity_violation = v;
}

/* IDA's counters (steps, residuals, Jacobians, setups, Newton iterations and
 * failures, error-test failures) added to c, including those before restarts. */
static void ida_counters(const ks_sim *s, long c[7]) {
  long v[7] = {0, 0, 0, 0, 0, 0, 0};
  IDAGetNumSteps(s->ida, &v[0]);
  IDAGetNumResEvals(s->ida, &v[1]);
  IDAGetNumJacEvals(s->ida, &v[2]);
  IDAGetNumLinSolvSetups(s->ida, &v[3]);
  IDAGetNumNonlinSolvIters(s->ida, &v[4]);
  IDAGetNumNonlinSolvConvFails(s->ida, &v[5]);
  IDAGetNumErrTestFails(s->ida, &v[6]);
  for (int i = 0; i < 7; i++) c[i] += v[i];
}

/* Steps taken since the start, across IDAReInit (IDA's own limit counts per
 * IDASolve call, and the loop below calls it once per step). */
static long steps_so_far(const ks_sim *s) {
  long n = 0;
  IDAGetNumSteps(s->ida, &n);
  return s->base[0] + n;
}

/* Rows were switched off or on: the equations changed, so project the state
 * onto the rows now enforced (a row coming back on may have drifted while it
 * was off), make multipliers and ẏ consistent, and restart IDA there. */
static int restart_after_switch(ks_sim *s, ks_error *err) {
  double *y = N_VGetArrayPointer(s->yy);
  if (ks_project_state(&s->eng, y, y + s->eng.off_v))
    return ks_error_set(err, KS_ERR_SOLVER,
                        "%s: at t = %.9g a loop block changed rank and the state could not be "
                        "projected back onto its constraints", s->m->scene->source, s->t_ida);
  int rc = consistent_vectors(s, s->t_ida, err);
  if (rc) return rc;
  ida_counters(s, s->base); /* IDAReInit resets IDA's counters: keep them */
  IDAReInit(s->ida, s->t_ida, s->yy, s->yp);
  if (s->opt.t_stop > 0) IDASetStopTime(s->ida, s->opt.t_stop);
  return 0;
}

/* Whether a Newton stall at the current tolerances can still be retried looser. */
static int can_relax(const ks_sim *s) { return s->lam_relax * s->opt.rtol < 0.99 || ks_floor_next(s->floor_k) > 0; }

/* Raise the attainable-accuracy floor (1e3, 1e4, ... eps x scale): coordinates
 * by the length scale (quaternions by 1), speeds by a speed scale V (the
 * largest body speed now, at least sqrt(g L)), rates by V / L; multipliers 0.
 * Near a singular configuration the couplers' rates of gen fourbars --n 40
 * (zero on the solution) carry 1e-11 rad/s of round-off, 8-16 x atol at rtol
 * 1e-10: no step size gets Newton or the error test below that. */
static int raise_floor(ks_sim *s) {
  const ks_model *m = s->m;
  if (!s->floor && !(s->floor = N_VClone(s->yy))) return KS_ERR_MEMORY;
  s->floor_k = ks_floor_next(s->floor_k);
  double L = m->length_scale, eps = 2.220446049250313e-16, k = s->floor_k * eps;
  double g = sqrt(m->gravity[0] * m->gravity[0] + m->gravity[1] * m->gravity[1] + m->gravity[2] * m->gravity[2]);
  double V = sqrt(g * L);
  const double *y = N_VGetArrayPointer(s->yy);
  double *f = N_VGetArrayPointer(s->floor);
  for (int b = 0; b < m->nbody; b++) {
    const double *v = y + s->eng.off_v + m->body_vadr[b];
    V = fmax(V, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    if (!m->body_particle[b]) V = fmax(V, L * sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]));
  }
  memset(f, 0, sizeof(double) * (size_t)s->eng.ny);
  for (int b = 0; b < m->nbody; b++) {
    int p = m->body_particle[b];
    for (int i = 0; i < (p ? 3 : 7); i++) f[m->body_qadr[b] + i] = k * (i < 3 ? L : 1.0);
    for (int i = 0; i < (p ? 3 : 6); i++) f[s->eng.off_v + m->body_vadr[b] + i] = k * (i < 3 ? V : V / L);
  }
  return ks_newton_test_set_floor(&s->newton, s->floor) ? KS_ERR_MEMORY : 0;
}

/* Newton stalled: loosen the multipliers' tolerance 100-fold (round-off in λ at
 * small h; see set_tolerances) up to the force scale, then raise the
 * attainable-accuracy floor, and restart IDA from its last accepted state,
 * projected onto the constraints first: IDA's solution meets them only to its
 * Newton tolerance, and a restart's first steps at h ~ 1e-16 correct that
 * remainder at every h, which the error test then rejects down to the step floor
 * (Andrews' squeezer, 3-D, rtol 1e-11: IDA_ERR_FAIL at t = 0.019 s). */
static int retry_looser(ks_sim *s, ks_error *err) {
  if (s->lam_relax * s->opt.rtol < 0.99)
    s->lam_relax *= 100.0;
  else if (raise_floor(s))
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  s->st.tolerance_relaxations++;
  double *y = N_VGetArrayPointer(s->yy);
  if (ks_project_state(&s->eng, y, y + s->eng.off_v))
    return ks_error_set(err, KS_ERR_SOLVER, "%s: at t = %.9g Newton stalled and the state could not be "
                        "projected back onto its constraints", s->m->scene->source, s->t_ida);
  int rc = consistent_vectors(s, s->t_ida, err);
  if (rc) return rc;
  ida_counters(s, s->base);
  IDAReInit(s->ida, s->t_ida, s->yy, s->yp);
  set_tolerances(s, s->atol);
  if (s->opt.t_stop > 0) IDASetStopTime(s->ida, s->opt.t_stop);
  return 0;
}

/* Integrate to tout. */
int ks_sim_advance(ks_sim *s, double tout, ks_error *err) {
  if (s->je) {
    int rc = ks_joint_engine_advance(s->je, tout, err);
    s->t = ks_joint_engine_time(s->je);
    ks_joint_engine_maximal_state(s->je, s->jq, s->jv);
    return rc;
  }
  if (s->pe) {
    int rc = ks_planar_engine_advance(s->pe, tout, err);
    s->t = ks_planar_engine_time(s->pe);
    ks_planar_engine_maximal_state(s->pe, s->jq, s->jv);
    return rc;
  }
  double t0 = wall_now();
  int rc = 0;
  while (s->t_ida < tout * (1 - 1e-15) - 1e-300) {
    realtype tret;
    if (s->opt.cancel && *s->opt.cancel) {
      rc = ks_error_set(err, KS_ERR_SOLVER, "interrupted at t = %.9g", s->t_ida);
      break;
    }
    if (s->opt.max_steps > 0 && steps_so_far(s) >= s->opt.max_steps) {
      rc = ks_error_set(err, KS_ERR_SOLVER, "%s: integration stopped at t = %.9g: max_steps (%ld) reached",
                        s->m->scene->source, s->t_ida, s->opt.max_steps);
      break;
    }
    IDASetMinStep(s->ida, ks_min_step(s->t_ida, tout));
    if (s->opt.t_stop <= 0) /* no end time given: λ's step scale follows the output time */
      s->h_lam = ks_lam_step_scale(&s->opt, fmax(fabs(tout), fabs(s->t_ida)));
    if (s->rank_pending) { /* the step that passed the last output time: checked after its output */
      s->rank_pending = 0;
      if (ks_rank_monitor_update(&s->rm, &s->eng, N_VGetArrayPointer(s->yy)) > 0 && (rc = restart_after_switch(s, err)))
        break;
    }
    int flag = IDASolve(s->ida, tout, &tret, s->yy, s->yp, IDA_ONE_STEP);
    /* up to λ's tolerance at the force scale (lam_relax x rtol = 1): the 1e6 cap
     * stopped gen fourbars --n 40 at rtol 1e-8 at its first singular passage
     * (t = 0.707 s); with four relaxations it runs the 20 s */
    if (flag == IDA_CONV_FAIL && can_relax(s) && !retry_looser(s, err)) continue;
    if (flag < 0) {
      realtype tcur = s->t_ida;
      IDAGetCurrentTime(s->ida, &tcur);
      ks_klu_counts kc = {0};
      if (flag == IDA_LSETUP_FAIL) ks_klu_solver_counts(s->LS, &kc);
      if (kc.out_of_memory) {
        rc = ks_error_set(err, KS_ERR_MEMORY, "%s: integration failed at t = %.9g: out of memory factoring the "
                          "Newton matrix (%lld unknowns, %lld entries)", s->m->scene->source, tcur,
                          (long long)s->eng.ny, (long long)s->nm.A.nnz);
        break;
      }
      char who[256] = "";
      int64_t i = most_involved(s);
      if (i >= 0) describe_unknown(s, i, who, sizeof who);
      char *flagname = IDAGetReturnFlagName(flag); /* malloc'd by SUNDIALS */
      rc = ks_error_set(err, KS_ERR_SOLVER, "%s: integration failed at t = %.9g: %s (%s)%s%s",
                        s->m->scene->source, tcur, flagname ? flagname : "?", s->ida_msg,
                        who[0] ? "; most involved: " : "", who);
      free(flagname);
      break;
    }
    s->t_ida = tret;
    track_violation(s);
    track_coordinates(s);
    /* a restart drops IDA's history, and with it the interpolant to an output time
     * the step passed: the check of such a step waits until that output is taken
     * (restarting first left the output at the previous one, 0.01 s behind: gen
     * fourbars --n 40 at rtol 1e-7, 4.96e-2 rad off at the passage t = 3.22 s) */
    if (s->rm.nblock && tret >= tout * (1 - 1e-15) - 1e-300)
      s->rank_pending = 1;
    else if (s->rm.nblock && ks_rank_monitor_update(&s->rm, &s->eng, N_VGetArrayPointer(s->yy)) > 0) {
      rc = restart_after_switch(s, err);
      if (rc) break;
    }
    if (flag == IDA_TSTOP_RETURN) break;
  }
  if (!rc) {
    if (fabs(s->t_ida - tout) <= 1e-12 * fmax(1.0, fabs(tout)))
      N_VScale(1.0, s->yy, s->yout);
    else
      IDAGetDky(s->ida, tout, 0, s->yout);
    s->t = tout;
  }
  s->st.wall_s += wall_now() - t0;
  return rc;
}

/* Current time. */
double ks_sim_time(const ks_sim *s) { return s->t; }

/* Maximal state at the current time. */
const double *ks_sim_q(const ks_sim *s) { return s->je || s->pe ? s->jq : N_VGetArrayPointer(s->yout); }
const double *ks_sim_v(const ks_sim *s) {
  return s->je || s->pe ? s->jv : N_VGetArrayPointer(s->yout) + s->eng.off_v;
}

/* Kinetic and potential energy at the current state. */
void ks_sim_energy(ks_sim *s, double *kinetic, double *potential) {
  ks_maximal_energy(&s->eng, ks_sim_q(s), ks_sim_v(s), kinetic, potential);
}

/* Statistics so far. */
void ks_sim_get_stats(const ks_sim *s, ks_sim_stats *st) {
  if (s->je) {
    ks_joint_engine_stats(s->je, st);
    st->formulation = KS_FORMULATION_JOINT;
    st->t = s->t;
    return;
  }
  if (s->pe) {
    ks_planar_engine_stats(s->pe, st);
    st->accel_solves += s->eng.nkkt; /* output rows: the planar system, and the 3-D one where it is still built (output.c) */
    st->planar = 1;
    st->t = s->t;
    return;
  }
  *st = s->st;
  if (s->ida) {
    long c[7];
    for (int i = 0; i < 7; i++) c[i] = s->base[i];
    ida_counters(s, c);
    st->steps = c[0];
    st->res_evals = c[1];
    st->jac_evals = c[2];
    st->lin_setups = c[3];
    st->newton_iters = c[4];
    st->newton_fails = c[5];
    st->error_test_fails = c[6];
    /* residual evaluations of the coloured Jacobian count too */
    if (s->opt.fd_jacobian) st->res_evals += st->jac_evals * s->nm.ncolour;
  }
  st->accel_solves = s->eng.nkkt;
  st->rank_checks = s->rm.checks;
  st->rank_switches = s->rm.switches;
  st->t = s->t;
}

/* Free and set to NULL. */
void ks_sim_free(ks_sim **ps) {
  if (!ps || !*ps) return;
  ks_sim *s = *ps;
  if (s->je) ks_joint_engine_free(&s->je);
  if (s->pe) ks_planar_engine_free(&s->pe);
  free(s->jq);
  free(s->jv);
  if (s->ida) IDAFree(&s->ida);
  ks_newton_test_free(&s->newton);
  if (s->LS) SUNLinSolFree(s->LS);
  ks_matrix_order_free(&s->nm_order);
  if (s->J) SUNMatDestroy(s->J);
  if (s->yy) N_VDestroy(s->yy);
  if (s->yp) N_VDestroy(s->yp);
  if (s->yout) N_VDestroy(s->yout);
  if (s->work) N_VDestroy(s->work);
  if (s->floor) N_VDestroy(s->floor);
  if (s->ctx) SUNContext_Free(&s->ctx);
  ks_newton_matrix_free(&s->nm);
  ks_rank_monitor_free(&s->rm);
  ks_maximal_free(&s->eng);
  if (s->colname)
    for (int i = 0; i < s->ncol; i++) free(s->colname[i]);
  free(s->colname);
  free(s->qprev);
  free(s->vdot);
  free(s->lambda);
  free(s->lam_full);
  free(s->atol);
  free(s);
  *ps = NULL;
}
