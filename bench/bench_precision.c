/* Work-precision sweep (issue #5, bench/precision): wall time against error
 * for rtol = 1e-3 .. 1e-11 (atol = rtol / 100: every case is metre-scale, so
 * atol is rtol times 1 cm of position or 0.01 rad), on every formulation and
 * integrator a case takes: maximal + bdf, joint + bdf, joint + erk and, for
 * scenes with loop closures, reduced + bdf and reduced + erk (the formulation
 * auto takes for them; erk is ARKODE's Dormand-Prince 5(4), issue 16).
 *
 * Cases and references (error = max over the output times and the tracked
 * quantities of |got - ref|; Andrews: max relative error of its seven angles
 * at t = 0.03):
 *   rhombic      pin1.q = θ every 0.01 s over [0, 1] s; exact eq. 83 (ks_exact_pendulum)
 *   chain2/10    mass centre of the last rod every 0.01 s over [0, 1] s; the
 *                minimal-coordinate Lagrangian of the N-rod pendulum written here
 *                (RK4 at h and h/2, Richardson-extrapolated), checked against
 *                tight runs of both formulations (`check` lines)
 *   chain100     the same quantity; reference a joint-path run at rtol 1e-12,
 *                cross-checked against a maximal-path run at rtol 1e-12
 *   pendulum     IFToMM A01, P1.x, P1.y every 0.01 s over 10 s; exact solution
 *   andrews      Test Set SOLN at t = 0.03 (output every 1 ms)
 *   bricard      IFToMM A04, link3 mass centre every 0.01 s over 10 s; tight run
 *   flyball      IFToMM A05, s.q every 0.01 s over 10 s; tight run
 *   fourbars40   ground0/20/40.q every 0.01 s over 20 s; tight run
 * "tight run": the first of rtol 1e-12, 1e-11, 1e-10 (atol / 100) that
 * succeeds on the maximal path, cross-checked against the joint path at the
 * same tolerance where that path accepts the scene.
 *
 *   bench_precision SCENE_DIR [--reps N] [--table FILE] [--only CASE] [--limit S]
 *                   [--emin E] [--emax E] [--form maximal|joint|reduced] [--integ bdf|erk]
 *                   [--max-steps N] [--no-planar 1] [--no-check 1]
 * --emin/--emax: rtol = 1e-emin .. 1e-emax (default 3 .. 11); --form, --integ:
 * those series only; --max-steps: ks_sim_options.max_steps of every measured
 * run (default 20000000: a guard beside the wall-time limit); --no-planar 1:
 * the maximal path in 3-D for planar scenes; --no-check 1: no cross-check runs
 * of the reference (reruns of a few cases).
 * one line per run (integrator= is new in issue 16; a line without it is bdf):
 *   bench=precision case=.. formulation=.. integrator=.. rtol=.. atol=.. status=ok wall_s=.. cpu_s=.. steps=..
 *     res_evals=.. jac_evals=.. error=.. reps=..
 *   bench=precision case=.. formulation=.. integrator=.. rtol=.. status=failed t_fail=.. reason="..."
 *   bench=precision case=.. formulation=.. integrator=.. status=declined reason="..."
 * res_evals: IDA's residual evaluations (bdf) or ERKStep's right-hand-side
 * evaluations (erk); jac_evals: Newton-matrix evaluations (0 for erk). A run
 * whose tracked values are not finite is reported failed ("non-finite").
 *   bench=precision_ref case=.. kind=.. ... and bench=precision_check case=.. against=.. diff=..
 * wall_s: the simulation's own wall time (ks_sim_stats), median; cpu_s: CPU time of
 * the process over the ks_sim_advance calls, median (steadier on a loaded machine).
 * Repeats: --reps (default 5), 2 reps + 1 for runs under 20 ms, 3 for runs over
 * 0.3 s, 1 over 2 s. A run longer than --limit seconds (default 180: fourbars40 maximal at rtol 1e-10 / 1e-11 takes 63 / 69 s of CPU) is cancelled
 * and reported failed. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "kanesim/exact.h"
#include "kanesim/model.h"
#include "kanesim/sim.h"

#define MAXQ 8     /* tracked quantities per case */
#define MAXOUT 2001 /* output times per case */

enum { REF_RHOMBIC, REF_PENDULUM, REF_LAGRANGE, REF_TESTSET, REF_TIGHT, REF_TIGHT_JOINT, REF_FOURBARS };

/* One benchmark case. */
typedef struct {
  const char *name;
  const char *file;    /* scene file in SCENE_DIR, or NULL for a generator */
  int chain_n;         /* > 0: gen chain of that many rods */
  int fourbars_n;      /* > 0: gen fourbars of that many */
  double t_end, dt_out;
  int nq;
  const char *col[MAXQ];
  int ref;             /* REF_* */
  int final_relative;  /* 1: error only at t_end, relative to |ref| */
} pcase;

/* Tracked values of one run: nout x nq. */
typedef struct {
  int nout, nq;
  double v[MAXOUT][MAXQ];
} track;

static volatile int g_cancel;
static int g_no_planar; /* --no-planar 1: ks_sim_options.no_planar */
static long g_max_steps = 20000000L; /* --max-steps: ks_sim_options.max_steps */
static volatile sig_atomic_t g_alarm;

/* Alarm handler: cancel the running simulation. */
static void on_alarm(int sig) {
  (void)sig;
  g_cancel = 1;
  g_alarm = 1;
}

/* Compare doubles for qsort. */
static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Outcome of one run. */
typedef struct {
  int status;          /* 0 ok, 1 failed, 2 declined */
  double t_fail;
  char reason[640];
  ks_sim_stats st;
  double cpu_s;        /* CPU time of this process over the advance calls */
} outcome;

/* CPU seconds of this process (less disturbed than wall time on a shared machine). */
static double cpu_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Run model m with the given tolerances, formulation and integrator, recording
 * the case's tracked columns at every output time into tr. limit: wall seconds. */
static void run_once(const pcase *c, const ks_model *m, double rtol, double atol, int form, int integ, int limit,
                     track *tr, outcome *oc) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.formulation = form;
  o.integrator = integ;
  o.max_steps = g_max_steps;
  o.rtol = rtol;
  o.atol = atol;
  o.t_stop = c->t_end;
  o.no_planar = g_no_planar;
  o.cancel = &g_cancel;
  memset(oc, 0, sizeof *oc);
  ks_sim *s = NULL;
  ks_error err = {0};
  if (ks_sim_create(m, &o, &s, &err)) {
    oc->status = 2;
    snprintf(oc->reason, sizeof oc->reason, "%s", err.text);
    return;
  }
  int nc = ks_sim_ncolumns(s), idx[MAXQ];
  for (int q = 0; q < c->nq; q++) {
    idx[q] = -1;
    for (int i = 0; i < nc; i++)
      if (!strcmp(ks_sim_column_name(s, i), c->col[q])) idx[q] = i;
    if (idx[q] < 0) {
      oc->status = 1;
      snprintf(oc->reason, sizeof oc->reason, "no output column %s", c->col[q]);
      ks_sim_free(&s);
      return;
    }
  }
  double *row = malloc(sizeof(double) * (size_t)nc);
  int nout = (int)lround(c->t_end / c->dt_out) + 1;
  tr->nout = nout;
  tr->nq = c->nq;
  g_cancel = 0;
  g_alarm = 0;
  alarm((unsigned)limit);
  for (int k = 0; k < nout; k++) {
    double t = k == nout - 1 ? c->t_end : c->dt_out * k;
    double c0 = cpu_now();
    int rc = k > 0 ? ks_sim_advance(s, t, &err) : 0;
    oc->cpu_s += cpu_now() - c0;
    if (rc) {
      oc->status = 1;
      oc->t_fail = ks_sim_time(s);
      snprintf(oc->reason, sizeof oc->reason, "%s%s", g_alarm ? "wall-time limit: " : "", err.text);
      break;
    }
    ks_sim_output_row(s, row, &err);
    int bad = -1;
    for (int q = 0; q < c->nq; q++) {
      tr->v[k][q] = row[idx[q]];
      if (!isfinite(row[idx[q]]) && bad < 0) bad = q;
    }
    if (bad >= 0) {
      oc->status = 1;
      oc->t_fail = t;
      snprintf(oc->reason, sizeof oc->reason, "non-finite output: %s = %g at t = %.6g", c->col[bad],
               row[idx[bad]], t);
      break;
    }
  }
  alarm(0);
  ks_sim_get_stats(s, &oc->st);
  free(row);
  ks_sim_free(&s);
}

/* Error of run a against reference r for case c. */
static double track_error(const pcase *c, const track *a, const track *r) {
  double e = 0;
  if (c->final_relative) {
    int k = a->nout - 1;
    for (int q = 0; q < c->nq; q++) e = fmax(e, fabs(a->v[k][q] - r->v[k][q]) / fabs(r->v[k][q]));
    return e;
  }
  for (int k = 0; k < a->nout; k++)
    for (int q = 0; q < c->nq; q++) e = fmax(e, fabs(a->v[k][q] - r->v[k][q]));
  return e;
}

/* ------------------------------------------------ the independent Lagrangian */

/* Accelerations of the planar N-rod pendulum in absolute angles φ (from +x,
 * about z): rods of mass 1, length 1, centroidal inertia 1/12, gravity 9.81 in
 * -y. M_ij = g_ij cos(φi − φj), g_ij = 1/2 + N − max(i,j) (i ≠ j, 1-based),
 * g_ii = 1/4 + N − i + 1/12; Σ_j g_ij [cos(φi−φj) φ̈j + sin(φi−φj) φ̇j²] =
 * −9.81 (N − i + 1/2) cos φi. Solved by Gaussian elimination (M is SPD).
 * y = [φ (n), φ̇ (n)], dy the same; A is n*n scratch. */
static void lagrange_rhs(int n, const double *y, double *dy, double *A) {
  double b[16];
  for (int i = 0; i < n; i++) {
    double rhs = -9.81 * (n - i - 0.5) * cos(y[i]); /* 0-based i: N - (i+1) + 1/2 */
    for (int j = 0; j < n; j++) {
      int mx = i > j ? i : j;
      double g = i == j ? 0.25 + (n - i - 1) + 1.0 / 12 : 0.5 + (n - mx - 1);
      A[i * n + j] = g * cos(y[i] - y[j]);
      rhs -= g * sin(y[i] - y[j]) * y[n + j] * y[n + j];
    }
    b[i] = rhs;
  }
  for (int k = 0; k < n; k++) /* Cholesky-free elimination, no pivoting needed (SPD) */
    for (int i = k + 1; i < n; i++) {
      double f = A[i * n + k] / A[k * n + k];
      for (int j = k; j < n; j++) A[i * n + j] -= f * A[k * n + j];
      b[i] -= f * b[k];
    }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int j = i + 1; j < n; j++) s -= A[i * n + j] * dy[n + j];
    dy[n + i] = s / A[i * n + i];
  }
  for (int i = 0; i < n; i++) dy[i] = y[n + i];
}

/* Mass centre of the last rod from the absolute angles. */
static void lagrange_tip(int n, const double *y, double *x, double *yy) {
  double px = 0, py = 0;
  for (int j = 0; j < n - 1; j++) {
    px += cos(y[j]);
    py += sin(y[j]);
  }
  *x = px + 0.5 * cos(y[n - 1]);
  *yy = py + 0.5 * sin(y[n - 1]);
}

/* Classical RK4 of the Lagrangian from rest at φ = 0, nsub steps per output
 * interval dt_out; last-rod mass centre at each output time into tr. */
static void lagrange_run(int n, double t_end, double dt_out, int nsub, track *tr) {
  double y[32] = {0}, k1[32], k2[32], k3[32], k4[32], w[32], A[256];
  double h = dt_out / nsub;
  int nout = (int)lround(t_end / dt_out) + 1, d = 2 * n;
  tr->nout = nout;
  tr->nq = 2;
  for (int k = 0; k < nout; k++) {
    if (k > 0)
      for (int s = 0; s < nsub; s++) {
        lagrange_rhs(n, y, k1, A);
        for (int i = 0; i < d; i++) w[i] = y[i] + 0.5 * h * k1[i];
        lagrange_rhs(n, w, k2, A);
        for (int i = 0; i < d; i++) w[i] = y[i] + 0.5 * h * k2[i];
        lagrange_rhs(n, w, k3, A);
        for (int i = 0; i < d; i++) w[i] = y[i] + h * k3[i];
        lagrange_rhs(n, w, k4, A);
        for (int i = 0; i < d; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      }
    lagrange_tip(n, y, &tr->v[k][0], &tr->v[k][1]);
  }
}

/* The row of N parallelogram four-bars (gen fourbars: N + 1 cranks and N
 * couplers, uniform 1 kg, 1 m rods, cranks pinned at (k, 0)) keeps every crank
 * at the same absolute angle α and translates the couplers: one degree of
 * freedom, J α̈ = −9.81 cos α ((N + 1)/2 + N), J = (N + 1)/3 + N. y = (α, α̇). */
static void fourbars_rhs(int n, const double *y, double *dy) {
  double J = (n + 1) / 3.0 + n;
  dy[0] = y[1];
  dy[1] = -9.81 * cos(y[0]) * ((n + 1) / 2.0 + n) / J;
}

/* RK4 of that ODE from α = π/2, α̇ = −1 (the generator's start), nsub steps
 * per output interval; α at each output time into every tracked column. */
static void fourbars_run(int n, double t_end, double dt_out, int nsub, int nq, track *tr) {
  double y[2] = {1.5707963267948966, -1.0}, k1[2], k2[2], k3[2], k4[2], w[2], h = dt_out / nsub;
  int nout = (int)lround(t_end / dt_out) + 1;
  tr->nout = nout;
  tr->nq = nq;
  for (int k = 0; k < nout; k++) {
    if (k > 0)
      for (int s = 0; s < nsub; s++) {
        fourbars_rhs(n, y, k1);
        for (int i = 0; i < 2; i++) w[i] = y[i] + 0.5 * h * k1[i];
        fourbars_rhs(n, w, k2);
        for (int i = 0; i < 2; i++) w[i] = y[i] + 0.5 * h * k2[i];
        fourbars_rhs(n, w, k3);
        for (int i = 0; i < 2; i++) w[i] = y[i] + h * k3[i];
        fourbars_rhs(n, w, k4);
        for (int i = 0; i < 2; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      }
    for (int q = 0; q < nq; q++) tr->v[k][q] = y[0];
  }
}

/* ---------------------------------------------------------------- driver */

/* Load and compile a scene file, or a generated one. */
static ks_model *load_case(const pcase *c, const char *dir, ks_scene **sc) {
  ks_error err = {0};
  ks_model *m = NULL;
  char path[4096];
  *sc = NULL;
  if (c->chain_n) {
    if (ks_gen_chain_scene(c->chain_n, sc, &err)) goto fail;
  } else if (c->fourbars_n) {
    char tmpl[] = "/tmp/kanesim_fourbars_XXXXXX";
    int fd = mkstemp(tmpl);
    FILE *f = fdopen(fd, "w");
    ks_gen_fourbars_write(f, c->fourbars_n);
    fclose(f);
    int rc = ks_scene_load_file(tmpl, sc, &err);
    remove(tmpl);
    if (rc) goto fail;
  } else {
    snprintf(path, sizeof path, "%s/%s", dir, c->file);
    if (ks_scene_load_file(path, sc, &err)) goto fail;
  }
  if (ks_model_compile(*sc, &m, &err)) goto fail;
  return m;
fail:
  fprintf(stderr, "%s: %s\n", c->name, err.text);
  return NULL;
}

/* Print the one-line form of a failed or declined run of series (form, integ). */
static void print_not_ok(const pcase *c, int form, int integ, double rtol, const outcome *oc, FILE *tf) {
  const char *fn = ks_formulation_name(form), *in = ks_integrator_name(integ);
  if (oc->status == 2) {
    printf("bench=precision case=%s formulation=%s integrator=%s status=declined reason=\"%s\"\n", c->name, fn, in,
           oc->reason);
    if (tf) fprintf(tf, "| %s | %s | %s | all | declined: %s | | | | | |\n", c->name, fn, in, oc->reason);
  } else {
    printf("bench=precision case=%s formulation=%s integrator=%s rtol=%.0e atol=%.0e status=failed t_fail=%.6g "
           "steps=%ld reason=\"%s\"\n", c->name, fn, in, rtol, rtol * 1e-2, oc->t_fail, oc->st.steps, oc->reason);
    if (tf)
      fprintf(tf, "| %s | %s | %s | %.0e | failed at t = %.4g s after %ld steps: %s | | | | | |\n", c->name, fn, in,
              rtol, oc->t_fail, oc->st.steps, oc->reason);
  }
  fflush(stdout);
}

/* Compare the reference with the tightest run of formulation f that succeeds
 * (rtol 1e-12, 1e-11, .. 1e-8, atol rtol / 100); one line. */
static void cross_check(const pcase *c, const ks_model *m, int f, int limit, const track *ref, track *tmp,
                        const char *refname) {
  outcome oc;
  for (double r = 1e-12; r <= 1.1e-8; r *= 10) {
    run_once(c, m, r, r * 1e-2, f, KS_INTEGRATOR_BDF, limit * 5, tmp, &oc);
    if (oc.status == 0) {
      printf("bench=precision_check case=%s reference=%s against=%s rtol=%.0e atol=%.0e diff=%.3e\n", c->name,
             refname, ks_formulation_name(f), r, r * 1e-2, track_error(c, tmp, ref));
      return;
    }
    printf("bench=precision_check case=%s against=%s rtol=%.0e status=%s reason=\"%s\"\n", c->name,
           ks_formulation_name(f), r, oc.status == 2 ? "declined" : "failed", oc.reason);
    if (oc.status == 2) return;
  }
}

/* Build the reference of case c into ref; prints how. Returns 0 or -1. */
static int make_reference(const pcase *c, const ks_model *m, int limit, int check, track *ref, track *tmp) {
  int nout = (int)lround(c->t_end / c->dt_out) + 1;
  outcome oc;
  ref->nout = nout;
  ref->nq = c->nq;
  if (c->ref == REF_RHOMBIC || c->ref == REF_PENDULUM) {
    double omega = c->ref == REF_RHOMBIC ? sqrt(6 * 9.81 / (5 * 0.5)) : sqrt(9.81);
    double th0 = c->ref == REF_RHOMBIC ? 0.3490658503988659 : 1.5707963267948966;
    for (int k = 0; k < nout; k++) {
      double t = k == nout - 1 ? c->t_end : c->dt_out * k, th;
      ks_exact_pendulum(th0, omega, t, &th, NULL, NULL);
      if (c->ref == REF_RHOMBIC) {
        ref->v[k][0] = th;
      } else {
        ref->v[k][0] = sin(th);
        ref->v[k][1] = -cos(th);
      }
    }
    printf("bench=precision_ref case=%s kind=exact\n", c->name);
    return 0;
  }
  if (c->ref == REF_TESTSET) {
    static const double soln[7] = {0.1581077119629904e+2, -0.1575637105984298e+2, 0.4082224013073101e-1,
                                   -0.5347301163226948e+0, 0.5244099658805304e+0, 0.5347301163226948e+0,
                                   0.1048080741042263e+1};
    for (int q = 0; q < 7; q++) ref->v[nout - 1][q] = soln[q];
    printf("bench=precision_ref case=%s kind=testset_soln\n", c->name);
    return 0;
  }
  if (c->ref == REF_LAGRANGE || c->ref == REF_FOURBARS) {
    static track half;
    int nsub = c->ref == REF_LAGRANGE ? 256 : 64;
    if (c->ref == REF_LAGRANGE) {
      lagrange_run(c->chain_n, c->t_end, c->dt_out, nsub, tmp);
      lagrange_run(c->chain_n, c->t_end, c->dt_out, 2 * nsub, &half);
    } else {
      fourbars_run(c->fourbars_n, c->t_end, c->dt_out, nsub, c->nq, tmp);
      fourbars_run(c->fourbars_n, c->t_end, c->dt_out, 2 * nsub, c->nq, &half);
    }
    double est = 0;
    for (int k = 0; k < nout; k++)
      for (int q = 0; q < c->nq; q++) {
        double d = (half.v[k][q] - tmp->v[k][q]) / 15; /* error of the h/2 run, RK4 */
        ref->v[k][q] = half.v[k][q] + d;                /* Richardson extrapolation */
        est = fmax(est, fabs(d));
      }
    printf("bench=precision_ref case=%s kind=%s h=%.3e richardson_est_h2=%.3e\n", c->name,
           c->ref == REF_LAGRANGE ? "lagrange_rk4_richardson" : "one_dof_ode_rk4_richardson", c->dt_out / (2 * nsub),
           est);
    /* checks: tight runs of both formulations */
    for (int f = KS_FORMULATION_MAXIMAL; f <= KS_FORMULATION_JOINT && check; f++)
      cross_check(c, m, f, limit, ref, tmp, "ode");
    return 0;
  }
  /* tight runs */
  int first = c->ref == REF_TIGHT_JOINT ? KS_FORMULATION_JOINT : KS_FORMULATION_MAXIMAL;
  int other = first == KS_FORMULATION_JOINT ? KS_FORMULATION_MAXIMAL : KS_FORMULATION_JOINT;
  double rt = 0;
  for (double r = 1e-12; r <= 1.1e-10; r *= 10) {
    run_once(c, m, r, r * 1e-2, first, KS_INTEGRATOR_BDF, limit * 5, ref, &oc);
    if (oc.status == 0) {
      rt = r;
      break;
    }
    printf("bench=precision_ref case=%s formulation=%s rtol=%.0e status=failed reason=\"%s\"\n", c->name,
           ks_formulation_name(first), r, oc.reason);
  }
  if (rt == 0) return -1;
  printf("bench=precision_ref case=%s kind=tight_run formulation=%s rtol=%.0e atol=%.0e steps=%ld wall_s=%.3f\n",
         c->name, ks_formulation_name(first), rt, rt * 1e-2, oc.st.steps, oc.st.wall_s);
  if (check) cross_check(c, m, other, limit, ref, tmp, ks_formulation_name(first));
  return 0;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: bench_precision SCENE_DIR [--reps N] [--table FILE] [--only CASE] [--limit S] "
                    "[--emin E] [--emax E] [--form maximal|joint|reduced] [--integ bdf|erk] [--max-steps N] [--no-planar 1] "
                    "[--no-check 1]\n");
    return 2;
  }
  int reps = 5, limit = 180, emin = 3, emax = 11, only_form = -1, only_integ = -1;
  int check = 1;
  const char *table = NULL, *only = NULL;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
    if (!strcmp(argv[i], "--table")) table = argv[i + 1];
    if (!strcmp(argv[i], "--only")) only = argv[i + 1];
    if (!strcmp(argv[i], "--limit")) limit = atoi(argv[i + 1]);
    if (!strcmp(argv[i], "--emin")) emin = atoi(argv[i + 1]);
    if (!strcmp(argv[i], "--emax")) emax = atoi(argv[i + 1]);
    if (!strcmp(argv[i], "--no-planar")) g_no_planar = atoi(argv[i + 1]);
    if (!strcmp(argv[i], "--no-check")) check = !atoi(argv[i + 1]);
    if (!strcmp(argv[i], "--max-steps")) g_max_steps = atol(argv[i + 1]);
    if (!strcmp(argv[i], "--form"))
      only_form = !strcmp(argv[i + 1], "joint")     ? KS_FORMULATION_JOINT
                  : !strcmp(argv[i + 1], "reduced") ? KS_FORMULATION_REDUCED
                                                    : KS_FORMULATION_MAXIMAL;
    if (!strcmp(argv[i], "--integ")) only_integ = !strcmp(argv[i + 1], "erk") ? KS_INTEGRATOR_ERK : KS_INTEGRATOR_BDF;
  }
  if (reps < 1) reps = 1;
  if (reps > 64) reps = 64;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_alarm;
  sigaction(SIGALRM, &sa, NULL);
  static const pcase cases[] = {
      {"rhombic", "rhombic_linkage.json", 0, 0, 1.0, 0.01, 1, {"pin1.q"}, REF_RHOMBIC, 0},
      {"chain2", NULL, 2, 0, 1.0, 0.01, 2, {"rod2.x", "rod2.y"}, REF_LAGRANGE, 0},
      {"chain10", NULL, 10, 0, 1.0, 0.01, 2, {"rod10.x", "rod10.y"}, REF_LAGRANGE, 0},
      {"chain100", NULL, 100, 0, 1.0, 0.01, 2, {"rod100.x", "rod100.y"}, REF_TIGHT_JOINT, 0},
      {"pendulum", "iftomm_simple_pendulum.json", 0, 0, 10.0, 0.01, 2, {"P1.x", "P1.y"}, REF_PENDULUM, 0},
      {"andrews", "iftomm_andrews.json", 0, 0, 0.03, 0.001, 7, {"O.q", "R.q", "B.q", "F.q", "A5.q", "G.q", "A7.q"},
       REF_TESTSET, 1},
      {"bricard", "iftomm_bricard.json", 0, 0, 10.0, 0.01, 3, {"link3.x", "link3.y", "link3.z"}, REF_TIGHT, 0},
      {"flyball", "iftomm_flyball_governor.json", 0, 0, 10.0, 0.01, 1, {"s.q"}, REF_TIGHT_JOINT, 0},
      {"fourbars40", NULL, 0, 40, 20.0, 0.01, 3, {"ground0.q", "ground20.q", "ground40.q"}, REF_FOURBARS, 0},
  };
  FILE *tf = table ? fopen(table, "w") : NULL;
  if (tf) {
    fprintf(tf, "| case | formulation | integrator | rtol | wall time (ms, median) | CPU time (ms, median) | steps "
                "| residual / rhs evals | Jacobian evals | error |\n");
    fprintf(tf, "|---|---|---|---|---|---|---|---|---|---|\n");
  }
  static track ref, got, tmp;
  for (size_t ci = 0; ci < sizeof cases / sizeof cases[0]; ci++) {
    const pcase *c = &cases[ci];
    if (only && strcmp(only, c->name)) continue;
    ks_scene *sc = NULL;
    ks_model *m = load_case(c, argv[1], &sc);
    if (!m) continue;
    if (make_reference(c, m, limit, check, &ref, &tmp)) {
      printf("bench=precision case=%s status=no_reference\n", c->name);
      ks_model_free(&m);
      ks_scene_free(&sc);
      continue;
    }
    fflush(stdout);
    /* the series: formulation + integrator; reduced only where there are loops */
    static const int series[][2] = {{KS_FORMULATION_MAXIMAL, KS_INTEGRATOR_BDF}, {KS_FORMULATION_JOINT, KS_INTEGRATOR_BDF},
                                    {KS_FORMULATION_JOINT, KS_INTEGRATOR_ERK},   {KS_FORMULATION_REDUCED, KS_INTEGRATOR_BDF},
                                    {KS_FORMULATION_REDUCED, KS_INTEGRATOR_ERK}};
    for (size_t si = 0; si < sizeof series / sizeof series[0]; si++) {
      int f = series[si][0], in = series[si][1];
      if ((only_form >= 0 && f != only_form) || (only_integ >= 0 && in != only_integ)) continue;
      if (f == KS_FORMULATION_REDUCED && m->nclosure_row == 0) continue;
      for (int e = emin; e <= emax; e++) {
        double rtol = pow(10.0, -e), atol = rtol * 1e-2, wall[64];
        outcome oc;
        int n = 0;
        double err = 0, cpu[64];
        int want = reps;
        for (int r = 0; r < want && r < 64; r++) {
          run_once(c, m, rtol, atol, f, in, limit, &got, &oc);
          if (oc.status) break;
          cpu[n] = oc.cpu_s;
          wall[n++] = oc.st.wall_s;
          if (r == 0) err = track_error(c, &got, &ref);
          if (r == 0 && oc.st.wall_s < 0.02) want = 2 * reps + 1; /* more repeats for fast runs */
          if (oc.st.wall_s > 2.0 || (r >= 2 && oc.st.wall_s > 0.3)) break; /* fewer for slow runs */
        }
        if (oc.status) {
          print_not_ok(c, f, in, rtol, &oc, tf);
          if (oc.status == 2) break;
          continue;
        }
        qsort(wall, (size_t)n, sizeof(double), cmp_double);
        qsort(cpu, (size_t)n, sizeof(double), cmp_double);
        double med = n % 2 ? wall[n / 2] : 0.5 * (wall[n / 2 - 1] + wall[n / 2]);
        double cmed = n % 2 ? cpu[n / 2] : 0.5 * (cpu[n / 2 - 1] + cpu[n / 2]);
        printf("bench=precision case=%s formulation=%s integrator=%s rtol=%.0e atol=%.0e status=ok wall_s=%.6f "
               "cpu_s=%.6f steps=%ld res_evals=%ld jac_evals=%ld error=%.3e reps=%d\n", c->name, ks_formulation_name(f),
               ks_integrator_name(in), rtol, atol, med, cmed, oc.st.steps, oc.st.res_evals, oc.st.jac_evals, err, n);
        if (tf)
          fprintf(tf, "| %s | %s | %s | %.0e | %.3f (%d) | %.3f | %ld | %ld | %ld | %.2e |\n", c->name,
                  ks_formulation_name(f), ks_integrator_name(in), rtol, 1e3 * med, n, 1e3 * cmed, oc.st.steps,
                  oc.st.res_evals, oc.st.jac_evals, err);
        fflush(stdout);
      }
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  if (tf) fclose(tf);
  return 0;
}
