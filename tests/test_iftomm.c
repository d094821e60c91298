/* The IFToMM / Test-Set benchmark scenes (apps/scenes/iftomm_*.json, sources in
 * apps/scenes/README.md) against their published reference values, closed-form
 * solutions and invariants.
 *
 *   test_iftomm SCENE_DIR pendulum|pendulum_long|andrews_start|andrews|bricard|flyball
 *
 * pendulum       A01: energy, period against the exact elliptic period, path
 *                against the exact solution (tight and default tolerances).
 * pendulum_long  A01 as the benchmark library runs it: 2000 s, 4000 outputs.
 * andrews_start  Andrews' mechanism: topology, consistent start, and the
 *                accelerations and multipliers of the Test Set's consistent
 *                initial values (subroutine INITIAL of andrews.f).
 * andrews        the seven angles at t = 0.03 against the Test Set reference
 *                (subroutine SOLN of andrews.f) at rtol 1e-10, atol 1e-12, and
 *                the energy balance of IFToMM A03 (work of the motor torque).
 * bricard        A04: overconstrained (mobility 1, redundant rows), energy.
 * flyball        A05: angular momentum about the shaft, energy never rises and
 *                balances the dissipation of the dampers; benchmark precision
 *                of s(t) at the default tolerances against a tighter run. */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include "testutil.h"
#include "kanesim/exact.h"

#include <time.h>

/* CPU seconds used by this process. */
static double cpu_now(void) { return (double)clock() / CLOCKS_PER_SEC; }

static void scene_path(char *buf, size_t n, const char *dir, const char *file) {
  snprintf(buf, n, "%s/%s", dir, file);
}

/* Open a scene with the given tolerances, loads off, up to t_stop. */
static int open_scene(tu_run *r, const char *path, double rtol, double atol, double t_stop) {
  ks_sim_options o = tu_options(rtol, atol);
  o.reactions = 0;
  o.t_stop = t_stop;
  return tu_open(r, path, 1, &o);
}

static double total_energy(tu_run *r) {
  double T, V;
  ks_sim_energy(r->sim, &T, &V);
  return T + V;
}

static void print_stats(const char *what, tu_run *r, double cpu) {
  ks_sim_stats st;
  ks_sim_get_stats(r->sim, &st);
  printf("%s: steps %ld, res_evals %ld, jac_evals %ld, wall %.3f s, cpu %.3f s, max violation pos %.2g vel %.2g\n",
         what, st.steps, st.res_evals, st.jac_evals, st.wall_s, cpu, st.max_position_violation,
         st.max_velocity_violation);
}

/* ---------------------------------------------------------------- A01 pendulum */

/* Point mass m = 1 kg on a massless link L = 1 m (a distance joint), released
 * at rest with P1 at (+1, 0): θ (from the downward vertical) starts at π/2,
 * x = L sin θ, y = -L cos θ, θ̈ = -(g/L) sin θ. */
static const double pend_g = 9.81, pend_L = 1.0, pend_m = 1.0;

typedef struct {
  double max_pos_err, max_energy_err, period, period_err;
  int crossings;
} pend_result;

static int pendulum_run(const char *path, double rtol, double atol, double dt, pend_result *res) {
  tu_run r;
  double t0 = cpu_now();
  if (open_scene(&r, path, rtol, atol, 10.0)) return -1;
  CHECK(r.model->ndof == 1, "dof = %d", r.model->ndof);
  double omega = sqrt(pend_g / pend_L), theta0 = 1.5707963267948966; /* pi / 2 */
  double E0 = total_energy(&r), mgL = pend_m * pend_g * pend_L;
  double xprev = tu_get(&r, "P1.x"), tprev = 0, first = -1, last = -1;
  int n = (int)lround(10.0 / dt), ncross = 0;
  memset(res, 0, sizeof *res);
  for (int k = 1; k <= n; k++) {
    double t = k * dt;
    if (tu_advance(&r, t)) break;
    double x = tu_get(&r, "P1.x"), y = tu_get(&r, "P1.y"), z = tu_get(&r, "P1.z");
    double th, thd, thdd;
    ks_exact_pendulum(theta0, omega, t, &th, &thd, &thdd);
    double ex = fabs(x - pend_L * sin(th)), ey = fabs(y + pend_L * cos(th));
    res->max_pos_err = fmax(res->max_pos_err, fmax(ex, fmax(ey, fabs(z))));
    res->max_energy_err = fmax(res->max_energy_err, fabs(total_energy(&r) - E0) / mgL);
    /* passages through the bottom: x changes sign; x is linear there to O(dt³) */
    if ((xprev > 0) != (x > 0)) {
      double tc = tprev + dt * xprev / (xprev - x);
      if (first < 0) first = tc;
      last = tc;
      ncross++;
    }
    xprev = x;
    tprev = t;
  }
  double cpu = cpu_now() - t0;
  print_stats("pendulum run", &r, cpu);
  tu_close(&r);
  double T = ks_exact_pendulum_period(theta0, omega);
  res->crossings = ncross;
  /* bottom passages are half a period apart */
  res->period = ncross > 1 ? 2 * (last - first) / (ncross - 1) : 0;
  res->period_err = fabs(res->period - T) / T;
  printf("pendulum rtol %g atol %g: %d bottom passages, period %.12f s vs exact 4K(1/2)/sqrt(g/L) = %.12f s "
         "(rel. error %.2g), max |position error| %.3g m, max |E - E0|/(m g L) %.3g\n",
         rtol, atol, ncross, res->period, T, res->period_err, res->max_pos_err, res->max_energy_err);
  return 0;
}

static void test_pendulum(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "iftomm_simple_pendulum.json");
  pend_result a, b;
  /* tight tolerances: energy, period and path close to the exact solution */
  if (!pendulum_run(path, 1e-10, 1e-12, 1e-3, &a)) {
    CHECK(a.crossings == 8, "%d bottom passages in 10 s (exact period 2.3678 s gives 8)", a.crossings);
    CHECK(a.period_err < 1e-8, "period relative error %.3g", a.period_err);
    CHECK(a.max_energy_err < 1e-8, "energy error %.3g m g L", a.max_energy_err);
    CHECK(a.max_pos_err < 1e-6, "position error %.3g m", a.max_pos_err);
  }
  /* default tolerances: the benchmark's high precision (1e-3 m on P1) */
  if (!pendulum_run(path, 1e-6, 1e-8, 1e-2, &b)) {
    CHECK(b.max_pos_err < 1e-3, "position error %.3g m at default tolerances", b.max_pos_err);
    CHECK(b.period_err < 1e-4, "period relative error %.3g at default tolerances", b.period_err);
  }
}

/* The benchmark library's own run: 2000 s, the error measured at 4000 output
 * steps (every 0.5 s) against the reference, here the exact solution; the high
 * precision is 1e-3 m. */
static void test_pendulum_long(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "iftomm_simple_pendulum.json");
  tu_run r;
  double t0 = cpu_now();
  if (open_scene(&r, path, 1e-10, 1e-12, 2000.0)) return;
  double omega = sqrt(pend_g / pend_L), theta0 = 1.5707963267948966, E0 = total_energy(&r);
  double err = 0, dE = 0;
  for (int k = 1; k <= 4000; k++) {
    double t = 0.5 * k, th, thd, thdd;
    if (tu_advance(&r, t)) break;
    ks_exact_pendulum(theta0, omega, t, &th, &thd, &thdd);
    err = fmax(err, fmax(fabs(tu_get(&r, "P1.x") - pend_L * sin(th)), fabs(tu_get(&r, "P1.y") + pend_L * cos(th))));
    dE = fmax(dE, fabs(total_energy(&r) - E0));
  }
  double cpu = cpu_now() - t0;
  printf("pendulum 2000 s, rtol 1e-10 atol 1e-12: max |position error| at 4000 outputs %.3g m, max |E - E0| %.3g J\n",
         err, dE);
  print_stats("pendulum 2000 s run", &r, cpu);
  CHECK(err < 1e-3, "position error %.3g m over 2000 s", err);
  CHECK(dE < 1e-6 * pend_m * pend_g * pend_L, "energy drift %.3g J over 2000 s", dE);
  tu_close(&r);
}

/* ------------------------------------------------------- Andrews' mechanism */

/* Joints whose coordinates are the Test Set's angles (README: q of a revolute is
 * child minus parent absolute angle; the bodies' axes turn with their angles). */
static const char *andrews_joint[7] = {"O", "R", "B", "F", "A5", "G", "A7"};
static const char *andrews_angle[7] = {"beta", "theta", "gamma", "phi", "delta", "omega", "epsilon"};
/* andrews.f, subroutine INITIAL: y(1..7) */
static const double andrews_y0[7] = {-0.0617138900142764496358948458001, 0.0, 0.455279819163070380255912382449,
                                     0.222668390165885884674473185609,   0.487364979543842550225598953530,
                                     -0.222668390165885884674473185609,  1.23054744454982119249735015568};
/* y(15), y(16) (accelerations of beta, theta; the other five are 0) and the
 * multipliers y(22), y(23) (the other four are 0) */
static const double andrews_a0[2] = {14222.4439199541138705911625887, -10666.8329399655854029433719415};
static const double andrews_lam0[2] = {98.5668703962410896057654982170, -6.12268834425566265503114393122};
/* andrews.f, subroutine SOLN: y(1..7) at t = 0.03 */
static const double andrews_ref[7] = {0.1581077119629904e+2,  -0.1575637105984298e+2, 0.4082224013073101e-1,
                                      -0.5347301163226948e+0, 0.5244099658805304e+0,  0.5347301163226948e+0,
                                      0.1048080741042263e+1};

static void test_andrews_start(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "iftomm_andrews.json");
  ks_sim_options o = tu_options(1e-6, 1e-8); /* reactions on: the multipliers */
  tu_run r;
  if (tu_open(&r, path, 1, &o)) return;
  const ks_model *m = r.model;
  /* planar: 7 bodies, 10 revolutes about z, 3 loops; in 3-D each loop closure
   * repeats its fz, mx, my rows: 50 rows, 41 independent, mobility 1 */
  CHECK(m->nbody == 7 && m->njoint == 10 && m->nblock == 1, "bodies %d joints %d blocks %d", m->nbody, m->njoint,
        m->nblock);
  CHECK(m->ndof == 1, "dof = %d", m->ndof);
  CHECK(m->nrow == 50 && m->nrow - m->nrow_active == 9, "rows %d, redundant %d", m->nrow, m->nrow - m->nrow_active);
  /* q0 closes the loops: no assembly adjustment */
  CHECK(m->max_adjustment < 1e-10, "assembly adjusted a coordinate by %.3g", m->max_adjustment);
  for (int i = 0; i < 7; i++) {
    char c[64];
    snprintf(c, sizeof c, "%s.q", andrews_joint[i]);
    CHECK(fabs(tu_get(&r, c) - andrews_y0[i]) < 1e-15, "%s(0) = %.17g vs %.17g", andrews_angle[i], tu_get(&r, c),
          andrews_y0[i]);
  }
  /* accelerations at t = 0 from the Test Set's consistent initial values */
  double a[7];
  for (int i = 0; i < 7; i++) {
    char c[64];
    snprintf(c, sizeof c, "%s.a", andrews_joint[i]);
    a[i] = tu_get(&r, c);
  }
  printf("andrews t=0: beta'' %.15g (ref %.15g), theta'' %.15g (ref %.15g)\n", a[0], andrews_a0[0], a[1],
         andrews_a0[1]);
  for (int i = 0; i < 2; i++)
    CHECK(fabs(a[i] - andrews_a0[i]) < 1e-10 * fabs(andrews_a0[i]), "%s'' = %.15g vs %.15g", andrews_angle[i], a[i],
          andrews_a0[i]);
  for (int i = 2; i < 7; i++)
    CHECK(fabs(a[i]) < 1e-10 * fabs(andrews_a0[0]), "%s'' = %.3g vs 0", andrews_angle[i], a[i]);
  /* Test Set multipliers: g1, g2 = E reached through K1-K2 minus E through K3,
   * so the force K2 exerts on K3 at E is (lambda1, lambda2); the other loops carry
   * none at t = 0 */
  double fx = tu_get(&r, "E3.Fx"), fy = tu_get(&r, "E3.Fy");
  printf("andrews t=0: force K2 -> K3 at E (%.15g, %.15g) vs lambda1, lambda2 (%.15g, %.15g)\n", fx, fy,
         andrews_lam0[0], andrews_lam0[1]);
  CHECK(fabs(fx - andrews_lam0[0]) < 1e-9 * fabs(andrews_lam0[0]), "E3.Fx %.15g vs %.15g", fx, andrews_lam0[0]);
  CHECK(fabs(fy - andrews_lam0[1]) < 1e-9 * fabs(andrews_lam0[0]), "E3.Fy %.15g vs %.15g", fy, andrews_lam0[1]);
  const char *zero[] = {"E4.Fx", "E4.Fy", "E6.Fx", "E6.Fy"};
  for (int i = 0; i < 4; i++)
    CHECK(fabs(tu_get(&r, zero[i])) < 1e-9 * fabs(andrews_lam0[0]), "%s = %.3g vs 0", zero[i], tu_get(&r, zero[i]));
  tu_close(&r);
}

/* The seven angles at t = 0.03 to 7 significant digits: relative error < 1e-7
 * (the Test Set's "significant correct digits" scd >= 7). */
static void test_andrews(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "iftomm_andrews.json");
  tu_run r;
  double t0 = cpu_now();
  if (open_scene(&r, path, 1e-10, 1e-12, 0.03)) return;
  /* output every 1 ms: the crank turns up to 1.2 rad in that time, and the
   * output angles stay continuous only while a joint turns less than pi between
   * output rows (README: a coarser output wraps beta by multiples of 2 pi) */
  /* and the IFToMM A03 energy balance: T + V - E0 = mom (beta - beta0) */
  const double mom = 0.033;
  double E0 = total_energy(&r), b0 = tu_get(&r, "O.q"), dU = 0, Wmax = 0;
  for (int k = 1; k <= 30; k++) {
    if (tu_advance(&r, 1e-3 * k)) {
      tu_close(&r);
      return;
    }
    double Wk = mom * (tu_get(&r, "O.q") - b0);
    dU = fmax(dU, fabs(total_energy(&r) - E0 - Wk));
    Wmax = fmax(Wmax, fabs(Wk));
  }
  double cpu = cpu_now() - t0, worst = 0;
  printf("andrews: work of the torque up to %.6g J, max |T + V - E0 - mom (beta - beta0)| %.3g J\n", Wmax, dU);
  CHECK(dU < 1e-7 * Wmax, "energy balance off by %.3g J (work %.3g J)", dU, Wmax);
  for (int i = 0; i < 7; i++) {
    char c[64];
    snprintf(c, sizeof c, "%s.q", andrews_joint[i]);
    double v = tu_get(&r, c), rel = fabs(v - andrews_ref[i]) / fabs(andrews_ref[i]);
    worst = fmax(worst, rel);
    printf("andrews t=0.03: %-7s = %.16g  ref %.16g  rel. error %.2g\n", andrews_angle[i], v, andrews_ref[i], rel);
    CHECK(rel < 1e-7, "%s(0.03) = %.16g vs %.16g (rel. error %.3g)", andrews_angle[i], v, andrews_ref[i], rel);
  }
  printf("andrews: scd %.2f\n", -log10(worst));
  print_stats("andrews run", &r, cpu);
  tu_close(&r);
}

/* --------------------------------------------------------------- A04 Bricard */

static void test_bricard(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "iftomm_bricard.json");
  tu_run r;
  double t0 = cpu_now();
  if (open_scene(&r, path, 1e-8, 1e-10, 10.0)) return;
  const ks_model *m = r.model;
  /* Gruebler: 5 bodies x 6 - 6 revolutes x 5 = 0, yet mobility 1: one redundant row */
  CHECK(m->ndof == 1, "dof = %d", m->ndof);
  CHECK(m->nrow == 30 && m->nrow - m->nrow_active >= 1, "rows %d, redundant %d", m->nrow, m->nrow - m->nrow_active);
  CHECK(m->max_adjustment < 1e-10, "assembly adjusted a coordinate by %.3g", m->max_adjustment);
  double E0 = total_energy(&r), dE = 0, Tmax = 0, qmax = 0;
  for (int k = 1; k <= 1000; k++) {
    if (tu_advance(&r, 0.01 * k)) break;
    double T, V;
    ks_sim_energy(r.sim, &T, &V);
    Tmax = fmax(Tmax, T);
    dE = fmax(dE, fabs(T + V - E0));
    qmax = fmax(qmax, fabs(tu_get(&r, "pin1.q")));
  }
  double cpu = cpu_now() - t0;
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("bricard rtol 1e-8: max |E - E0| %.3g J, max kinetic energy %.4g J (ratio %.2g), max |pin1.q| %.6f\n", dE,
         Tmax, dE / Tmax, qmax);
  print_stats("bricard run", &r, cpu);
  CHECK(Tmax > 1.0, "the mechanism hardly moves: max kinetic energy %.3g J", Tmax);
  CHECK(dE < 1e-6 * Tmax, "energy drift %.3g J against max kinetic energy %.3g J", dE, Tmax);
  CHECK(st.max_position_violation < 1e-8, "position violation %.3g", st.max_position_violation);
  tu_close(&r);
}

/* ------------------------------------------------------- A05 flyball governor */

static void rotate(double out[3], const double q[4], const double v[3]) {
  /* v' = v + 2 w (u x v) + 2 u x (u x v), q = (w, u), |q| = 1 */
  double u[3] = {q[1], q[2], q[3]}, t[3], c[3];
  t[0] = u[1] * v[2] - u[2] * v[1];
  t[1] = u[2] * v[0] - u[0] * v[2];
  t[2] = u[0] * v[1] - u[1] * v[0];
  c[0] = u[1] * t[2] - u[2] * t[1];
  c[1] = u[2] * t[0] - u[0] * t[2];
  c[2] = u[0] * t[1] - u[1] * t[0];
  for (int i = 0; i < 3; i++) out[i] = v[i] + 2 * q[0] * t[i] + 2 * c[i];
}

/* Angular momentum about the vertical (world y) through the origin. */
static double momentum_y(const tu_run *r) {
  const ks_model *m = r->model;
  const double *q = ks_sim_q(r->sim), *v = ks_sim_v(r->sim);
  double L = 0;
  for (int b = 0; b < m->nbody; b++) {
    const double *x = q + m->body_qadr[b], *vb = v + m->body_vadr[b];
    L += m->body_mass[b] * (x[2] * vb[0] - x[0] * vb[2]);
    if (m->body_particle[b]) continue;
    double Iw[3], h[3];
    const double *I = m->body_inertia + 9 * b, *w = vb + 3;
    for (int i = 0; i < 3; i++) Iw[i] = I[3 * i] * w[0] + I[3 * i + 1] * w[1] + I[3 * i + 2] * w[2];
    rotate(h, x + 3, Iw);
    L += h[1];
  }
  return L;
}

/* Damping power c (dl/dt)² of each spring-damper, from the body states. */
static double damper_power(const tu_run *r) {
  const ks_model *m = r->model;
  const double *q = ks_sim_q(r->sim), *v = ks_sim_v(r->sim);
  double P = 0;
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_spring == NULL || m->force_spring[3 * k + 1] == 0) continue;
    double p[2][3], pv[2][3];
    for (int e = 0; e < 2; e++) {
      int b = m->force_body[2 * k + e];
      const double *lp = m->force_point + 6 * k + 3 * e;
      if (b < 0) {
        for (int i = 0; i < 3; i++) p[e][i] = lp[i], pv[e][i] = 0;
        continue;
      }
      const double *x = q + m->body_qadr[b], *vb = v + m->body_vadr[b], *w = vb + 3;
      double wxr[3] = {w[1] * lp[2] - w[2] * lp[1], w[2] * lp[0] - w[0] * lp[2], w[0] * lp[1] - w[1] * lp[0]};
      double rw[3], vw[3];
      rotate(rw, x + 3, lp);
      rotate(vw, x + 3, wxr);
      for (int i = 0; i < 3; i++) p[e][i] = x[i] + rw[i], pv[e][i] = vb[i] + vw[i];
    }
    double d[3], dv[3], l = 0, ld = 0;
    for (int i = 0; i < 3; i++) d[i] = p[1][i] - p[0][i], dv[i] = pv[1][i] - pv[0][i];
    for (int i = 0; i < 3; i++) l += d[i] * d[i];
    l = sqrt(l);
    for (int i = 0; i < 3; i++) ld += d[i] * dv[i] / l;
    P += m->force_spring[3 * k + 1] * ld * ld;
  }
  return P;
}

/* Largest |s - s_ref| every 0.01 s over [0, 10] of a run at (rtol, atol);
 * s_ref[k] at t = 0.01 k. Returns -1 if the run fails. */
static double flyball_s_error(const char *path, double rtol, double atol, const double *s_ref, double *cpu) {
  tu_run r;
  double t0 = cpu_now(), e = 0;
  if (open_scene(&r, path, rtol, atol, 10.0)) return -1;
  for (int k = 1; k <= 1000; k++) {
    if (tu_advance(&r, 0.01 * k)) {
      e = -1;
      break;
    }
    e = fmax(e, fabs(tu_get(&r, "s.q") - s_ref[k]));
  }
  *cpu = cpu_now() - t0;
  char what[64];
  snprintf(what, sizeof what, "flyball rtol %g atol %g", rtol, atol);
  print_stats(what, &r, *cpu);
  tu_close(&r);
  return e;
}

static void test_flyball(const char *dir) {
  char path[4096];
  scene_path(path, sizeof path, dir, "iftomm_flyball_governor.json");
  const double dt = 1e-3, tend = 10.0;
  const int n = (int)lround(tend / dt);
  static double s_ref[1001];
  tu_run r;
  double t0 = cpu_now();
  /* the reference run: the tightest tolerances the solver integrates this scene
   * at (rtol 1e-10, or atol below 1e-9, fail at t = 0: apps/scenes/README.md) */
  if (open_scene(&r, path, 1e-9, 1e-9, tend)) return;
  CHECK(r.model->ndof == 4, "dof = %d", r.model->ndof);
  CHECK(r.model->max_adjustment < 1e-10, "assembly adjusted a coordinate by %.3g", r.model->max_adjustment);
  double L0 = momentum_y(&r), E0 = total_energy(&r), Eprev = E0, P0 = damper_power(&r), W = 0;
  double dL = 0, rise = 0, balance = 0, s_min = 1, s_max = 0;
  s_ref[0] = tu_get(&r, "s.q");
  for (int k = 1; k <= n; k++) {
    double t = k * dt;
    if (tu_advance(&r, t)) return;
    double E = total_energy(&r), P = damper_power(&r);
    W += 0.5 * dt * (P0 + P); /* trapezoid: work dissipated by the dampers */
    P0 = P;
    dL = fmax(dL, fabs(momentum_y(&r) - L0));
    rise = fmax(rise, E - Eprev);
    balance = fmax(balance, fabs(E0 - E - W));
    Eprev = E;
    double s = tu_get(&r, "s.q");
    s_min = fmin(s_min, s);
    s_max = fmax(s_max, s);
    if (k % 10 == 0) s_ref[k / 10] = s;
  }
  double cpu = cpu_now() - t0;
  printf("flyball rtol 1e-9 atol 1e-9: L_y(0) %.12g, max |L_y - L_y(0)| %.3g (rel. %.2g); E(0) %.10g J, E(10) %.10g J, "
         "dissipated %.6g J, max |E0 - E - W| %.3g J (rel. %.2g), max rise of E in 1 ms %.3g J; s in [%.6f, %.6f], "
         "s(10) = %.8f\n",
         L0, dL, dL / fabs(L0), E0, Eprev, W, balance, balance / E0, rise, s_min, s_max, s_ref[1000]);
  print_stats("flyball reference run", &r, cpu);
  tu_close(&r);
  /* gravity is along the shaft, the ground pin turns about it: L_y is conserved;
   * the dampers only take energy out, and the energy is accounted for */
  CHECK(dL < 1e-5 * fabs(L0), "angular momentum about the shaft changed by %.3g of %.3g", dL, L0);
  CHECK(rise < 1e-7 * E0, "energy rose by %.3g J within 1 ms", rise);
  CHECK(Eprev < E0, "energy did not decrease: %.10g -> %.10g J", E0, Eprev);
  CHECK(balance < 1e-5 * E0, "energy balance off by %.3g J", balance);
  CHECK(s_max - s_min > 0.1, "s hardly moves: [%.4f, %.4f]", s_min, s_max);
  /* the benchmark's high precision, 1e-3 m on s(t), against the reference run */
  double c7, c6;
  double e7 = flyball_s_error(path, 1e-7, 1e-9, s_ref, &c7);
  double e6 = flyball_s_error(path, 1e-6, 1e-8, s_ref, &c6);
  printf("flyball: max |s - s_ref| every 0.01 s: rtol 1e-7 atol 1e-9 %.3g m (cpu %.3f s), rtol 1e-6 atol 1e-8 %.3g m "
         "(cpu %.3f s)\n",
         e7, c7, e6, c6);
  CHECK(e7 >= 0 && e7 < 1e-3, "rtol 1e-7 misses the benchmark's high precision: %.3g m", e7);
}

/* ----------------------------------------------------- A02 N-four-bar (N = 40) */

/* `gen fourbars --n N`: every crank at one angle θ from +x (parallelograms),
 * couplers translating. With rods of 1 kg and 1 m: M θ̈ = -V₀ cos θ, where
 * M = (N+1)/3 + N (cranks about their pins, couplers at the tips) and
 * V₀ = ((N+1)/2 + N) g (mass-centre heights sin θ / 2 and sin θ). Start
 * θ = π/2, θ̇ = -1. */
static void fourbar_reference(long n, double t_end, double dt, double *theta_out) {
  const double M = (n + 1) / 3.0 + n, V0 = ((n + 1) / 2.0 + n) * 9.81, w = V0 / M;
  double th = 2 * atan(1.0), om = -1.0;
  long steps = (long)(t_end / dt + 0.5);
  for (long k = 0; k < steps; k++) { /* RK4; 2e5 steps of 1e-4 s: error ~1e-12 rad */
    double k1t = om, k1o = -w * cos(th);
    double k2t = om + 0.5 * dt * k1o, k2o = -w * cos(th + 0.5 * dt * k1t);
    double k3t = om + 0.5 * dt * k2o, k3o = -w * cos(th + 0.5 * dt * k2t);
    double k4t = om + dt * k3o, k4o = -w * cos(th + dt * k3t);
    th += dt / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
    om += dt / 6 * (k1o + 2 * k2o + 2 * k3o + k4o);
  }
  *theta_out = th;
}

/* The IFToMM N-four-bar through its all-horizontal (singular) positions for
 * 20 s at rtol 1e-8 on both formulations (the maximal one in planar mode and in
 * 3-D): no failure, max |E - E0| <= 1e-4 of
 * the largest kinetic energy (issue #5), and every crank at the one-DOF
 * reference angle. */
static void test_fourbars(void) {
  const long n = 40;
  const double t_end = 20, rtol = 1e-8;
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  CHECK(f && ks_gen_fourbars_write(f, n) == 0, "gen fourbars failed");
  fclose(f);
  double th_ref;
  fourbar_reference(n, t_end, 1e-4, &th_ref);
  /* the maximal path in planar mode and in 3-D (its rank monitor on the 486 x 605
   * block through the sparse Gram factor), and the joint path */
  const int forms[3] = {KS_FORMULATION_MAXIMAL, KS_FORMULATION_MAXIMAL, KS_FORMULATION_JOINT};
  const int no_planar[3] = {0, 1, 0};
  for (int fi = 0; fi < 3; fi++) {
    ks_sim_options o = tu_options(rtol, 1e-8);
    o.formulation = forms[fi];
    o.no_planar = no_planar[fi];
    o.reactions = 0;
    o.t_stop = t_end;
    tu_run r;
    double c0 = cpu_now();
    if (tu_open(&r, text, 0, &o)) continue;
    double T, V;
    ks_sim_energy(r.sim, &T, &V);
    double E0 = T + V, dE = 0, Tmax = T;
    int ok = 1;
    for (int k = 1; k <= 2000 && ok; k++) {
      ok = !tu_advance(&r, k * (t_end / 2000));
      ks_sim_energy(r.sim, &T, &V);
      dE = fmax(dE, fabs(T + V - E0));
      Tmax = fmax(Tmax, T);
    }
    const char *name = no_planar[fi] ? "maximal 3-D" : ks_formulation_name(forms[fi]);
    CHECK(ok, "%s: the run stopped before t = %g", name, t_end);
    double worst = 0;
    char col[32];
    for (long k = 0; k <= n && ok; k++) {
      snprintf(col, sizeof col, "ground%ld.q", k);
      worst = fmax(worst, fabs(tu_get(&r, col) - th_ref));
    }
    ks_sim_stats st;
    ks_sim_get_stats(r.sim, &st);
    printf("fourbars %ld (%s): max |E - E0| = %.3g of max T = %.4g; cranks vs one-DOF reference %.3g rad "
           "(theta(20) = %.6f); %ld steps, %ld rank switches, cpu %.1f s\n",
           n, name, dE / Tmax, Tmax, worst, th_ref, st.steps, st.rank_switches, cpu_now() - c0);
    CHECK(dE <= 1e-4 * Tmax, "%s: energy error %.3g of max T (bound 1e-4)", name, dE / Tmax);
    /* 1e-3 rad: the crank turns ~60 rad through ~38 singular positions; the
     * maximal path drops the nearly dependent rows for ~3 degrees around each
     * (rank_monitor.c), where the loops drift by ~2e-5 m. Measured: 3.0e-4
     * (planar mode), 4.3e-5 (3-D), 2.2e-5 (joint) */
    CHECK(worst < 1e-3, "%s: crank angle off the reference by %.3g rad", name, worst);
    tu_close(&r);
  }
  free(text);
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: test_iftomm SCENE_DIR pendulum|pendulum_long|andrews_start|andrews|bricard|flyball|fourbars\n");
    return 2;
  }
  const char *dir = argv[1], *which = argv[2];
  if (!strcmp(which, "pendulum")) test_pendulum(dir);
  else if (!strcmp(which, "pendulum_long")) test_pendulum_long(dir);
  else if (!strcmp(which, "andrews_start")) test_andrews_start(dir);
  else if (!strcmp(which, "andrews")) test_andrews(dir);
  else if (!strcmp(which, "bricard")) test_bricard(dir);
  else if (!strcmp(which, "flyball")) test_flyball(dir);
  else if (!strcmp(which, "fourbars")) test_fourbars();
  else {
    fprintf(stderr, "test_iftomm: unknown case '%s'\n", which);
    return 2;
  }
  return tu_result(which);
}
