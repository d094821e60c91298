/* The IDA driver of the GGL engines (lib/src ida_driver.c) on an engine
 * defined here through engine.h's ops table: a particle of mass m on a
 * circle of radius R in the stabilised index-2 (GGL) form, unknowns
 * [x, y, vx, vy, λ, μ],
 *   x' = vx + x μ, y' = vy + y μ, m vx' = x λ, m vy' = y λ,
 *   x vx + y vy = 0, (x² + y² - R²) / 2 = 0,
 * started at (R, 0) with speed R ω, whose solution is x = R cos ωt,
 * y = R sin ωt, λ = -m ω², μ = 0. Checked against that closed form: the
 * state at ten output times (our Newton test and IDA's own), the constraint,
 * λ; t_stop never passed; the statistics (unknowns, Newton entries, KLU,
 * counters across a restart); a rank switch (rank_update) restarting IDA
 * from a consistent state without losing the solution, and on the step
 * that passes an output time only after that output is taken; the failure lines: a
 * residual that goes non-finite at t = 0.7 (the line names the time and the
 * unknown, states before it are right, no relaxation), a Newton stall (a
 * wrong Newton matrix beyond t = 0.6: λ's tolerance relaxed 100-fold up to
 * the force scale, five restarts, then the line with IDA's time), max_steps,
 * cancel, a singular start; the engine's hooks in a stall (its own stall
 * answers, the attainable-accuracy floor 1e3 .. 1e6 eps after λ's
 * relaxations, a projection before every restart, a projection that fails);
 * and an engine with no unknowns. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ida/ida.h>
#include <nvector/nvector_serial.h>

#include "ida_driver.h"
#include "klu_solver.h"
#include "sparse.h"
#include "testutil.h"

#define MASS 1.5
#define RAD 0.8
#define OMEGA 2.0

typedef struct {
  ks_csc A;
  double t_bad;      /* residual not finite beyond this time (0: never) */
  int singular;      /* consistent() fails */
  int switch_at;     /* rank_update reports a switch at this call (0: never) */
  int empty;         /* no unknowns */
  double t_wrong;    /* a wrong Newton matrix beyond this time (0: never) */
  double switch_after; /* rank_update switches once at the first step past this time (0: never) */
  long n_consistent, n_restart, n_after, n_rank, n_res;
  int stall_own;     /* the stall hook answers this many stalls itself (then the driver's policy) */
  int project_fail;  /* project() fails */
  long n_stall, n_project, n_floor;
  double floor_k[16];/* k of each floor() call (steps x eps) */
} circle;

static void initial(void *e, double *y) {
  if (((circle *)e)->empty) return;
  y[0] = RAD;
  y[3] = RAD * OMEGA;
}

static int consistent(void *e, double t, double *y, double *yp) {
  circle *c = e;
  (void)t;
  c->n_consistent++;
  if (c->singular) return KS_ERR_SINGULAR;
  if (c->empty) return 0;
  double q2 = y[0] * y[0] + y[1] * y[1], v2 = y[2] * y[2] + y[3] * y[3];
  double lam = -MASS * v2 / q2; /* d/dt (x vx + y vy) = 0 */
  y[4] = lam;
  y[5] = 0;
  yp[0] = y[2];
  yp[1] = y[3];
  yp[2] = y[0] * lam / MASS;
  yp[3] = y[1] * lam / MASS;
  yp[4] = yp[5] = 0;
  return 0;
}

static int residual(void *e, double t, const double *y, const double *yp, double *F) {
  circle *c = e;
  c->n_res++;
  F[0] = yp[0] - y[2] - y[0] * y[5];
  F[1] = yp[1] - y[3] - y[1] * y[5];
  F[2] = MASS * yp[2] - y[0] * y[4];
  F[3] = MASS * yp[3] - y[1] * y[4];
  F[4] = y[0] * y[2] + y[1] * y[3];
  F[5] = 0.5 * (y[0] * y[0] + y[1] * y[1] - RAD * RAD);
  if (c->t_bad > 0 && t > c->t_bad) F[2] = NAN; /* e.g. a force that blows up */
  for (int i = 0; i < 6; i++)
    if (!isfinite(F[i])) return 1;
  return 0;
}

static ks_csc *pattern(void *e) {
  circle *c = e;
  ks_pattern_builder pb = {0};
  if (ks_pattern_add_block(&pb, 0, 6, 0, 6) || ks_pattern_finish(&pb, 6, 6, &c->A)) return NULL;
  return &c->A;
}

/* ∂F/∂y + c_j ∂F/∂ẏ, dense 6 x 6 column-major (the pattern is full). */
static void newton(void *e, double t, double cj, const double *y, const double *yp, const double *r, double *val) {
  const circle *c = e;
  (void)yp; (void)r;
  double J[36] = {0};
#define S(i, k, v) J[6 * (k) + (i)] = (v)
  S(0, 0, cj - y[5]); S(0, 2, -1); S(0, 5, -y[0]);
  S(1, 1, cj - y[5]); S(1, 3, -1); S(1, 5, -y[1]);
  S(2, 0, -y[4]); S(2, 2, cj * MASS); S(2, 4, -y[0]);
  S(3, 1, -y[4]); S(3, 3, cj * MASS); S(3, 4, -y[1]);
  S(4, 0, y[2]); S(4, 1, y[3]); S(4, 2, y[0]); S(4, 3, y[1]);
  S(5, 0, y[0]); S(5, 1, y[1]);
#undef S
  if (c->t_wrong > 0 && t > c->t_wrong) /* the multipliers' columns with the wrong sign: Newton diverges */
    for (int i = 24; i < 36; i++) J[i] = -J[i];
  memcpy(val, J, sizeof J);
}

static SUNLinearSolver linsol(void *e, SUNContext ctx, void *ida) {
  (void)e; (void)ida;
  return ks_klu_solver_new(ctx, 6, NULL, NULL);
}

static void alg_tolerances(void *e, const double *y, double rtol, double lam_relax, double *a) {
  (void)e; (void)y;
  a[0] = rtol * lam_relax * MASS * OMEGA * OMEGA * RAD; /* λ: rtol x the force scale */
  a[1] = 1e6 * RAD;                                     /* μ: 1e6 x the length scale */
}

static void restart(void *e) { ((circle *)e)->n_restart++; }

static int rank_update(void *e, const double *y) {
  circle *c = e;
  if (c->switch_after > 0) { /* the step's time from the angle (below half a turn) */
    double t = atan2(y[1], y[0]) / OMEGA;
    c->n_rank++;
    if (t > c->switch_after) {
      c->switch_after = 0;
      return 1;
    }
    return 0;
  }
  return ++c->n_rank == c->switch_at;
}

static void after_step(void *e, const double *y, ks_sim_stats *st) {
  circle *c = e;
  (void)y;
  c->n_after++;
  st->max_position_violation = fmax(st->max_position_violation, fabs(y[0] * y[0] + y[1] * y[1] - RAD * RAD) / 2);
}

static void describe(const void *e, int64_t i, char *buf, size_t n) {
  static const char *names[6] = {"x", "y", "vx", "vy", "lambda", "mu"};
  (void)e;
  snprintf(buf, n, "circle %s", i >= 0 && i < 6 ? names[i] : "?");
}

static void stats(const void *e, ks_sim_stats *st) {
  (void)e;
  st->colours = 77; /* the engine's own statistics come after the driver's */
}

/* The floor: k x each unknown's scale (R, R ω, none for the multipliers). */
static void floor_op(void *e, const double *y, double k, double *f) {
  circle *c = e;
  (void)y;
  if (c->n_floor < 16) c->floor_k[c->n_floor] = k;
  c->n_floor++;
  for (int i = 0; i < 6; i++) f[i] = i < 2 ? k * RAD : i < 4 ? k * RAD * OMEGA : 0;
}

/* A stall answered by the engine (its own settings changed) stall_own times. */
static int stall_op(void *e, int flag) {
  circle *c = e;
  (void)flag;
  c->n_stall++;
  return c->n_stall <= c->stall_own;
}

/* Projection onto the circle and its tangent (or a failure). */
static int project_op(void *e, double *y) {
  circle *c = e;
  c->n_project++;
  if (c->project_fail) return 1;
  double r = sqrt(y[0] * y[0] + y[1] * y[1]), vr = (y[0] * y[2] + y[1] * y[3]) / r;
  y[0] *= RAD / r, y[1] *= RAD / r;
  y[2] -= vr * y[0] / RAD, y[3] -= vr * y[1] / RAD;
  return 0;
}

static const ks_engine_ops circle_ops = {
  .mode_note = " (circle)",
  .initial = initial,
  .consistent = consistent,
  .residual = residual,
  .pattern = pattern,
  .newton = newton,
  .linsol = linsol,
  .alg_tolerances = alg_tolerances,
  .restart = restart,
  .rank_update = rank_update,
  .after_step = after_step,
  .describe = describe,
  .stats = stats,
};

/* The same engine with a floor, a stall hook and a projection. */
static const ks_engine_ops circle_full_ops = {
  .mode_note = " (circle)",
  .initial = initial,
  .consistent = consistent,
  .residual = residual,
  .pattern = pattern,
  .newton = newton,
  .linsol = linsol,
  .alg_tolerances = alg_tolerances,
  .floor = floor_op,
  .stall = stall_op,
  .restart = restart,
  .project = project_op,
  .rank_update = rank_update,
  .after_step = after_step,
  .describe = describe,
  .stats = stats,
};

/* A model for the driver's messages (scene source). */
static ks_scene *g_scene;
static ks_model *g_model;

static void load_model(void) {
  static const char text[] =
      "{\"name\": \"one\", \"bodies\": [{\"name\": \"b\", \"mass\": 1, \"inertia\": [0.1, 0.1, 0.1]}], \"joints\": [],"
      " \"forces\": [], \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.1}}";
  ks_error err = {0};
  int rc = ks_scene_load_string(text, "circle.json", &g_scene, &err);
  if (!rc) rc = ks_model_compile(g_scene, &g_model, &err);
  CHECK(!rc, "model: %s", err.text);
}

static ks_engine engine(circle *c, int newton_test, int monitored) {
  ks_engine e;
  memset(&e, 0, sizeof e);
  e.ops = &circle_ops;
  e.data = c;
  e.m = g_model;
  e.ny = 6;
  e.off_alg = 4;
  e.nlam = 1;
  e.monitored = monitored;
  e.newton_test = newton_test;
  return e;
}

static ks_sim_options options(void) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = 1e-9;
  o.atol = 1e-9;
  return o;
}

/* Largest error against the closed form at d's output state (positions, speeds; λ; constraint). */
static void errors(const ks_ida_driver *d, double *e_state, double *e_lam, double *e_con) {
  const double *y = N_VGetArrayPointer(d->yout), t = d->t;
  double c = cos(OMEGA * t), s = sin(OMEGA * t);
  double want[4] = {RAD * c, RAD * s, -RAD * OMEGA * s, RAD * OMEGA * c};
  *e_state = 0;
  for (int i = 0; i < 4; i++) *e_state = fmax(*e_state, fabs(y[i] - want[i]));
  *e_lam = fabs(y[4] + MASS * OMEGA * OMEGA);
  *e_con = fabs(0.5 * (y[0] * y[0] + y[1] * y[1] - RAD * RAD));
}

static ks_ida_driver *create(circle *c, int newton_test, int monitored, const ks_sim_options *o) {
  memset(c, 0, sizeof *c);
  ks_engine e = engine(c, newton_test, monitored);
  ks_ida_driver *d = NULL;
  ks_error err = {0};
  int rc = ks_ida_driver_create(&e, o, &d, &err);
  CHECK(!rc && d, "create: %s", err.text);
  return d;
}

static void finish(ks_ida_driver **d, circle *c) {
  ks_ida_driver_free(d);
  ks_csc_free(&c->A);
}

/* Against the closed form at t = 0.5, 1, ..., 5 (1.6 turns). */
static void check_closed_form(int newton_test) {
  circle c;
  ks_sim_options o = options();
  ks_ida_driver *d = create(&c, newton_test, 0, &o);
  if (!d) return;
  double ws = 0, wl = 0, wc = 0;
  for (int k = 1; k <= 10; k++) {
    ks_error err = {0};
    int rc = ks_ida_driver_advance(d, 0.5 * k, &err);
    CHECK(!rc, "advance to %g: %s", 0.5 * k, err.text);
    CHECK(d->t == 0.5 * k, "output time %.17g, asked %g", d->t, 0.5 * k);
    double es, el, ec;
    errors(d, &es, &el, &ec);
    ws = fmax(ws, es);
    wl = fmax(wl, el);
    wc = fmax(wc, ec);
  }
  CHECK(ws < 2e-6, "newton_test %d: state error %g", newton_test, ws);
  CHECK(wl < 1e-5 * MASS * OMEGA * OMEGA, "newton_test %d: λ error %g", newton_test, wl);
  CHECK(wc < 1e-9 * RAD * RAD, "newton_test %d: constraint %g", newton_test, wc);
  ks_sim_stats st;
  ks_ida_driver_stats(d, &st);
  CHECK(st.unknowns == 6 && st.newton_nnz == 36 && st.t == 5.0, "stats: %lld unknowns, %lld entries, t %g", st.unknowns,
        st.newton_nnz, st.t);
  CHECK(st.steps > 50 && st.res_evals >= st.steps && st.jac_evals > 0 && st.lin_setups > 0 && st.newton_iters >= st.steps,
        "counters: %ld steps, %ld residuals, %ld Jacobians, %ld setups, %ld iterations", st.steps, st.res_evals,
        st.jac_evals, st.lin_setups, st.newton_iters);
  CHECK(st.linsol.analyses == 1 && st.linsol.factors + st.linsol.refactors == st.lin_setups && st.linsol.solves >= st.newton_iters,
        "KLU: %ld analyses, %ld factors, %ld refactors, %ld solves", st.linsol.analyses, st.linsol.factors,
        st.linsol.refactors, st.linsol.solves);
  CHECK(c.n_after == st.steps && c.n_rank == 0 && c.n_consistent == 1, "ops: %ld after_step for %ld steps, %ld rank, %ld consistent",
        c.n_after, st.steps, c.n_rank, c.n_consistent);
  CHECK(st.colours == 77 && st.max_position_violation == st.max_position_violation && st.tolerance_relaxations == 0,
        "engine stats / relaxations: %ld / %ld", st.colours, st.tolerance_relaxations);
  printf("ida_driver: %s Newton test: %ld steps, state %.2e, λ %.2e, constraint %.2e\n", newton_test ? "our" : "IDA's",
         st.steps, ws, wl, wc);
  finish(&d, &c);
}

/* t_stop: IDA never steps past it. */
static void check_t_stop(void) {
  circle c;
  ks_sim_options o = options();
  o.t_stop = 1.25;
  ks_ida_driver *d = create(&c, 1, 0, &o);
  if (!d) return;
  ks_error err = {0};
  CHECK(!ks_ida_driver_advance(d, 1.0, &err), "advance: %s", err.text);
  CHECK(d->t_ida <= 1.25, "t_stop: IDA at %.17g after the output at 1", d->t_ida);
  CHECK(!ks_ida_driver_advance(d, 1.25, &err), "advance to t_stop: %s", err.text);
  CHECK(d->t_ida == 1.25 && d->t == 1.25, "at t_stop: IDA at %.17g, output %.17g", d->t_ida, d->t);
  double es, el, ec;
  errors(d, &es, &el, &ec);
  CHECK(es < 1e-6, "at t_stop: error %g", es);
  finish(&d, &c);
}

/* A rank switch after the 20th step: IDA restarts from a consistent state. */
static void check_restart(void) {
  circle c;
  ks_sim_options o = options();
  ks_ida_driver *d = create(&c, 1, 1, &o);
  if (!d) return;
  c.switch_at = 20;
  ks_error err = {0};
  CHECK(!ks_ida_driver_advance(d, 1.0, &err), "advance: %s", err.text);
  long steps1 = 0;
  IDAGetNumSteps(d->ida, &steps1);
  CHECK(!ks_ida_driver_advance(d, 2.0, &err), "advance: %s", err.text);
  ks_sim_stats st;
  ks_ida_driver_stats(d, &st);
  CHECK(c.n_restart == 1 && c.n_consistent == 2, "restart: %ld restarts, %ld consistent", c.n_restart, c.n_consistent);
  CHECK(c.n_rank == st.steps || c.n_rank == st.steps - 1, "rank checks %ld for %ld steps", c.n_rank, st.steps);
  CHECK(c.n_after == st.steps, "counters across the restart: %ld steps, %ld after_step", st.steps, c.n_after);
  double es, el, ec;
  errors(d, &es, &el, &ec);
  CHECK(es < 1e-6 && el < 1e-5, "after the restart: state %g, λ %g", es, el);
  finish(&d, &c);
}

/* A switch on the step that passes the output time 1: its check (and IDA's
 * restart) waits until the output at 1 is taken from that step's
 * interpolant. */
static void check_switch_at_output(void) {
  circle c;
  ks_sim_options o = options();
  ks_ida_driver *d = create(&c, 1, 1, &o);
  if (!d) return;
  c.switch_after = 1.0;
  ks_error err = {0};
  CHECK(!ks_ida_driver_advance(d, 1.0, &err), "advance: %s", err.text);
  double es, el, ec;
  errors(d, &es, &el, &ec);
  CHECK(es < 1e-6 && c.n_restart == 0 && d->rank_pending, "output at 1: error %g, %ld restarts, pending %d", es,
        c.n_restart, d->rank_pending);
  CHECK(!ks_ida_driver_advance(d, 1.2, &err), "advance: %s", err.text);
  errors(d, &es, &el, &ec);
  CHECK(es < 1e-6 && c.n_restart == 1, "output at 1.2: error %g, %ld restarts", es, c.n_restart);
  finish(&d, &c);
}

/* t of "at t = T" in a message, NaN when none. */
static double time_in(const char *msg) {
  const char *p = strstr(msg, "t = ");
  return p ? atof(p + 4) : NAN;
}

/* The failure lines. */
static void check_failures(void) {
  circle c;
  ks_sim_options o = options();
  ks_error err = {0};
  /* a residual not finite beyond t = 0.7 */
  ks_ida_driver *d = create(&c, 1, 0, &o);
  if (d) {
    c.t_bad = 0.7;
    CHECK(!ks_ida_driver_advance(d, 0.5, &err), "advance to 0.5: %s", err.text);
    double es, el, ec;
    errors(d, &es, &el, &ec);
    CHECK(es < 1e-6, "before the failure: error %g", es);
    int rc = ks_ida_driver_advance(d, 1.0, &err);
    double t = time_in(err.text);
    CHECK(rc == KS_ERR_SOLVER && err.code == KS_ERR_SOLVER, "non-finite: status %d", rc);
    CHECK(strstr(err.text, "circle.json: integration failed at t = ") == err.text, "non-finite: '%s'", err.text);
    realtype tcur = 0;
    IDAGetCurrentTime(d->ida, &tcur);
    CHECK(t >= 0.69 && t <= 0.7 && fabs(t - tcur) <= 1e-9 * tcur,
          "non-finite: the line names t = %.9g (IDA at %.17g), expected IDA's time just before 0.7: '%s'", t, tcur, err.text);
    CHECK(strstr(err.text, " (circle): ") && strstr(err.text, "; most involved: circle "), "non-finite: mode note, unknown: '%s'",
          err.text);
    CHECK(!strchr(err.text, '\n'), "non-finite: more than one line: '%s'", err.text);
    ks_sim_stats st;
    ks_ida_driver_stats(d, &st);
    CHECK(strstr(err.text, "IDA_REP_RES_ERR") != NULL, "non-finite: flag: '%s'", err.text);
    CHECK(st.tolerance_relaxations == 0, "non-finite: %ld relaxations (a residual failure is not a stall)",
          st.tolerance_relaxations);
    printf("ida_driver: %s\n", err.text);
    finish(&d, &c);
  }
  /* Newton stalls beyond t = 0.6 (a wrong Newton matrix): λ's tolerance is
   * relaxed 100-fold while lam_relax x rtol < 0.99 (1e2 .. 1e10 at rtol 1e-9),
   * IDA restarted each time, then the failure line */
  d = create(&c, 1, 0, &o);
  if (d) {
    c.t_wrong = 0.6;
    int rc = ks_ida_driver_advance(d, 1.0, &err);
    double t = time_in(err.text);
    ks_sim_stats st;
    ks_ida_driver_stats(d, &st);
    CHECK(rc == KS_ERR_SOLVER && strstr(err.text, "circle.json: integration failed at t = ") == err.text &&
          strstr(err.text, "IDA_CONV_FAIL") && t >= 0.6 && t < 1.0, "stall: '%s'", err.text);
    realtype tcur = 0;
    IDAGetCurrentTime(d->ida, &tcur);
    CHECK(fabs(t - tcur) <= 1e-9 * tcur, "stall: the line's t = %.9g, IDA's time %.17g", t, tcur);
    CHECK(st.tolerance_relaxations == 5 && d->lam_relax == 1e10 && c.n_consistent == 6,
          "stall: %ld relaxations, lam_relax %g, %ld consistent starts", st.tolerance_relaxations, d->lam_relax,
          c.n_consistent);
    printf("ida_driver: %s\n", err.text);
    finish(&d, &c);
  }
  /* max_steps */
  o.max_steps = 3;
  d = create(&c, 1, 0, &o);
  if (d) {
    int rc = ks_ida_driver_advance(d, 1.0, &err);
    double t = time_in(err.text);
    CHECK(rc == KS_ERR_SOLVER && strstr(err.text, "circle.json: integration stopped at t = ") == err.text &&
          strstr(err.text, "max_steps (3) reached") && t > 0 && t < 1, "max_steps: '%s'", err.text);
    ks_sim_stats st;
    ks_ida_driver_stats(d, &st);
    CHECK(st.steps == 3, "max_steps: %ld steps", st.steps);
    finish(&d, &c);
  }
  o.max_steps = 0;
  /* cancel */
  volatile int stop = 1;
  o.cancel = &stop;
  d = create(&c, 1, 0, &o);
  if (d) {
    int rc = ks_ida_driver_advance(d, 1.0, &err);
    CHECK(rc == KS_ERR_SOLVER && !strcmp(err.text, "interrupted at t = 0"), "cancel: '%s'", err.text);
    finish(&d, &c);
  }
  o.cancel = NULL;
  /* a singular start */
  memset(&c, 0, sizeof c);
  c.singular = 1;
  ks_engine e = engine(&c, 1, 0);
  d = NULL;
  int rc = ks_ida_driver_create(&e, &o, &d, &err);
  CHECK(rc == KS_ERR_SINGULAR && !d && !strcmp(err.text, "circle.json: singular acceleration system at t = 0 (circle) "
                                                         "(dependent constraints left?)"),
        "singular start: %d '%s'", rc, err.text);
  ks_csc_free(&c.A);
}

/* An engine without unknowns: no integrator, the output time advances. */
/* A Newton stall (wrong Newton matrix beyond t = 0.6) with the engine's
 * hooks: the stall hook answers the first two stalls itself (restarts with
 * lam_relax unchanged), then the driver relaxes λ 100-fold five times (1e2 ..
 * 1e10 at rtol 1e-9), then raises the floor 1e3, 1e4, 1e5, 1e6 eps (the
 * floor op called with those k), projecting before each of the 11 restarts;
 * then the failure line. A projection that fails stops the run at the first
 * stall with its own line. */
static void check_hooks(void) {
  ks_sim_options o = options();
  ks_error err = {0};
  circle c;
  memset(&c, 0, sizeof c);
  ks_engine e = engine(&c, 1, 0);
  e.ops = &circle_full_ops;
  c.t_wrong = 0.6;
  c.stall_own = 2;
  ks_ida_driver *d = NULL;
  int rc = ks_ida_driver_create(&e, &o, &d, &err);
  CHECK(!rc && d, "hooks: create: %s", err.text);
  if (!d) return;
  rc = ks_ida_driver_advance(d, 1.0, &err);
  ks_sim_stats st;
  ks_ida_driver_stats(d, &st);
  printf("ida_driver: hooks: %ld stalls, %ld relaxations, lam_relax %g, floors %ld (k %g .. %g), %ld projections: %s\n",
         c.n_stall, st.tolerance_relaxations, d->lam_relax, c.n_floor, c.floor_k[0], c.floor_k[c.n_floor > 0 ? c.n_floor - 1 : 0],
         c.n_project, err.text);
  CHECK(rc == KS_ERR_SOLVER && strstr(err.text, "IDA_CONV_FAIL"), "hooks: '%s'", err.text);
  CHECK(st.tolerance_relaxations == 11 && d->lam_relax == 1e10, "hooks: %ld relaxations, lam_relax %g (2 own + 5 + 4)",
        st.tolerance_relaxations, d->lam_relax);
  CHECK(c.n_project == 11 && c.n_consistent == 12, "hooks: %ld projections, %ld consistent starts (11, 12)", c.n_project,
        c.n_consistent);
  const double eps = 2.220446049250313e-16, want[4] = {1e3 * eps, 1e4 * eps, 1e5 * eps, 1e6 * eps};
  int floors_ok = c.n_floor == 4;
  for (int i = 0; i < 4 && floors_ok; i++) floors_ok = fabs(c.floor_k[i] - want[i]) <= 1e-12 * want[i];
  CHECK(floors_ok, "hooks: floor raised %ld times (k[0] %g), expected 1e3 .. 1e6 eps", c.n_floor, c.floor_k[0]);
  CHECK(c.n_stall >= 3, "hooks: the stall hook asked %ld times", c.n_stall);
  finish(&d, &c);

  memset(&c, 0, sizeof c);
  e = engine(&c, 1, 0);
  e.ops = &circle_full_ops;
  c.t_wrong = 0.6;
  c.project_fail = 1;
  rc = ks_ida_driver_create(&e, &o, &d, &err);
  CHECK(!rc && d, "hooks: create: %s", err.text);
  if (!d) return;
  rc = ks_ida_driver_advance(d, 1.0, &err);
  printf("ida_driver: projection fails: %s\n", err.text);
  CHECK(rc == KS_ERR_SOLVER && strstr(err.text, "could not be projected back onto its constraints") &&
            strstr(err.text, "(circle)") && c.n_project == 1,
        "projection failure: %d '%s', %ld projections", rc, err.text, c.n_project);
  finish(&d, &c);
}

static void check_empty(void) {
  circle c;
  memset(&c, 0, sizeof c);
  c.empty = 1;
  ks_engine e = engine(&c, 1, 0);
  e.ny = e.off_alg = e.nlam = 0;
  ks_sim_options o = options();
  ks_ida_driver *d = NULL;
  ks_error err = {0};
  CHECK(!ks_ida_driver_create(&e, &o, &d, &err) && d && !d->ida, "empty: %s", err.text);
  if (!d) return;
  CHECK(!ks_ida_driver_advance(d, 3.0, &err) && d->t == 3.0, "empty: advance");
  ks_sim_stats st;
  ks_ida_driver_stats(d, &st);
  CHECK(st.steps == 0 && st.unknowns == 0 && st.t == 3.0, "empty: stats");
  ks_ida_driver_free(&d);
  CHECK(d == NULL, "free sets NULL");
}

int main(void) {
  load_model();
  if (!g_model) return tu_result("ida_driver");
  check_closed_form(1);
  check_closed_form(0);
  check_t_stop();
  check_restart();
  check_switch_at_output();
  check_failures();
  check_hooks();
  check_empty();
  ks_model_free(&g_model);
  ks_scene_free(&g_scene);
  return tu_result("ida_driver");
}
