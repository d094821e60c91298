/* Stress tests (issue #5, "Stress tests"): redundant constraints, ill-conditioning,
 * a long run, PUTD numerics on mechanism matrices, and failure modes.
 *
 *   test_stress CASE SCENE_DIR STRESS_SCENE_DIR [KANESIM WORKDIR]
 *
 * Each CASE is one ctest entry (tests/stress.cmake says which are slow). Every
 * bound says where it comes from; the measured value is printed beside it. */
#define _DEFAULT_SOURCE
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <float.h>
#include <stdint.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "linalg/block_columns.h"
#include "model/joint_rows.h"
#include "kanesim/exact.h"
#include "kanesim/putd.h"
#include "model/kinematics.h"
#include "sim/sim_internal.h"
#include "base/spatial.h"

static const char *g_scenes = ".", *g_stress = ".", *g_cli = NULL, *g_work = ".";
static const double G = 9.81;
static const double PI = 3.14159265358979323846;

/* ------------------------------------------------------------------ helpers */

/* Path of an app scene or of a stress scene into buf. */
static const char *scene_path(char *buf, size_t n, int stress, const char *name) {
  snprintf(buf, n, "%s/%s", stress ? g_stress : g_scenes, name);
  return buf;
}

/* A planar chain as JSON text (caller frees): n uniform rods along their body x,
 * revolute about z, rod k of mass mass[k] and length len[k] (inertia m L²/12
 * transverse, 1e-4 m L² axial), pinned end to end from the origin, gravity 9.81
 * in -y, joint k at q0[k] (relative), at rest. */
static char *chain_text(int n, const double *mass, const double *len, const double *q0) {
  char *buf = NULL;
  size_t sz = 0;
  FILE *f = open_memstream(&buf, &sz);
  if (!f) return NULL;
  fprintf(f, "{\"name\": \"stress chain\", \"gravity\": [0, -9.81, 0], \"bodies\": [\n");
  for (int k = 0; k < n; k++) {
    double m = mass[k], L = len[k];
    fprintf(f, "  {\"name\": \"rod%d\", \"mass\": %.17g, \"inertia\": [%.17g, %.17g, %.17g]}%s\n", k + 1, m,
            1e-4 * m * L * L, m * L * L / 12, m * L * L / 12, k + 1 < n ? "," : "");
  }
  fprintf(f, "], \"joints\": [\n");
  for (int k = 0; k < n; k++) {
    fprintf(f,
            "  {\"name\": \"pin%d\", \"type\": \"revolute\", \"parent\": \"%s%.0d\", \"child\": \"rod%d\",\n"
            "   \"parent_frame\": {\"position\": [%.17g, 0, 0]}, \"child_frame\": {\"position\": [%.17g, 0, 0]},\n"
            "   \"q0\": %.17g, \"u0\": 0}%s\n",
            k + 1, k ? "rod" : "ground", k, k + 1, k ? 0.5 * len[k - 1] : 0.0, -0.5 * len[k], q0[k],
            k + 1 < n ? "," : "");
  }
  fprintf(f, "], \"forces\": []}\n");
  fclose(f);
  return buf;
}

/* Largest |φ| and |B v| of all rows (dependent ones included) at the current state. */
static void violation_now(tu_run *r, double *pos, double *vel) {
  ks_maximal_violation(&r->sim->eng, ks_sim_q(r->sim), ks_sim_v(r->sim), pos, vel);
}

/* Largest |q| entry of the position coordinates (mass-centre positions and quaternions). */
static double qmax_now(const tu_run *r) {
  double q = 1.0;
  for (int i = 0; i < r->model->nq; i++) q = fmax(q, fabs(ks_sim_q(r->sim)[i]));
  return q;
}

/* Largest mass-centre speed at the current state. */
static double vmax_now(const tu_run *r) {
  double v = 0;
  for (int b = 0; b < r->model->nbody; b++) v = fmax(v, ks_vec3_norm(ks_sim_v(r->sim) + r->model->body_vadr[b]));
  return v;
}

/* A joint's load (F, M world; parent on child) from the current row. */
static void load_of(const tu_run *r, const char *joint, double F[3], double M[3]) {
  static const char *lc[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
  char name[256];
  for (int i = 0; i < 6; i++) {
    snprintf(name, sizeof name, "%s.%s", joint, lc[i]);
    (i < 3 ? F : M)[i % 3] = tu_get(r, name);
  }
}

/* `kanesim check`-level counts of a compiled model against the expected ones. */
static void check_counts(const char *label, const ks_model *m, int constraints, int redundant, int dof,
                         int blocks) {
  printf("%s: constraints %d, redundant %d, dof %d, loop blocks %d\n", label, m->nrow, m->nrow - m->nrow_active,
         m->ndof, m->nblock);
  CHECK(m->nrow == constraints, "%s: %d constraints, expected %d", label, m->nrow, constraints);
  CHECK(m->nrow - m->nrow_active == redundant, "%s: %d redundant rows, expected %d", label,
        m->nrow - m->nrow_active, redundant);
  CHECK(m->ndof == dof, "%s: dof %d, expected %d", label, m->ndof, dof);
  CHECK(m->nblock == blocks, "%s: %d loop blocks, expected %d", label, m->nblock, blocks);
}

/* Minimum-norm solution of the under-determined E x = e (ne x nx, row-major, full row
 * rank): x = Eᵀ (E Eᵀ)⁻¹ e. Returns 0 or -1. */
static int min_norm_solve(const double *E, const double *e, int ne, int nx, double *x) {
  double *EEt = calloc((size_t)ne * ne, sizeof(double)), *y = malloc(sizeof(double) * (size_t)ne);
  for (int i = 0; i < ne; i++) {
    y[i] = e[i];
    for (int j = 0; j < ne; j++)
      for (int k = 0; k < nx; k++) EEt[i * ne + j] += E[i * nx + k] * E[j * nx + k];
  }
  int rc = tu_gauss_solve(EEt, y, ne);
  for (int k = 0; k < nx; k++) {
    x[k] = 0;
    for (int i = 0; i < ne; i++) x[k] += E[i * nx + k] * y[i];
  }
  free(EEt);
  free(y);
  return rc;
}

/* Energy and constraint bookkeeping over a run sampled at fixed times. */
typedef struct {
  double E0, maxT, drift, maxpos, maxvel, vmax, qmax;
  double pos_ratio, vel_ratio; /* worst violation / its Newton-tolerance scale */
} run_book;

/* Start the bookkeeping at the current (initial) state. */
static void book_start(run_book *bk, tu_run *r) {
  memset(bk, 0, sizeof *bk);
  double T, V;
  ks_sim_energy(r->sim, &T, &V);
  bk->E0 = T + V;
  bk->maxT = T;
}

/* Sample energy and constraint violations at the current state. The position rows
 * are lengths: IDA's Newton test holds the correction to ~ rtol |q| + atol in the
 * weighted RMS norm, so |φ| is measured against tol_pos = rtol max|q| + atol; the
 * velocity rows against rtol max|v| + atol. */
static void book_sample(run_book *bk, tu_run *r, double rtol, double atol) {
  double T, V, p, v;
  ks_sim_energy(r->sim, &T, &V);
  bk->maxT = fmax(bk->maxT, T);
  bk->drift = fmax(bk->drift, fabs(T + V - bk->E0));
  violation_now(r, &p, &v);
  double vm = vmax_now(r), qm = qmax_now(r);
  bk->vmax = fmax(bk->vmax, vm);
  bk->qmax = fmax(bk->qmax, qm);
  bk->maxpos = fmax(bk->maxpos, p);
  bk->maxvel = fmax(bk->maxvel, v);
  bk->pos_ratio = fmax(bk->pos_ratio, p / (rtol * qm + atol));
  bk->vel_ratio = fmax(bk->vel_ratio, v / (rtol * vm + atol));
}

/* The common verdicts of a conservative run: energy drift within steps x rtol x the
 * energy scale (each accepted step changes the state by at most its local error,
 * ~rtol |y| in IDA's weighted norm, hence the energy by ~rtol x its scale; the
 * worst case adds them up), and violations at the Newton tolerance (sampled, and
 * IDA's own maximum over every step). VIOL_FACTOR: the WRMS norm of n unknowns
 * allows one component up to sqrt(n) x the tolerance; 10 x covers sqrt(ny) for
 * these small scenes (ny <= 100). */
#define VIOL_FACTOR 10.0
static void book_verdict(const char *label, const run_book *bk, tu_run *r, double rtol, double atol) {
  ks_sim_stats st;
  ks_sim_get_stats(r->sim, &st);
  double Escale = fmax(bk->maxT, 1e-300);
  double ebound = (double)st.steps * rtol * Escale;
  printf("%s: max |E - E0| = %.3g J = %.3g x max T (%.4g J) = %.3g x rtol x max T; bound steps x rtol x max T "
         "= %.3g J (%ld steps)\n",
         label, bk->drift, bk->drift / Escale, Escale, bk->drift / (rtol * Escale), ebound, st.steps);
  printf("%s: sampled violations %.3g m (%.3g x tol), %.3g m/s (%.3g x tol); IDA max over steps %.3g m, "
         "%.3g m/s\n",
         label, bk->maxpos, bk->pos_ratio, bk->maxvel, bk->vel_ratio, st.max_position_violation,
         st.max_velocity_violation);
  CHECK(bk->drift <= ebound, "%s: energy drift %.3g > %.3g", label, bk->drift, ebound);
  CHECK(bk->pos_ratio <= VIOL_FACTOR, "%s: position violation %.3g x (rtol |q| + atol)", label, bk->pos_ratio);
  CHECK(bk->vel_ratio <= VIOL_FACTOR, "%s: velocity violation %.3g x (rtol |v| + atol)", label, bk->vel_ratio);
  CHECK(st.max_position_violation <= VIOL_FACTOR * (rtol * bk->qmax + atol),
        "%s: IDA step violation %.3g m", label, st.max_position_violation);
  CHECK(st.max_velocity_violation <= VIOL_FACTOR * (rtol * fmax(bk->vmax, 1.0) + atol),
        "%s: IDA step velocity violation %.3g m/s", label, st.max_velocity_violation);
}

/* Total linear momentum Σ m v of all bodies at the current state. */
static void momentum(const tu_run *r, double P[3]) {
  P[0] = P[1] = P[2] = 0;
  for (int b = 0; b < r->model->nbody; b++)
    for (int i = 0; i < 3; i++) P[i] += r->model->body_mass[b] * ks_sim_v(r->sim)[r->model->body_vadr[b] + i];
}

/* ------------------------------------------------------------ redundant constraints */

static const double RTOL = 1e-8, ATOL = 1e-10;

/* Formulation of the redundant-constraint cases: maximal, or joint for their _joint
 * entries (the joint path takes loops with few closure rows, auto's choice for them). */
static int g_formulation = KS_FORMULATION_MAXIMAL;

/* Options of a redundant-constraint case. */
static ks_sim_options redundant_options(void) {
  ks_sim_options o = tu_options(RTOL, ATOL);
  o.formulation = g_formulation;
  return o;
}

/* The paper's rhombic linkage of 3-D revolute joints: 20 rows, 3 redundant, dof 1.
 * θ (pin1.q) against eq. (83); the total ground load (pin1 + pin4) against the
 * momentum balance written with θ: rods 1 and 3 swing about the ground pins, rod 2
 * translates with their tips, so the mass centres sum to Σ m r = (sin θ, -cos θ)
 * x (0.25 + 0.5 + 0.25) kg m + const and Σ F_ground = d²/dt² Σ m r - Σ m g; the
 * out-of-plane components (Fz, Mx, My) are indeterminate with no out-of-plane load,
 * so their min-norm value is 0, and Mz is 0 (the axis is free). */
static void case_rhombic(void) {
  char path[4096];
  ks_sim_options o = redundant_options();
  o.t_stop = 2.0;
  tu_run r;
  if (tu_open(&r, scene_path(path, sizeof path, 0, "rhombic_linkage.json"), 1, &o)) return;
  check_counts("rhombic", r.model, 20, 3, 1, 1);
  const double theta0 = 0.3490658503988659, omega = sqrt(6 * G / (5 * 0.5));
  run_book bk;
  book_start(&bk, &r);
  double eth = 0, eload = 0, eout = 0;
  for (int k = 0; k <= 200; k++) {
    if (k && tu_advance(&r, 0.01 * k)) break;
    book_sample(&bk, &r, RTOL, ATOL);
    double th, thd, thdd;
    ks_exact_pendulum(theta0, omega, 0.01 * k, &th, &thd, &thdd);
    double q = tu_get(&r, "pin1.q"), u = tu_get(&r, "pin1.u"), a = tu_get(&r, "pin1.a");
    eth = fmax(eth, fabs(q - th));
    double F1[3], M1[3], F4[3], M4[3];
    load_of(&r, "pin1", F1, M1);
    load_of(&r, "pin4", F4, M4);
    double Fx = cos(q) * a - sin(q) * u * u, Fy = cos(q) * u * u + sin(q) * a + 3 * G;
    eload = fmax(eload, fmax(fabs(F1[0] + F4[0] - Fx), fabs(F1[1] + F4[1] - Fy)));
    static const char *pins[4] = {"pin1", "pin2", "pin3", "pin4"};
    for (int j = 0; j < 4; j++) {
      double F[3], M[3];
      load_of(&r, pins[j], F, M);
      eout = fmax(eout, fmax(fabs(F[2]), fmax(fabs(M[0]), fmax(fabs(M[1]), fabs(M[2]) / 0.5))));
    }
  }
  book_verdict("rhombic", &bk, &r, RTOL, ATOL);
  printf("rhombic: |theta - eq. (83)| <= %.3g rad over 2 s; ground load vs momentum balance %.3g N (of weight "
         "%.4g N); out-of-plane loads %.3g\n", eth, eload, 3 * G, eout);
  /* θ: the global error of a BDF run is a small multiple of rtol per unit time
   * (here ~1e-8 x ω t, ω t ≈ 10): 1e-6 rad leaves two decades of margin and still
   * fails on any modelling error (the paper's Table 1 differs by 1e-4). */
  CHECK(eth < 1e-6, "rhombic: theta error %.3g", eth);
  /* loads: one direct (KLU) solve at each sampled state, round-off ~1e-13 relative;
   * 1e-9 x the weight allows cond ~1e4 of the acceleration system */
  CHECK(eload < 1e-9 * 3 * G, "rhombic: ground load %.3g off the momentum balance", eload);
  CHECK(eout < 1e-9 * 3 * G, "rhombic: out-of-plane loads %.3g, min-norm gives 0", eout);
  tu_close(&r);
}

/* 2-D cross product of (a x b)·z. */
static double cross2(const double a[2], const double b[2]) { return a[0] * b[1] - a[1] * b[0]; }

/* The planar four-bar of 3-D revolute joints (apps/scenes/four_bar.json): 20 rows,
 * 3 redundant, dof 1. The in-plane pin forces are statically determinate: planar
 * Newton-Euler of the three bars (9 equations, 8 unknown pin forces) with the bars'
 * accelerations written from the joint columns (crank θ1 = crank_pin.q, coupler
 * θ1 + coupler_pin.q, rocker rocker_pin.q; a point at r along a bar accelerates by
 * α k×r − ω² r), solved by least squares; out-of-plane loads min-norm 0. */
static void case_four_bar(void) {
  char path[4096];
  ks_sim_options o = redundant_options();
  o.t_stop = 2.0;
  tu_run r;
  if (tu_open(&r, scene_path(path, sizeof path, 0, "four_bar.json"), 1, &o)) return;
  check_counts("four_bar", r.model, 20, 3, 1, 1);
  const double m1 = 0.4, m2 = 1.0, m3 = 0.8, I1 = 0.005333333333333335, I2 = 0.08333333333333333,
               I3 = 0.04266666666666668;
  static const char *pins[4] = {"crank_pin", "coupler_pin", "rocker_pin", "loop_pin"};
  run_book bk;
  book_start(&bk, &r);
  double eload = 0, eres = 0, eout = 0, Fmax = 0, wmax = 0;
  for (int k = 0; k <= 200; k++) {
    if (k && tu_advance(&r, 0.01 * k)) break;
    book_sample(&bk, &r, RTOL, ATOL);
    double th[3] = {tu_get(&r, "crank_pin.q"), 0, tu_get(&r, "rocker_pin.q")};
    double w[3] = {tu_get(&r, "crank_pin.u"), 0, tu_get(&r, "rocker_pin.u")};
    double al[3] = {tu_get(&r, "crank_pin.a"), 0, tu_get(&r, "rocker_pin.a")};
    th[1] = th[0] + tu_get(&r, "coupler_pin.q");
    w[1] = w[0] + tu_get(&r, "coupler_pin.u");
    al[1] = al[0] + tu_get(&r, "coupler_pin.a");
    for (int i = 0; i < 3; i++) wmax = fmax(wmax, fabs(w[i]));
    double e[3][2], n[3][2];
    for (int i = 0; i < 3; i++) {
      e[i][0] = cos(th[i]), e[i][1] = sin(th[i]);
      n[i][0] = -e[i][1], n[i][1] = e[i][0];
    }
    /* points and mass-centre accelerations */
    double O[2] = {0, 0}, R0[2] = {1, 0}, c1[2], P[2], c2[2], Q[2], c3[2], a1[2], aP[2], a2[2], a3[2];
    for (int i = 0; i < 2; i++) {
      c1[i] = 0.2 * e[0][i];
      P[i] = 0.4 * e[0][i];
      c2[i] = P[i] + 0.5 * e[1][i];
      Q[i] = P[i] + e[1][i];
      c3[i] = R0[i] + 0.4 * e[2][i];
      a1[i] = 0.2 * (al[0] * n[0][i] - w[0] * w[0] * e[0][i]);
      aP[i] = 2 * a1[i];
      a2[i] = aP[i] + 0.5 * (al[1] * n[1][i] - w[1] * w[1] * e[1][i]);
      a3[i] = 0.4 * (al[2] * n[2][i] - w[2] * w[2] * e[2][i]);
    }
    /* unknowns x = [F_crank(2), F_coupler(2), F_rocker(2), F_loop(2)], parent on child */
    double E[9][8] = {{0}}, rhs[9];
    double g[2] = {0, -G};
    for (int i = 0; i < 2; i++) { /* forces */
      E[i][0 + i] = 1, E[i][2 + i] = -1;
      rhs[i] = m1 * (a1[i] - g[i]);
      E[3 + i][2 + i] = 1, E[3 + i][6 + i] = -1;
      rhs[3 + i] = m2 * (a2[i] - g[i]);
      E[6 + i][4 + i] = 1, E[6 + i][6 + i] = 1;
      rhs[6 + i] = m3 * (a3[i] - g[i]);
    }
    double d[2];
    /* moments about each mass centre: Σ (p − c) × F = I α */
    d[0] = O[0] - c1[0], d[1] = O[1] - c1[1];
    E[2][0] = -d[1], E[2][1] = d[0];
    d[0] = P[0] - c1[0], d[1] = P[1] - c1[1];
    E[2][2] = d[1], E[2][3] = -d[0];
    rhs[2] = I1 * al[0];
    d[0] = P[0] - c2[0], d[1] = P[1] - c2[1];
    E[5][2] = -d[1], E[5][3] = d[0];
    d[0] = Q[0] - c2[0], d[1] = Q[1] - c2[1];
    E[5][6] = d[1], E[5][7] = -d[0];
    rhs[5] = I2 * al[1];
    d[0] = R0[0] - c3[0], d[1] = R0[1] - c3[1];
    E[8][4] = -d[1], E[8][5] = d[0];
    d[0] = Q[0] - c3[0], d[1] = Q[1] - c3[1];
    E[8][6] = -d[1], E[8][7] = d[0];
    rhs[8] = I3 * al[2];
    (void)cross2;
    /* least squares: (EᵀE) x = Eᵀ rhs */
    double N[64] = {0}, x[8] = {0};
    for (int i = 0; i < 8; i++) {
      for (int j = 0; j < 8; j++)
        for (int k2 = 0; k2 < 9; k2++) N[i * 8 + j] += E[k2][i] * E[k2][j];
      for (int k2 = 0; k2 < 9; k2++) x[i] += E[k2][i] * rhs[k2];
    }
    if (tu_gauss_solve(N, x, 8)) {
      CHECK(0, "four_bar: planar Newton-Euler singular at t = %g", 0.01 * k);
      break;
    }
    for (int k2 = 0; k2 < 9; k2++) { /* consistency of the 9 equations (the kinematics are right) */
      double s = -rhs[k2];
      for (int j = 0; j < 8; j++) s += E[k2][j] * x[j];
      eres = fmax(eres, fabs(s));
    }
    for (int j = 0; j < 4; j++) {
      double F[3], M[3];
      load_of(&r, pins[j], F, M);
      Fmax = fmax(Fmax, hypot(F[0], F[1]));
      eload = fmax(eload, fmax(fabs(F[0] - x[2 * j]), fabs(F[1] - x[2 * j + 1])));
      eout = fmax(eout, fmax(fabs(F[2]), fmax(fabs(M[0]), fmax(fabs(M[1]), fabs(M[2])))));
    }
  }
  book_verdict("four_bar", &bk, &r, RTOL, ATOL);
  double W = (m1 + m2 + m3) * G;
  printf("four_bar: in-plane pin forces vs planar Newton-Euler %.3g N (largest pin force %.4g N, weight %.4g N; "
         "equation residual %.3g); out-of-plane loads %.3g\n", eload, Fmax, W, eres, eout);
  /* The 9 x 8 system is consistent only if the joint columns are one rigid motion of
   * the closed loop. The state is off the velocity constraints by δv (IDA's Newton
   * tolerance, bk.maxvel), which changes the centripetal terms the acceleration solve
   * sees by ~2 ω δv, hence forces by ~Σm 2 ω δv; the loads solve itself adds round-off
   * (1e-9 W, see rhombic). Bound: 10 x that. */
  double lbound = 10 * (2 * (m1 + m2 + m3) * wmax * bk.maxvel + 1e-9 * W);
  printf("four_bar: bound %.3g N (max rate %.3g rad/s, velocity violation %.3g m/s)\n", lbound, wmax, bk.maxvel);
  CHECK(eres < lbound, "four_bar: planar equations inconsistent by %.3g", eres);
  CHECK(eload < lbound, "four_bar: in-plane loads differ by %.3g N", eload);
  CHECK(eout < 1e-9 * W, "four_bar: out-of-plane loads %.3g, min-norm gives 0", eout);
  tu_close(&r);
}

/* Bricard's mechanism (apps/scenes/iftomm_bricard.json): 30 rows, 1 redundant, dof 1
 * (Grübler says 0). The determinate resultant of the ground loads (pin1 + pin6)
 * against the momentum balance over [0, T]: ∫ Σ F dt = ΔP − M g T, the integral by
 * Simpson's rule on the 0.01 s samples, P = Σ m v from the state. */
static void case_bricard(void) {
  char path[4096];
  ks_sim_options o = redundant_options();
  const double T = 2.0, h = 0.01;
  o.t_stop = T;
  tu_run r;
  if (tu_open(&r, scene_path(path, sizeof path, 0, "iftomm_bricard.json"), 1, &o)) return;
  check_counts("bricard", r.model, 30, 1, 1, 1);
  run_book bk;
  book_start(&bk, &r);
  double P0[3], P1[3], I[3] = {0, 0, 0}, Fmax = 0;
  momentum(&r, P0);
  int nk = (int)lround(T / h);
  for (int k = 0; k <= nk; k++) {
    if (k && tu_advance(&r, h * k)) break;
    book_sample(&bk, &r, RTOL, ATOL);
    double F1[3], M1[3], F6[3], M6[3];
    load_of(&r, "pin1", F1, M1);
    load_of(&r, "pin6", F6, M6);
    double wgt = (k == 0 || k == nk) ? 1 : (k % 2 ? 4 : 2);
    for (int i = 0; i < 3; i++) I[i] += wgt * h / 3 * (F1[i] + F6[i]);
    Fmax = fmax(Fmax, ks_vec3_norm(F1) + ks_vec3_norm(F6));
  }
  momentum(&r, P1);
  double M = 5.0, err = 0;
  for (int i = 0; i < 3; i++) err = fmax(err, fabs(I[i] - (P1[i] - P0[i] - M * r.model->gravity[i] * T)));
  book_verdict("bricard", &bk, &r, RTOL, ATOL);
  printf("bricard: |∫ ground loads dt - (ΔP - M g T)| = %.3g N s over %.1f s (M g T = %.4g N s, largest "
         "ground load %.4g N)\n", err, T, M * G * T, Fmax);
  /* Simpson's error T h⁴ max|F''''| / 180: the loads change on the scale of the
   * swing, ω ~ 3/s, so |F''''| ~ 100 x 50 N and the error ~ 3e-8 N s; the state's
   * integration error adds ~ rtol x P. 1e-7 x M g T (1e-5 N s) keeps a decade. */
  CHECK(err < 1e-7 * M * G * T, "bricard: ground impulse off the momentum balance by %.3g N s", err);
  tu_close(&r);
}

/* A door on two collinear hinges (tests/scenes/stress/door.json): 10 rows, 5 redundant,
 * dof 1. It spins at ω = 2 rad/s about the vertical hinge axis (gravity along the axis,
 * so ω stays constant): q = ω t; the total vertical load = weight; each hinge's axial
 * load is indeterminate and min-norm splits it equally (weight / 2); the total
 * horizontal force = m a (centripetal, −m ω² c); and the whole split is the
 * minimum-norm solution (norm |F|² + |M / L|², L the model's length scale) of the
 * door's Newton-Euler equations: Σ F = m (a − g), Σ (p_i × F_i + M_i) about the axis
 * origin = c × Σ F (the door's angular momentum about its mass centre, I_yy ω along
 * the principal axis y, is constant), no moment along the hinge axis. */
static void case_door(void) {
  char path[4096];
  ks_sim_options o = redundant_options();
  const double T = 5.0, omega = 2.0, m = 20.0, cw = 0.4, yh[2] = {0.5, -0.5};
  o.t_stop = T;
  tu_run r;
  if (tu_open(&r, scene_path(path, sizeof path, 1, "door.json"), 1, &o)) return;
  check_counts("door", r.model, 10, 5, 1, 1);
  const double L = r.model->length_scale;
  run_book bk;
  book_start(&bk, &r);
  double eq = 0, eaxial = 0, esplit = 0, etot = 0, emn = 0;
  for (int k = 0; k <= 100; k++) {
    double t = 0.05 * k;
    if (k && tu_advance(&r, t)) break;
    book_sample(&bk, &r, RTOL, ATOL);
    eq = fmax(eq, fmax(fabs(tu_get(&r, "upper.q") - omega * t), fabs(tu_get(&r, "lower.q") - omega * t)));
    double q = tu_get(&r, "upper.q"), u = tu_get(&r, "upper.u");
    double c[3] = {cw * cos(q), 0, -cw * sin(q)}; /* rotation about world y by q */
    double Ftot[3] = {-m * u * u * c[0], m * G, -m * u * u * c[2]}, Mtot[3]; /* at the run's own rate */
    ks_vec3_cross(Mtot, c, Ftot);
    double F[2][3], Mm[2][3];
    load_of(&r, "upper", F[0], Mm[0]);
    load_of(&r, "lower", F[1], Mm[1]);
    eaxial = fmax(eaxial, fabs(F[0][1] + F[1][1] - m * G));
    esplit = fmax(esplit, fmax(fabs(F[0][1] - m * G / 2), fabs(F[1][1] - m * G / 2)));
    for (int i = 0; i < 3; i++) etot = fmax(etot, fabs(F[0][i] + F[1][i] - Ftot[i]));
    /* min-norm: x = [F1, M1/L (x,z), F2, M2/L (x,z)] (10), equations: ΣF (3), moment x, z (2) */
    double E[5][10] = {{0}}, e5[5] = {Ftot[0], Ftot[1], Ftot[2], Mtot[0], Mtot[2]}, x[10];
    for (int h = 0; h < 2; h++) {
      int o5 = 5 * h;
      for (int i = 0; i < 3; i++) E[i][o5 + i] = 1;
      /* (0, y, 0) × F = (y Fz, 0, −y Fx) */
      E[3][o5 + 2] = yh[h];
      E[4][o5 + 0] = -yh[h];
      E[3][o5 + 3] = L;
      E[4][o5 + 4] = L;
    }
    if (min_norm_solve(&E[0][0], e5, 5, 10, x)) {
      CHECK(0, "door: min-norm system singular");
      break;
    }
    for (int h = 0; h < 2; h++) {
      for (int i = 0; i < 3; i++) emn = fmax(emn, fabs(F[h][i] - x[5 * h + i]));
      emn = fmax(emn, fabs(Mm[h][0] / L - x[5 * h + 3]));
      emn = fmax(emn, fabs(Mm[h][2] / L - x[5 * h + 4]));
      emn = fmax(emn, fabs(Mm[h][1] / L)); /* the free axis carries no moment */
    }
  }
  book_verdict("door", &bk, &r, RTOL, ATOL);
  printf("door: |q - omega t| <= %.3g rad over %.0f s; total vertical load - weight %.3g N; each hinge - "
         "weight/2 %.3g N; total force - m a %.3g N; split vs min-norm %.3g N (length scale %.4g m)\n",
         eq, T, eaxial, esplit, etot, emn, L);
  /* q: each step adds at most its local error, ~rtol |q| (|q| <= ω T = 10 rad), so
   * steps x rtol x ω T bounds the worst-case accumulation. (Measured: the rate creeps
   * up steadily, +2.9e-7 relative over 5 s at rtol 1e-8, ~100 rtol per 10 rad; the
   * rhombic linkage drifts ten times less, see the report.) Loads: one direct solve,
   * round-off (see rhombic), at the run's own rate u. */
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  CHECK(eq < (double)st.steps * RTOL * omega * T, "door: rotation off omega t by %.3g", eq);
  CHECK(eaxial < 1e-9 * m * G, "door: total vertical load off the weight by %.3g N", eaxial);
  CHECK(esplit < 1e-9 * m * G, "door: axial split off weight/2 by %.3g N", esplit);
  CHECK(etot < 1e-9 * m * G, "door: total hinge force off m (a - g) by %.3g N", etot);
  CHECK(emn < 1e-9 * m * G, "door: hinge loads are not the min-norm split (%.3g N)", emn);
  tu_close(&r);
}

/* ------------------------------------------------------------ ill-conditioning */

/* Angle from hanging of a rod whose pin1.q is measured from +x (gravity −y). */
static double from_hanging(double q) { return q + PI / 2; }

/* A run of a chain or scene text at (rtol, atol) in one formulation, sampled every h up
 * to T; per sample calls fn(ctx, run, t). Returns 0 when it reached T. */
typedef void (*sample_fn)(void *ctx, tu_run *r, double t);
static int run_sampled(const char *label, const char *text, int is_path, int formulation, double rtol,
                       double atol, double T, double h, sample_fn fn, void *ctx, run_book *bk,
                       ks_sim_stats *st) {
  ks_sim_options o = tu_options(rtol, atol);
  o.formulation = formulation;
  o.reactions = 0;
  o.t_stop = T;
  tu_run r;
  if (tu_open(&r, text, is_path, &o)) return -1;
  if (bk) book_start(bk, &r);
  int nk = (int)lround(T / h), rc = 0;
  for (int k = 0; k <= nk; k++) {
    double t = k == nk ? T : h * k;
    if (k && tu_advance(&r, t)) {
      CHECK(0, "%s: run stopped at t = %g", label, ks_sim_time(r.sim));
      rc = -1;
      break;
    }
    if (bk) {
      if (formulation == KS_FORMULATION_MAXIMAL) {
        book_sample(bk, &r, rtol, atol);
      } else { /* a tree in joint coordinates has no constraint rows: energy only */
        double Tk, V;
        ks_sim_energy(r.sim, &Tk, &V);
        bk->maxT = fmax(bk->maxT, Tk);
        bk->drift = fmax(bk->drift, fabs(Tk + V - bk->E0));
      }
    }
    if (fn) fn(ctx, &r, t);
  }
  if (st) ks_sim_get_stats(r.sim, st);
  if (bk && !rc) {
    if (formulation == KS_FORMULATION_MAXIMAL) {
      book_verdict(label, bk, &r, rtol, atol);
    } else {
      double eb = (double)st->steps * rtol * bk->maxT;
      printf("%s: max |E - E0| = %.3g J = %.3g x rtol x max T (%.4g J); bound steps x rtol x max T = %.3g J "
             "(%ld steps)\n", label, bk->drift, bk->drift / (rtol * bk->maxT), bk->maxT, eb, st->steps);
      CHECK(bk->drift <= eb, "%s: energy drift %.3g > %.3g", label, bk->drift, eb);
    }
  }
  tu_close(&r);
  return rc;
}

/* Largest |θ1 − exact pendulum| of a sampled run. */
typedef struct {
  double theta0, omega, err;
  const char *col;
} pend_ctx;
static void pend_sample(void *c, tu_run *r, double t) {
  pend_ctx *p = c;
  double th, thd, thdd;
  ks_exact_pendulum(p->theta0, p->omega, t, &th, &thd, &thdd);
  p->err = fmax(p->err, fabs(from_hanging(tu_get(r, p->col)) - th));
}

/* Four rods of masses mass[0..3] (1 m each), both formulations: energy, violations,
 * and the two formulations' joint angles against each other. */
static void alternating(const double *mass, const char *name) {
  const double L4[4] = {1, 1, 1, 1}, qa[4] = {-PI / 2 + 1.0, 0.5, -0.3, 0.2};
  static const int forms[2] = {KS_FORMULATION_MAXIMAL, KS_FORMULATION_JOINT};
  static const char *fname[2] = {"maximal", "joint"};
  char *alt = chain_text(4, mass, L4, qa);
  double *traj[2] = {calloc(201 * 4, sizeof(double)), calloc(201 * 4, sizeof(double))};
  for (int f = 0; f < 2; f++) {
    char label[64];
    snprintf(label, sizeof label, "%s %s", name, fname[f]);
    run_book bk;
    ks_sim_stats st;
    ks_sim_options o = tu_options(RTOL, ATOL);
    o.formulation = forms[f];
    o.reactions = 0;
    o.t_stop = 2.0;
    tu_run r;
    if (tu_open(&r, alt, 0, &o)) continue;
    book_start(&bk, &r);
    for (int k = 0; k <= 200; k++) {
      if (k && tu_advance(&r, 0.01 * k)) break;
      if (forms[f] == KS_FORMULATION_MAXIMAL) book_sample(&bk, &r, RTOL, ATOL);
      double Tk, V;
      ks_sim_energy(r.sim, &Tk, &V);
      bk.maxT = fmax(bk.maxT, Tk);
      bk.drift = fmax(bk.drift, fabs(Tk + V - bk.E0));
      for (int j = 0; j < 4; j++) {
        char col[16];
        snprintf(col, sizeof col, "pin%d.q", j + 1);
        traj[f][4 * k + j] = tu_get(&r, col);
      }
    }
    ks_sim_get_stats(r.sim, &st);
    if (forms[f] == KS_FORMULATION_MAXIMAL) {
      book_verdict(label, &bk, &r, RTOL, ATOL);
    } else {
      double eb = (double)st.steps * RTOL * bk.maxT;
      printf("%s: max |E - E0| = %.3g J = %.3g x rtol x max T; bound %.3g J (%ld steps)\n", label, bk.drift,
             bk.drift / (RTOL * bk.maxT), eb, st.steps);
      CHECK(bk.drift <= eb, "%s: energy drift %.3g > %.3g", label, bk.drift, eb);
    }
    tu_close(&r);
  }
  double d = 0;
  for (int i = 0; i < 201 * 4; i++) d = fmax(d, fabs(traj[0][i] - traj[1][i]));
  printf("%s: maximal and joint joint angles agree to %.3g rad over 2 s (bound 1e-5)\n", name, d);
  CHECK(d < 1e-5, "%s: formulations differ by %.3g rad", name, d);
  free(traj[0]);
  free(traj[1]);
  free(alt);
}

/* Mass ratios of 1e6 in one chain, both formulations:
 *  heavy-light: a 1e6 kg rod with a 1 kg rod at its tip swings as the compound
 *    pendulum ω² = 3 g / (2 L) of the heavy rod alone, to O(m2/m1): the tip rod's
 *    pull (≤ m2 (g + ω² L) at L) against m1 g L/2 perturbs the torque by ≤ 4 m2/m1
 *    relative, so θ by ≤ 4e-6 x θ0 ω t (ω t ≈ 11 over 3 s): bound 1e-4 rad;
 *  alternating 1 kg / 1e-6 kg rods (four): energy within steps x rtol, violations at
 *    the Newton tolerance, and the two formulations agree (each run's global error is
 *    a few hundred rtol over 2 s at most on these chains: 1e-5 rad leaves margin). */
static void case_mass_ratio(void) {
  const double L1[2] = {1, 1}, mh[2] = {1e6, 1}, qh[2] = {-PI / 2 + 1.0, 0};
  char *heavy = chain_text(2, mh, L1, qh);
  static const int forms[2] = {KS_FORMULATION_MAXIMAL, KS_FORMULATION_JOINT};
  static const char *fname[2] = {"maximal", "joint"};
  for (int f = 0; f < 2; f++) {
    char label[64];
    snprintf(label, sizeof label, "heavy-light %s", fname[f]);
    pend_ctx p = {1.0, sqrt(3 * G / 2), 0, "pin1.q"};
    run_book bk;
    ks_sim_stats st;
    run_sampled(label, heavy, 0, forms[f], RTOL, ATOL, 3.0, 0.01, pend_sample, &p, &bk, &st);
    printf("%s: |theta1 - compound pendulum of the 1e6 kg rod| <= %.3g rad over 3 s (bound 1e-4)\n", label, p.err);
    CHECK(p.err < 1e-4, "%s: heavy rod off its pendulum by %.3g", label, p.err);
  }
  free(heavy);
  static const double ma[2][4] = {{1, 1e-6, 1, 1e-6}, {1e-6, 1, 1e-6, 1}};
  for (int pat = 0; pat < 2; pat++) alternating(ma[pat], pat ? "alternating 1e-6/1" : "alternating 1/1e-6");
}

/* Slide coordinate bookkeeping of the stiff-spring scene. */
typedef struct {
  pend_ctx p;
  double slide_max;
} spring_ctx;
static void spring_sample(void *c, tu_run *r, double t) {
  spring_ctx *sc = c;
  pend_sample(&sc->p, r, t);
  sc->slide_max = fmax(sc->slide_max, fabs(tu_get(r, "slide.q")));
}

/* A stiff spring (period 1e-4 s) in a slow pendulum (tests/scenes/stress/stiff_spring.json),
 * started at the spring's static stretch. The stiff limit is a compound pendulum,
 * ω² = g (m1 L/2 + mb L) / (m1 L²/3 + mb L² + Ib), released 1 rad from hanging;
 * the spring's compliance changes the bob's arm by δ ≤ 5e-9 m, a relative 5e-9 on ω,
 * far below the bound. The spring follows the slow load quasi-statically: its largest
 * stretch is at the bottom, mb (g + ω_max² L) / k with ω_max² = 2 ω² (1 − cos θ0)
 * (energy), 5.05e-9 m.
 *   θ within 1e-6 rad of the stiff limit over 3 s (about 1.6 periods; BDF global error
 *   is a few rtol x ω t, measured 1e-7 on the plain pendulums below);
 *   max |slide.q| within 1 % of the quasi-static maximum (sampled every 0.01 s, the
 *   samples miss the bottom by ≤ ω_max x 0.005 s = 0.016 rad: a 2.5e-4 relative change;
 *   a free 1e4 Hz oscillation left in the spring would show as excess stretch);
 *   energy within steps x rtol, and the 1e4 Hz mode not resolved: steps <= T / (10 x
 *   period) = 3000.
 * The joint path (the default for this tree) is registered; the maximal path fails
 * these (stiff-spring forces from differences of absolute coordinates held only to
 * rtol |q|: see illcond_stiff_spring_maximal, disabled). */
static void stiff_spring_run(int formulation) {
  char path[4096];
  const double m1 = 1, mb = 1, L = 1, Ib = 1e-3, k = 3.9478417604357434e9, period = 1e-4, T = 3.0;
  const double omega = sqrt(G * (m1 * L / 2 + mb * L) / (m1 * L * L / 3 + mb * L * L + Ib));
  const double stretch = mb * G * cos(1.0) / k;
  const double slide_peak = mb * (G + 2 * omega * omega * (1 - cos(1.0)) * L) / k;
  const char *label = formulation == KS_FORMULATION_JOINT ? "stiff spring joint" : "stiff spring maximal";
  spring_ctx sc = {{1.0, omega, 0, "pin.q"}, 0};
  run_book bk;
  ks_sim_stats st;
  run_sampled(label, scene_path(path, sizeof path, 1, "stiff_spring.json"), 1, formulation, RTOL, ATOL, T, 0.01,
              spring_sample, &sc, &bk, &st);
  long step_bound = (long)(T / (10 * period));
  printf("%s: |theta - stiff-limit pendulum| <= %.3g rad over %.0f s; max |slide.q| %.4g m (quasi-static peak "
         "%.4g m, static stretch at release %.3g m); %ld steps (bound %ld: the 1e-4 s mode unresolved), %.3g s wall\n",
         label, sc.p.err, T, sc.slide_max, slide_peak, stretch, st.steps, step_bound, st.wall_s);
  CHECK(sc.p.err < 1e-6, "%s: theta off the stiff limit by %.3g", label, sc.p.err);
  CHECK(fabs(sc.slide_max / slide_peak - 1) < 1e-2, "%s: slide peak %.4g, quasi-static %.4g", label,
        sc.slide_max, slide_peak);
  CHECK(st.steps <= step_bound, "%s: %ld steps: the integrator resolves the stiff spring's period", label,
        st.steps);
}
static void case_stiff_spring(void) { stiff_spring_run(KS_FORMULATION_JOINT); }
static void case_stiff_spring_maximal(void) { stiff_spring_run(KS_FORMULATION_MAXIMAL); }

/* Very short (1e-3 m) and very long (1e3 m) links.
 *  single rod: a uniform rod of length L pinned at one end is the pendulum
 *    ω² = 3 g / (2 L); released 1 rad from hanging, θ against the exact solution over two
 *    periods (0.13 s at 1 mm, 127 s at 1 km), both formulations; 1e-6 rad as for the
 *    stiff-limit pendulum (same number of periods);
 *    atol: the maximal coordinates are lengths ~ L, so their atol is scaled with L; the
 *    joint path's are angles and rates (O(1), O(ω)), atol as given;
 *  double pendulum: two rods of length s (1 kg each) started at (1.0, 0.5) rad; the
 *    motion is scale invariant, θ_s(t √s) = θ_1(t), so both angles of the s = 1e-3 and
 *    s = 1e3 runs at t √s against the s = 1 run at t, t ∈ [0, 3], maximal path, rtol
 *    1e-10, atol 1e-12 s: this motion amplifies errors (the unit run at rtol 1e-8 is off
 *    a rtol 1e-11 reference by 1.4e-4 rad, at rtol 1e-10 by 8e-7 rad), so two runs
 *    at rtol 1e-10 differ by <= 2e-6 when both are right: bound 1e-5 rad. */
static void case_scale(void) {
  static const double Ls[3] = {1e-3, 1.0, 1e3};
  static const int forms[2] = {KS_FORMULATION_MAXIMAL, KS_FORMULATION_JOINT};
  static const char *fname[2] = {"maximal", "joint"};
  for (int i = 0; i < 3; i += 2) {
    for (int f = 0; f < 2; f++) {
      double m = 1, q0 = -PI / 2 + 1.0, omega = sqrt(3 * G / (2 * Ls[i]));
      double T = 2 * ks_exact_pendulum_period(1.0, omega);
      char *text = chain_text(1, &m, &Ls[i], &q0), label[64];
      snprintf(label, sizeof label, "rod L = %g m %s", Ls[i], fname[f]);
      pend_ctx p = {1.0, omega, 0, "pin1.q"};
      run_book bk;
      ks_sim_stats st;
      double atol = forms[f] == KS_FORMULATION_MAXIMAL ? ATOL * Ls[i] : ATOL;
      run_sampled(label, text, 0, forms[f], RTOL, atol, T, T / 200, pend_sample, &p, &bk, &st);
      printf("%s: |theta - exact| <= %.3g rad over two periods (%.4g s)\n", label, p.err, T);
      CHECK(p.err < 1e-6, "%s: theta off the exact pendulum by %.3g", label, p.err);
      free(text);
    }
  }
  /* double pendulum, scale invariance */
  double *ang[3];
  for (int i = 0; i < 3; i++) {
    double m[2] = {1, 1}, L[2] = {Ls[i], Ls[i]}, q0[2] = {1.0, 0.5};
    char *text = chain_text(2, m, L, q0);
    ang[i] = calloc(2 * 301, sizeof(double));
    ks_sim_options o = tu_options(1e-10, 1e-12 * Ls[i]);
    o.reactions = 0;
    double ts = sqrt(Ls[i]);
    o.t_stop = 3.0 * ts;
    tu_run r;
    if (!tu_open(&r, text, 0, &o)) {
      for (int k = 0; k <= 300; k++) {
        if (k && tu_advance(&r, 0.01 * k * ts)) break;
        ang[i][2 * k] = tu_get(&r, "pin1.q");
        ang[i][2 * k + 1] = tu_get(&r, "pin2.q");
      }
      tu_close(&r);
    }
    free(text);
  }
  for (int i = 0; i < 3; i += 2) {
    double d = 0;
    for (int k = 0; k < 2 * 301; k++) d = fmax(d, fabs(ang[i][k] - ang[1][k]));
    printf("double pendulum s = %g m: angles at t sqrt(s) vs s = 1 m at t: %.3g rad over 3 s (bound 1e-5)\n",
           Ls[i], d);
    CHECK(d < 1e-5, "double pendulum s = %g: not scale invariant (%.3g rad)", Ls[i], d);
  }
  for (int i = 0; i < 3; i++) free(ang[i]);
}

/* ------------------------------------------------------------------ long runs */

/* 1000 s of the conservative double pendulum (apps/scenes/double_pendulum.json) at rtol
 * 1e-8 on the maximal path, sampled every 0.1 s: the energy drift printed at 1, 10, 100
 * and 1000 s (its growth tells secular from random accumulation) and bounded by steps x
 * rtol x max T (each step changes the energy by at most ~ its local error; linear
 * accumulation is the worst case); the position and velocity violations at every sample
 * within VIOL_FACTOR x the Newton tolerance (book_sample), and IDA's maximum over every
 * step likewise. The joint path runs the same 1000 s for its energy drift. */
static void long_run(int formulation) {
  char path[4096];
  const double T = 1000.0, h = 0.1;
  const char *label = formulation == KS_FORMULATION_JOINT ? "double pendulum 1000 s joint"
                                                          : "double pendulum 1000 s maximal";
  ks_sim_options o = tu_options(RTOL, ATOL);
  o.formulation = formulation;
  o.reactions = 0;
  o.t_stop = T;
  tu_run r;
  if (tu_open(&r, scene_path(path, sizeof path, 0, "double_pendulum.json"), 1, &o)) return;
  run_book bk;
  book_start(&bk, &r);
  int nk = (int)lround(T / h), next = 10;
  for (int k = 1; k <= nk; k++) {
    if (tu_advance(&r, h * k)) break;
    if (formulation == KS_FORMULATION_MAXIMAL) {
      book_sample(&bk, &r, RTOL, ATOL);
    } else {
      double Tk, V;
      ks_sim_energy(r.sim, &Tk, &V);
      bk.maxT = fmax(bk.maxT, Tk);
      bk.drift = fmax(bk.drift, fabs(Tk + V - bk.E0));
    }
    if (k == next) {
      double Tk, V;
      ks_sim_energy(r.sim, &Tk, &V);
      ks_sim_stats st;
      ks_sim_get_stats(r.sim, &st);
      printf("%s: t = %6.0f s: E - E0 = %+.3e J, max |E - E0| so far %.3e J (%.3g x rtol x max T), %ld steps, "
             "violations so far %.3g m, %.3g m/s\n", label, h * k, Tk + V - bk.E0, bk.drift,
             bk.drift / (RTOL * bk.maxT), st.steps, bk.maxpos, bk.maxvel);
      next *= 10;
    }
  }
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  if (formulation == KS_FORMULATION_MAXIMAL) {
    book_verdict(label, &bk, &r, RTOL, ATOL);
  } else {
    double eb = (double)st.steps * RTOL * bk.maxT;
    printf("%s: max |E - E0| = %.3g J = %.3g x rtol x max T; bound %.3g J (%ld steps)\n", label, bk.drift,
           bk.drift / (RTOL * bk.maxT), eb, st.steps);
    CHECK(bk.drift <= eb, "%s: energy drift %.3g > %.3g", label, bk.drift, eb);
  }
  CHECK(fabs(ks_sim_time(r.sim) - T) < 1e-9, "%s: stopped at %g", label, ks_sim_time(r.sim));
  printf("%s: %.3g s wall\n", label, st.wall_s);
  tu_close(&r);
}
static void case_long_maximal(void) { long_run(KS_FORMULATION_MAXIMAL); }
static void case_long_joint(void) { long_run(KS_FORMULATION_JOINT); }

/* ------------------------------------------------------------------ PUTD numerics */

/* The rank tolerance of the loop-block decisions (lib/src/assembly.c, KS_RANK_TOL). */
static const double BLOCK_RANK_TOL = 1e-8;

/* A compiled app or stress scene (scene and model; caller frees both). */
static ks_model *compile_scene(const char *path, ks_scene **sc) {
  ks_error err = {0};
  ks_model *m = NULL;
  if (ks_scene_load_file(path, sc, &err) || ks_model_compile(*sc, &m, &err)) {
    CHECK(0, "%s: %s", path, err.text);
    return NULL;
  }
  return m;
}

/* Loop block k's constraint matrix at the initial state, as the rank decision builds it
 * (assembly.c): A = Bᵀ (n x nr, column i = row i, moment columns divided by the length
 * scale). Caller frees. */
static double *block_matrix(const ks_model *m, int k, int *n_out, int *nr_out) {
  double *xpos = malloc(sizeof(double) * 3 * ((size_t)m->nbody + 1));
  double *xmat = malloc(sizeof(double) * 9 * ((size_t)m->nbody + 1));
  int *col = malloc(sizeof(int) * ((size_t)m->nbody + 1));
  ks_body_poses(m, m->q0, xpos, xmat);
  for (int b = 0; b < m->nbody; b++) col[b] = -1;
  int r0 = m->block_rowadr[k], nr = m->block_rowadr[k + 1] - r0;
  int n = ks_block_columns(m, m->block_rows + r0, nr, col);
  double *A = calloc((size_t)n * nr + 1, sizeof(double));
  for (int i = 0; i < nr; i++) {
    int r = m->block_rows[r0 + i], j = m->row_joint[r];
    double phi, J[12];
    ks_row_eval(m, r, xpos, xmat, &phi, J, J + 6);
    for (int t = 0; t < 2; t++) {
      int b = t ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      int nb = m->body_particle[b] ? 3 : 6;
      for (int c = 0; c < nb; c++) A[(size_t)i * n + col[b] + c] += J[6 * t + c] / (c >= 3 ? m->length_scale : 1.0);
    }
  }
  free(xpos);
  free(xmat);
  free(col);
  *n_out = n;
  *nr_out = nr;
  return A;
}

/* A factorisation with its own workspace. */
typedef struct {
  ks_putd f;
  double *work;
  int *iwork;
} putd_run;
static int putd_do(putd_run *p, const double *A, int n, int m, ks_putd_variant v, ks_putd_pivot piv, double tol) {
  p->work = malloc(sizeof(double) * (ks_putd_workspace(n, m) + 1));
  p->iwork = malloc(sizeof(int) * (ks_putd_iworkspace(n, m) + 1));
  ks_putd_options o = {v, piv, tol};
  return ks_putd_factor(&p->f, n, m, A, n, &o, p->work, p->iwork);
}
static void putd_done(putd_run *p) {
  free(p->work);
  free(p->iwork);
}

/* Errors of the complement C (n x k) of A (n x m): ‖CᵀC − I‖_max, and per column j of A
 * the relative ‖a_jᵀ C‖ / ‖a_j‖ into bc[j]. Returns the complement (caller frees). */
static double *complement_check(const ks_putd *f, const double *A, int n, int m, double *orth, double *bc) {
  int k = n - f->rank;
  double *C = calloc((size_t)n * (k > 0 ? k : 1), sizeof(double));
  ks_putd_complement(f, C, n);
  *orth = 0;
  for (int a = 0; a < k; a++)
    for (int b = 0; b < k; b++) {
      double d = 0;
      for (int i = 0; i < n; i++) d += C[(size_t)a * n + i] * C[(size_t)b * n + i];
      *orth = fmax(*orth, fabs(d - (a == b)));
    }
  for (int j = 0; j < m; j++) {
    double nrm = 0, worst = 0;
    for (int i = 0; i < n; i++) nrm += A[(size_t)j * n + i] * A[(size_t)j * n + i];
    nrm = sqrt(nrm);
    for (int a = 0; a < k; a++) {
      double d = 0;
      for (int i = 0; i < n; i++) d += A[(size_t)j * n + i] * C[(size_t)a * n + i];
      worst = fmax(worst, fabs(d));
    }
    bc[j] = nrm > 0 ? worst / nrm : 0;
  }
  return C;
}

/* The loop-block scenes the PUTD cases use (app scenes, and the door). */
static const struct {
  int stress;
  const char *file;
} g_block_scenes[] = {{0, "rhombic_linkage.json"}, {0, "four_bar.json"},   {0, "iftomm_bricard.json"},
                      {0, "slider_crank.json"},    {0, "iftomm_andrews.json"}, {1, "door.json"}};
#define NBLOCK_SCENES (int)(sizeof g_block_scenes / sizeof g_block_scenes[0])

/* splitmix64 Gaussian noise for perturbations (deterministic). */
static uint64_t g_rng = 0x2545f4914f6cdd1dull;
static double rng_unif(void) {
  uint64_t z = (g_rng += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return ((double)(z >> 11) + 0.5) * 0x1.0p-53;
}
static double rng_gauss(void) { return sqrt(-2 * log(rng_unif())) * cos(2 * PI * rng_unif()); }

/* Near-dependent constraint rows. In each scene's loop block, the first row the rank
 * decision drops (exactly dependent) is replaced by its component in the span of the
 * kept rows plus ε ‖row‖ times a unit vector orthogonal to that span (from the
 * complement): a row dependent up to exactly ε. For ε from 1e-2 to 1e-16:
 *  rank decision at the block tolerance 1e-8 (ORDERED and NORM pivoting, both sign
 *    variants): independent (rank r + 1) for ε >= 1e-6, dependent (rank r) for
 *    ε <= 1e-10 (the decades around 1e-8 are the tolerance's own and not asserted);
 *    at the kernel's default tolerance (10 max(n, m) eps ≈ 1e-14, stable variant)
 *    independent down to ε = 1e-12, dependent at 1e-16 (NORM compares the remainder
 *    with the largest row: there ε is scaled by ‖b_d‖ / max ‖b‖); the seed variant at
 *    the default tolerance is counted and reported, not asserted;
 *  the complement's orthogonality ‖CᵀC − I‖ <= 10 n eps (a product of Householder
 *    reflections is orthogonal to a few n eps) and every kept row orthogonal to it,
 *    ‖b C‖ <= 10 n eps ‖b‖; the dropped row leaves ‖b C‖ ≈ ε ‖b‖ (within 10 n eps + 1 %),
 *    the error a rank decision accepts. */
static void case_putd_near_dependent(void) {
  static const double eps_list[] = {1e-2, 1e-4, 1e-6, 1e-8, 1e-9, 1e-10, 1e-12, 1e-14, 1e-16};
  double worst_orth = 0, worst_bc = 0, seed_eps_missed = 0;
  int seed_default_checked = 0, seed_default_wrong = 0;
  for (int sidx = 0; sidx < NBLOCK_SCENES; sidx++) {
    char path[4096];
    ks_scene *sc = NULL;
    ks_model *m = compile_scene(scene_path(path, sizeof path, g_block_scenes[sidx].stress, g_block_scenes[sidx].file), &sc);
    if (!m) continue;
    int n, nr;
    double *A0 = block_matrix(m, 0, &n, &nr);
    putd_run base;
    putd_do(&base, A0, n, nr, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, BLOCK_RANK_TOL);
    int r = base.f.rank;
    if (r == nr) {
      printf("%s: no dependent row, skipped\n", g_block_scenes[sidx].file);
      putd_done(&base);
      free(A0);
      ks_model_free(&m);
      ks_scene_free(&sc);
      continue;
    }
    int d = base.f.perm[r]; /* first dropped row */
    /* span of the kept rows and a unit vector orthogonal to all rows: range and complement */
    double *Q1 = calloc((size_t)n * r, sizeof(double)), *C = calloc((size_t)n * (n - r), sizeof(double));
    ks_putd_range(&base.f, Q1, n);
    ks_putd_complement(&base.f, C, n);
    double nd = 0;
    for (int i = 0; i < n; i++) nd += A0[(size_t)d * n + i] * A0[(size_t)d * n + i];
    nd = sqrt(nd);
    double *proj = calloc((size_t)n, sizeof(double));
    for (int a = 0; a < r; a++) {
      double c = 0;
      for (int i = 0; i < n; i++) c += Q1[(size_t)a * n + i] * A0[(size_t)d * n + i];
      for (int i = 0; i < n; i++) proj[i] += c * Q1[(size_t)a * n + i];
    }
    double *A = malloc(sizeof(double) * (size_t)n * nr), *bc = malloc(sizeof(double) * (size_t)nr);
    double maxnorm = 0;
    for (int j = 0; j < nr; j++) {
      double c = 0;
      for (int i = 0; i < n; i++) c += A0[(size_t)j * n + i] * A0[(size_t)j * n + i];
      maxnorm = fmax(maxnorm, sqrt(c));
    }
    maxnorm = fmax(maxnorm, nd);
    printf("%s: block %d x %d, rank %d; row %d (%s.%s) made dependent up to eps:\n", g_block_scenes[sidx].file, nr, n,
           r, d, m->scene->joints[m->row_joint[m->block_rows[m->block_rowadr[0] + d]]].name,
           ks_comp_name(m->row_comp[m->block_rows[m->block_rowadr[0] + d]]));
    for (size_t e = 0; e < sizeof eps_list / sizeof eps_list[0]; e++) {
      double ep = eps_list[e];
      memcpy(A, A0, sizeof(double) * (size_t)n * nr);
      for (int i = 0; i < n; i++) A[(size_t)d * n + i] = proj[i] + ep * nd * C[i];
      for (int var = 0; var < 2; var++)
        for (int piv = 1; piv <= 2; piv++)
          for (int tolk = 0; tolk < 2; tolk++) {
            double tol = tolk ? 0.0 : BLOCK_RANK_TOL, lim_hi = tolk ? 1e-12 : 1e-6, lim_lo = tolk ? 1e-16 : 1e-10;
            /* NORM measures the remainder against the largest row, ORDERED against the row's own norm */
            double ee = piv == 1 ? ep * nd / maxnorm : ep;
            putd_run p;
            putd_do(&p, A, n, nr, var ? KS_PUTD_SEED : KS_PUTD_STABLE, (ks_putd_pivot)piv, tol);
            int expect = ee >= lim_hi ? r + 1 : ee <= lim_lo ? r : -1;
            double orth;
            double *Cc = complement_check(&p.f, A, n, nr, &orth, bc);
            int dropped_d = 0;
            for (int i = p.f.rank; i < nr; i++) dropped_d |= p.f.perm[i] == d;
            double kept_bc = 0;
            for (int i = 0; i < p.f.rank; i++) kept_bc = fmax(kept_bc, bc[p.f.perm[i]]);
            double dep_bc = 0;
            for (int i = p.f.rank; i < nr; i++)
              if (p.f.perm[i] != d) dep_bc = fmax(dep_bc, bc[p.f.perm[i]]);
            const char *vn = var ? "seed" : "stable", *pn = piv == 1 ? "norm" : "ordered";
            if (var == 0 && piv == 2)
              printf("  eps %.0e tol %-7s: rank %d%s, |CtC - I| %.2g, kept |bC|/|b| %.2g, row's |bC|/|b| %.3g\n", ep,
                     tolk ? "default" : "1e-8", p.f.rank, expect < 0 ? " (not asserted)" : "", orth, kept_bc, bc[d]);
            /* the seed variant is asserted at the blocks' tolerance only: its cancellation
             * (case putd_sign) blurs remainders below ~sqrt(eps) |b|, counted below */
            if (expect >= 0 && (!var || !tolk))
              CHECK(p.f.rank == expect, "%s eps %.0e %s %s tol %g: rank %d, expected %d", g_block_scenes[sidx].file,
                    ep, vn, pn, tol, p.f.rank, expect);
            if (expect >= 0 && var && tolk) {
              seed_default_checked++;
              if (p.f.rank != expect) {
                seed_default_wrong++;
                seed_eps_missed = fmax(seed_eps_missed, ee);
              }
            }
            double lim = 10 * n * DBL_EPSILON;
            CHECK(orth <= lim, "%s eps %.0e %s %s: |CtC - I| = %.3g", g_block_scenes[sidx].file, ep, vn, pn, orth);
            /* the seed variant's kept rows lose digits on nearly-placed columns (case putd_sign) */
            if (!var)
              CHECK(kept_bc <= lim, "%s eps %.0e %s %s: kept rows |bC|/|b| = %.3g", g_block_scenes[sidx].file, ep, vn,
                    pn, kept_bc);
            if (!var && piv == 2 && expect == r) {
              CHECK(dropped_d, "%s eps %.0e ordered: row %d not the one dropped", g_block_scenes[sidx].file, ep, d);
              CHECK(fabs(bc[d] - ep) <= lim + 0.01 * ep, "%s eps %.0e %s %s: dropped row |bC|/|b| = %.3g",
                    g_block_scenes[sidx].file, ep, vn, pn, bc[d]);
              /* the rows the scene itself makes dependent are so to round-off */
              CHECK(dep_bc <= lim, "%s: other dropped rows |bC| %.3g", g_block_scenes[sidx].file, dep_bc);
            }
            if (!var) worst_orth = fmax(worst_orth, orth), worst_bc = fmax(worst_bc, kept_bc);
            free(Cc);
            putd_done(&p);
          }
    }
    free(A), free(bc), free(proj), free(Q1), free(C), free(A0);
    putd_done(&base);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  printf("near-dependent: seed variant at the default tolerance: %d of %d rank decisions wrong (largest relative "
         "remainder it missed %.3g; the stable variant: none)\n", seed_default_wrong, seed_default_checked, seed_eps_missed);
  printf("near-dependent: worst |CtC - I| %.3g, worst kept |bC|/|b| %.3g (bound 10 n eps, n <= 42: %.3g)\n", worst_orth,
         worst_bc, 420 * DBL_EPSILON);
}

/* Givens rotations by small angles δ (k + 1) / n over the coordinate pairs (k, k + 1) of
 * every column of A (n x m): an orthogonal change of speed coordinates close to the
 * identity, under which the many axis-aligned constraint rows of a mechanism (ground
 * joints' translation rows, rows of bodies still in their reference pose) become
 * nearly but not exactly aligned with +e_q: the columns on which the paper's positive
 * pivot cancels (w − x with w ≈ x). */
static void tilt(double *A, int n, int m, double delta) {
  for (int k = 0; k + 1 < n; k++) {
    double a = delta * (k + 1) / n, c = cos(a), sn = sin(a);
    for (int j = 0; j < m; j++) {
      double *x = A + (size_t)j * n;
      double u = c * x[k] - sn * x[k + 1], v = sn * x[k] + c * x[k + 1];
      x[k] = u, x[k + 1] = v;
    }
  }
}

/* The paper's sign choice (seed) against the stable one on the loop blocks of the scenes,
 * tilted by δ = 0 (rows exactly on axes: the seed's H(q) = I branch), 1e-4, 1e-6, 1e-8,
 * 1e-10: both variants decide the same rank as the untilted block (an orthogonal change
 * of coordinates keeps the rank; the decision is at the blocks' tolerance 1e-8, far above
 * the seed's loss); the stable variant's complement orthogonal, ‖CᵀC − I‖ <= 10 n eps,
 * and orthogonal to every row, ‖b C‖ <= 10 n eps ‖b‖ (dropped rows included: they are
 * dependent to round-off); the seed variant's ‖b C‖ printed beside it (its orthogonality
 * is asserted too: its reflections are unit-normalised); both complements span the same
 * space to the seed's error: ‖C_s C_sᵀ − C_t C_tᵀ‖ <= 10 x max(seed ‖b C‖, 10 n eps). */
static void case_putd_sign(void) {
  static const double deltas[] = {0, 1e-4, 1e-6, 1e-8, 1e-10};
  double worst_seed = 0, worst_stable = 0;
  for (int sidx = 0; sidx < NBLOCK_SCENES; sidx++) {
    char path[4096];
    ks_scene *sc = NULL;
    ks_model *m = compile_scene(scene_path(path, sizeof path, g_block_scenes[sidx].stress, g_block_scenes[sidx].file), &sc);
    if (!m) continue;
    int n, nr;
    double *A0 = block_matrix(m, 0, &n, &nr), *A = malloc(sizeof(double) * (size_t)n * nr);
    double *bc = malloc(sizeof(double) * (size_t)nr);
    int r0 = m->block_rank[0];
    printf("%s (%d x %d, rank %d):\n", g_block_scenes[sidx].file, nr, n, r0);
    for (size_t di = 0; di < sizeof deltas / sizeof deltas[0]; di++) {
      memcpy(A, A0, sizeof(double) * (size_t)n * nr);
      tilt(A, n, nr, deltas[di]);
      double lim = 10 * n * DBL_EPSILON, err[2] = {0, 0}, orth[2] = {0, 0};
      double *C[2] = {NULL, NULL};
      int rank[2];
      for (int var = 0; var < 2; var++) {
        putd_run p;
        putd_do(&p, A, n, nr, var ? KS_PUTD_SEED : KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, BLOCK_RANK_TOL);
        rank[var] = p.f.rank;
        C[var] = complement_check(&p.f, A, n, nr, &orth[var], bc);
        for (int j = 0; j < nr; j++) err[var] = fmax(err[var], bc[j]);
        putd_done(&p);
      }
      /* projector difference */
      int k = n - rank[0];
      double pd = 0;
      if (rank[0] == rank[1])
        for (int a = 0; a < n; a++)
          for (int b = 0; b < n; b++) {
            double ps = 0, pt = 0;
            for (int c = 0; c < k; c++) {
              ps += C[1][(size_t)c * n + a] * C[1][(size_t)c * n + b];
              pt += C[0][(size_t)c * n + a] * C[0][(size_t)c * n + b];
            }
            pd = fmax(pd, fabs(ps - pt));
          }
      printf("  delta %-6.0e: rank stable %d seed %d; |bC|/|b| stable %.2g seed %.2g (%.1f digits lost); |CtC - I| "
             "stable %.2g seed %.2g; projector difference %.2g\n", deltas[di], rank[0], rank[1], err[0], err[1],
             log10(fmax(err[1], DBL_EPSILON) / fmax(err[0], DBL_EPSILON)), orth[0], orth[1], pd);
      CHECK(rank[0] == r0 && rank[1] == r0, "%s delta %g: ranks %d (stable) %d (seed), expected %d",
            g_block_scenes[sidx].file, deltas[di], rank[0], rank[1], r0);
      CHECK(err[0] <= lim && orth[0] <= lim, "%s delta %g: stable |bC| %.3g, orth %.3g", g_block_scenes[sidx].file,
            deltas[di], err[0], orth[0]);
      CHECK(orth[1] <= lim, "%s delta %g: seed orth %.3g", g_block_scenes[sidx].file, deltas[di], orth[1]);
      CHECK(pd <= 10 * fmax(err[1], lim), "%s delta %g: complements differ by %.3g", g_block_scenes[sidx].file,
            deltas[di], pd);
      worst_seed = fmax(worst_seed, err[1]);
      worst_stable = fmax(worst_stable, err[0]);
      free(C[0]);
      free(C[1]);
    }
    free(A0), free(A), free(bc);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  printf("sign: worst |bC|/|b| stable %.3g, seed %.3g\n", worst_stable, worst_seed);
}

/* Rank decisions under 1e-12 perturbations: each scene's loop block plus 1e-12 x max|A|
 * x Gaussian noise, 20 draws: the blocks' decision (ORDERED, tolerance 1e-8, stable)
 * finds the same rank and drops the same rows as unperturbed; NORM pivoting the same
 * rank. Printed beside it, the margins that make this so: the largest remainder of a
 * dropped row (‖(I − Q₁Q₁ᵀ) b‖ / ‖b‖, from the range basis) and the smallest of a kept
 * row (|R_kk| / ‖b_k‖ in ORDERED order) against the tolerance 1e-8 between them. */
static void case_putd_perturb(void) {
  for (int sidx = 0; sidx < NBLOCK_SCENES; sidx++) {
    char path[4096];
    ks_scene *sc = NULL;
    ks_model *m = compile_scene(scene_path(path, sizeof path, g_block_scenes[sidx].stress, g_block_scenes[sidx].file), &sc);
    if (!m) continue;
    int n, nr;
    double *A0 = block_matrix(m, 0, &n, &nr), *A = malloc(sizeof(double) * (size_t)n * nr);
    putd_run base;
    putd_do(&base, A0, n, nr, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, BLOCK_RANK_TOL);
    int r = base.f.rank;
    double amax = 0;
    for (size_t i = 0; i < (size_t)n * nr; i++) amax = fmax(amax, fabs(A0[i]));
    /* margins */
    double *Q1 = calloc((size_t)n * (r > 0 ? r : 1), sizeof(double)), *R = calloc((size_t)r * r + 1, sizeof(double));
    ks_putd_range(&base.f, Q1, n);
    ks_putd_r(&base.f, R, r);
    double dep_max = 0, kept_min = 1;
    for (int i = 0; i < nr; i++) {
      int j = base.f.perm[i];
      double nb = 0;
      for (int t = 0; t < n; t++) nb += A0[(size_t)j * n + t] * A0[(size_t)j * n + t];
      nb = sqrt(nb);
      if (i < r) {
        kept_min = fmin(kept_min, fabs(R[(size_t)i * r + i]) / nb);
      } else {
        double rem = 0;
        double *x = malloc(sizeof(double) * (size_t)n);
        memcpy(x, A0 + (size_t)j * n, sizeof(double) * (size_t)n);
        for (int a = 0; a < r; a++) {
          double c = 0;
          for (int t = 0; t < n; t++) c += Q1[(size_t)a * n + t] * x[t];
          for (int t = 0; t < n; t++) x[t] -= c * Q1[(size_t)a * n + t];
        }
        for (int t = 0; t < n; t++) rem += x[t] * x[t];
        dep_max = fmax(dep_max, sqrt(rem) / nb);
        free(x);
      }
    }
    int same = 0, same_norm = 0, draws = 20;
    for (int dr = 0; dr < draws; dr++) {
      for (size_t i = 0; i < (size_t)n * nr; i++) A[i] = A0[i] + 1e-12 * amax * rng_gauss();
      putd_run p;
      putd_do(&p, A, n, nr, KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, BLOCK_RANK_TOL);
      int ok = p.f.rank == r;
      for (int i = r; ok && i < nr; i++) ok = p.f.perm[i] == base.f.perm[i];
      same += ok;
      putd_done(&p);
      putd_do(&p, A, n, nr, KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, BLOCK_RANK_TOL);
      same_norm += p.f.rank == r;
      putd_done(&p);
    }
    printf("%s: rank %d of %d rows; dropped rows' remainder <= %.2g, kept rows' >= %.2g (tolerance 1e-8); 1e-12 "
           "perturbations: %d/%d same rows dropped (ordered), %d/%d same rank (norm)\n", g_block_scenes[sidx].file, r,
           nr, dep_max, kept_min, same, draws, same_norm, draws);
    CHECK(same == draws, "%s: rank decision changed under 1e-12 perturbations (%d of %d)", g_block_scenes[sidx].file,
          draws - same, draws);
    CHECK(same_norm == draws, "%s: NORM rank changed (%d of %d)", g_block_scenes[sidx].file, draws - same_norm, draws);
    CHECK(dep_max < 1e-12 && kept_min > 1e-4, "%s: decision margins %.3g / %.3g too close to the tolerance",
          g_block_scenes[sidx].file, dep_max, kept_min);
    free(Q1), free(R), free(A0), free(A);
    putd_done(&base);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
}

/* ------------------------------------------------------------------ failure modes */

/* Run a shell command (the CLI under `timeout`, so a hang is a failure, not a stuck
 * test), stdout and stderr to files in the work directory; returns its exit status
 * (124: timed out). */
static int g_timeout = 120; /* seconds a CLI run may take */
static int run_cli(const char *args, const char *tag) {
  char cmd[16384];
  snprintf(cmd, sizeof cmd, "cd '%s' && timeout -k 10 %d '%s' %s > %s.out 2> %s.err", g_work, g_timeout, g_cli, args, tag,
           tag);
  int st = system(cmd);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* Contents of a file in the work directory (caller frees; "" if missing). */
static char *work_file(const char *name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", g_work, name);
  char *t = tu_slurp(path);
  return t ? t : calloc(1, 1);
}

/* Lines of text starting with prefix. */
static int count_prefix(const char *text, const char *prefix) {
  int n = 0;
  size_t lp = strlen(prefix);
  for (const char *l = text; *l;) {
    if (!strncmp(l, prefix, lp)) n++;
    const char *e = strchr(l, '\n');
    if (!e) break;
    l = e + 1;
  }
  return n;
}

/* The CSV in the work directory: rows (after the header), whether every row has the
 * header's column count and only finite numbers, and the last row's time. */
static int csv_rows(const char *name, int *complete, double *t_last) {
  char *t = work_file(name);
  int rows = 0, ncol = 0;
  *complete = 1;
  *t_last = -1;
  char *save = NULL;
  for (char *line = strtok_r(t, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
    int n = 1;
    for (char *c = line; *c; c++) n += *c == ',';
    if (!ncol) {
      ncol = n;
      continue;
    }
    rows++;
    if (n != ncol) *complete = 0;
    char *p = line;
    for (int i = 0; i < n; i++) {
      char *end;
      double v = strtod(p, &end);
      if (end == p || !isfinite(v)) *complete = 0;
      if (i == 0) *t_last = v;
      p = *end == ',' ? end + 1 : end;
    }
  }
  free(t);
  return rows;
}

/* The error line of an `err` file: exactly one line starting with "error:", naming a time
 * ("t = <number>") and a joint or body ("joint '...'" / "body '...'", or an output column
 * NAME.x of one). Prints it. Returns 1 when all hold. */
static int clear_error(const char *label, const char *errfile, double *t_fail) {
  char *e = work_file(errfile);
  int nerr = count_prefix(e, "error:");
  const char *line = strstr(e, "error:");
  char buf[2048] = "";
  if (line) {
    size_t n = strcspn(line, "\n");
    snprintf(buf, sizeof buf, "%.*s", (int)(n < sizeof buf - 1 ? n : sizeof buf - 1), line);
  }
  printf("%s: %s\n", label, buf[0] ? buf : "(no error line)");
  const char *tp = strstr(buf, "t = ");
  *t_fail = tp ? atof(tp + 4) : -1;
  int named = strstr(buf, "joint '") || strstr(buf, "body '") || strstr(buf, "non-finite ");
  CHECK(nerr == 1, "%s: %d error lines", label, nerr);
  CHECK(tp != NULL, "%s: the error line names no time", label);
  CHECK(named, "%s: the error line names no joint or body", label);
  CHECK(!strstr(buf, "nan") && !strstr(buf, "-nan"), "%s: NaN in the message", label);
  free(e);
  return nerr == 1 && tp && named;
}

/* A mechanism locked by its constraints with motion given (tests/scenes/stress/
 * locked_triangle.json): check reports dof 0; run assembles the start to rest with
 * the least change and says so on stderr naming the joint (pa, 1 rad/s); every row
 * complete and finite, and the triangle stays at rest: |u| within 1e-9 rad/s
 * (velocity rows at the Newton tolerance, rtol 1e-6 default) and |q − q0| within 1e-9. */
static void case_fail_locked(void) {
  char args[4096];
  snprintf(args, sizeof args, "check '%s/locked_triangle.json'", g_stress);
  CHECK(run_cli(args, "check") == 0, "locked: check failed");
  char *out = work_file("check.out");
  CHECK(strstr(out, "\ndof=0\n") != NULL, "locked: check does not say dof=0");
  CHECK(strstr(out, "\nredundant=3\n") != NULL, "locked: check does not say redundant=3");
  free(out);
  snprintf(args, sizeof args, "run '%s/locked_triangle.json' -o locked.csv", g_stress);
  int rc = run_cli(args, "run");
  char *err = work_file("run.err");
  printf("locked: exit %d; stderr: %s", rc, err);
  CHECK(rc == 0, "locked: run exit %d", rc);
  CHECK(strstr(err, "least change: q kept, largest u change 1 rad/s at joint 'pa' (pa.u)") != NULL,
        "locked: no adjustment report naming pa's rate");
  free(err);
  int complete;
  double tl;
  int rows = csv_rows("locked.csv", &complete, &tl);
  CHECK(rows == 11 && complete && fabs(tl - 1.0) < 1e-12, "locked: %d rows (complete %d, last t %g)", rows,
        complete, tl);
  /* at rest: the u and q columns */
  ks_sim_options o = tu_options(1e-6, 1e-8);
  tu_run r;
  char path[4096];
  if (tu_open(&r, scene_path(path, sizeof path, 1, "locked_triangle.json"), 1, &o)) return;
  double q0[3] = {tu_get(&r, "pa.q"), tu_get(&r, "pab.q"), tu_get(&r, "pb.q")}, worst_u = 0, worst_q = 0;
  for (int k = 0; k <= 10; k++) {
    if (k && tu_advance(&r, 0.1 * k)) break;
    static const char *j[3] = {"pa", "pab", "pb"};
    for (int i = 0; i < 3; i++) {
      char c[32];
      snprintf(c, sizeof c, "%s.u", j[i]);
      worst_u = fmax(worst_u, fabs(tu_get(&r, c)));
      snprintf(c, sizeof c, "%s.q", j[i]);
      worst_q = fmax(worst_q, fabs(tu_get(&r, c) - q0[i]));
    }
  }
  printf("locked: at rest to |u| %.3g rad/s, |q - q0| %.3g rad\n", worst_u, worst_q);
  CHECK(worst_u < 1e-9 && worst_q < 1e-9, "locked: moves (|u| %.3g, |dq| %.3g)", worst_u, worst_q);
  CHECK(fabs(q0[0] - 1.0471975511965976) < 1e-9, "locked: pa assembled to %.17g", q0[0]);
  tu_close(&r);
}

static void library_explode(int with_tstop, int formulation);

/* An exploding spring (tests/scenes/stress/exploding_spring.json, k = 1e30): the CLI run
 * on the maximal path ends at once in one error line with the time and the body, a non-zero exit, the
 * t = 0 row in the CSV and nothing else, no NaN; through the library with max_steps
 * 100 and t_stop 1 (as the CLI runs it) the same on both formulations, and on the joint
 * path without t_stop too; each within its timeout (no hang). On the maximal path without
 * t_stop too (fail_exploding_spring_no_tstop): sim.c then floors IDA's step at 1e-14 of
 * the output time (it used to set the floor only from t_stop: 581k steps down to
 * h = 2e-34 before this test's watchdog). */
static void cli_explode(const char *formulation, int timeout_s) {
  char args[4096], label[96], tag[64], errf[80], csv[80];
  snprintf(label, sizeof label, "exploding spring (CLI, %s)", formulation);
  snprintf(tag, sizeof tag, "explode_%s", formulation);
  snprintf(errf, sizeof errf, "%s.err", tag);
  snprintf(csv, sizeof csv, "%s.csv", tag);
  snprintf(args, sizeof args, "run '%s/exploding_spring.json' --formulation %s -o %s", g_stress, formulation, csv);
  g_timeout = timeout_s;
  int rc = run_cli(args, tag);
  g_timeout = 120;
  double tf;
  CHECK(rc != 0 && rc != 124 && rc < 128, "%s: exit %d (124 or 137: no answer within %d s, a hang; SIGTERM was "
        "not obeyed if 137)", label, rc, timeout_s);
  clear_error(label, errf, &tf);
  int complete;
  double tl;
  int rows = csv_rows(csv, &complete, &tl);
  printf("%s: exit %d, %d rows kept (last t = %g), complete and finite: %d\n", label, rc, rows, tl, complete);
  CHECK(complete && rows >= 1 && tl <= tf + 1e-12, "%s: rows %d, complete %d, last %g, failure %g", label, rows,
        complete, tl, tf);
}
static void case_fail_exploding_spring(void) {
  cli_explode("maximal", 120);
  library_explode(1, KS_FORMULATION_MAXIMAL);
  library_explode(1, KS_FORMULATION_JOINT);
  library_explode(0, KS_FORMULATION_JOINT);
}

/* Watchdog for library runs: SIGALRM sets the cancel flag, so a run that would not
 * return stops with "interrupted" and is reported as a hang. */
static volatile int g_cancel = 0;
static void on_alarm(int sig) { g_cancel = sig; }

/* The exploding spring through the library in one formulation, with max_steps 100 and,
 * when with_tstop, t_stop = 1 as the CLI sets it; a 20 s watchdog. */
static void library_explode(int with_tstop, int formulation) {
  ks_sim_options o = tu_options(1e-6, 1e-8);
  o.max_steps = 100;
  o.formulation = formulation;
  o.t_stop = with_tstop ? 1.0 : 0.0;
  o.cancel = &g_cancel;
  char path[4096];
  ks_error err = {0};
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_sim *sim = NULL;
  char label[128];
  snprintf(label, sizeof label, "exploding spring (library, %s, %s, max_steps 100)",
           formulation == KS_FORMULATION_JOINT ? "joint" : "maximal", with_tstop ? "t_stop 1" : "no t_stop");
  if (ks_scene_load_file(scene_path(path, sizeof path, 1, "exploding_spring.json"), &sc, &err) ||
      ks_model_compile(sc, &m, &err)) {
    CHECK(0, "%s: %s", label, err.text);
  } else {
    g_cancel = 0;
    signal(SIGALRM, on_alarm);
    alarm(20);
    int rc2 = ks_sim_create(m, &o, &sim, &err);
    if (!rc2) rc2 = ks_sim_advance(sim, 1.0, &err);
    alarm(0);
    ks_sim_stats st = {0};
    if (sim) ks_sim_get_stats(sim, &st);
    printf("%s: rc %d after %ld steps, %.3g s wall, t = %.3g: %s\n", label, rc2, st.steps, st.wall_s,
           sim ? ks_sim_time(sim) : 0.0, rc2 ? err.text : "");
    CHECK(!g_cancel, "%s: no answer within 20 s (hang): %ld steps", label, st.steps);
    CHECK(st.steps <= o.max_steps + 5, "%s: %ld steps with max_steps %ld", label, st.steps, o.max_steps);
    CHECK(rc2 != 0, "%s: the run succeeded", label);
    CHECK(strstr(err.text, "t = ") && (strstr(err.text, "body '") || strstr(err.text, "joint '")),
          "%s: error names no time/body: %s", label, err.text);
  }
  ks_sim_free(&sim);
  ks_model_free(&m);
  ks_scene_free(&sc);
}
static void case_fail_exploding_spring_no_tstop(void) { library_explode(0, KS_FORMULATION_MAXIMAL); }
/* The CLI on the joint path (auto's choice for this tree since particles became floating
 * roots there): no minimum step and no step limit, so it does not come back; it does not
 * obey the SIGTERM of the 30 s timeout either (one IDASolve call never returns to the
 * cancel check) and is killed 10 s later (exit 137). */
static void case_fail_exploding_spring_joint(void) { cli_explode("joint", 30); }

/* max_steps exhausted (library; the CLI has no option for it): the double pendulum
 * needs ~500-1900 steps for 1 s at rtol 1e-8; with max_steps 50 one advance to 1 s must
 * fail with an error naming the time, after at most 50 steps (+5: steps a restart may
 * add). The joint path and the 3-D maximal path pass (fail_max_steps; IDASetMaxNumSteps
 * counts steps per IDASolve call and sim.c steps in IDA_ONE_STEP mode, so sim.c counts
 * them itself); planar mode too (fail_max_steps_maximal). */
static void max_steps_run(int formulation, int no_planar, const char *label) {
  char path[4096];
  ks_sim_options o = tu_options(1e-8, 1e-10);
  o.formulation = formulation;
  o.no_planar = no_planar;
  o.max_steps = 50;
  o.t_stop = 1.0;
  tu_run r;
  if (tu_open(&r, scene_path(path, sizeof path, 0, "double_pendulum.json"), 1, &o)) return;
  ks_error err = {0};
  int rc = ks_sim_advance(r.sim, 1.0, &err); /* one call: a per-call limit applies too */
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  printf("%s: max_steps 50: %s after %ld steps (t = %g)%s%s\n", label, rc ? "failed" : "ran to 1 s", st.steps,
         ks_sim_time(r.sim), rc ? ": " : "", rc ? err.text : "");
  CHECK(rc != 0, "%s: max_steps 50 not enforced (%ld steps)", label, st.steps);
  if (rc) CHECK(strstr(err.text, "t = ") != NULL, "%s: error names no time: %s", label, err.text);
  CHECK(st.steps <= 50 + 5, "%s: %ld steps taken with max_steps 50", label, st.steps);
  tu_close(&r);
}
static void case_fail_max_steps(void) {
  max_steps_run(KS_FORMULATION_JOINT, 0, "max_steps joint");
  max_steps_run(KS_FORMULATION_MAXIMAL, 1, "max_steps maximal 3-D"); /* enforced in sim.c's step loop */
}
static void case_fail_max_steps_maximal(void) { max_steps_run(KS_FORMULATION_MAXIMAL, 0, "max_steps planar"); }

/* Write the double pendulum with one text substitution into the work directory as
 * NAME.json; returns 0, or -1 if from was not found. */
static int pendulum_variant(const char *name, const char *from, const char *to) {
  char path[4096];
  char *t = tu_slurp(scene_path(path, sizeof path, 0, "double_pendulum.json"));
  if (!t) return -1;
  char *at = strstr(t, from);
  if (!at) {
    free(t);
    return -1;
  }
  snprintf(path, sizeof path, "%s/%s.json", g_work, name);
  FILE *f = fopen(path, "w");
  if (!f) {
    free(t);
    return -1;
  }
  fprintf(f, "%.*s%s%s", (int)(at - t), t, to, at + strlen(from));
  fclose(f);
  free(t);
  return 0;
}

/* Inputs that overflow in the first evaluations (values up to 1e308 are valid JSON
 * numbers and positive masses): gravity 1e308, a 1e308 kg rod, a 1e308 inertia, u0 =
 * 1e200 rad/s, each on both formulations. Since issue 13 the scene checks
 * (lib/src/scene_check.c) reject them at load: exit 1, one error line naming the JSON
 * path (path here), no CSV rows. The contract otherwise: the run either completes with
 * every row finite, or ends at once with one error line naming the time and a joint,
 * body or output column, a non-zero exit, and only complete finite rows before the
 * failure in the CSV; never NaN output, a hang or a crash. */
typedef struct {
  const char *name, *from, *to, *path;
} variant;
static const variant g_overflow[] = {
    {"gravity_1e308", "\"gravity\": [0, -9.81, 0]", "\"gravity\": [0, -1e308, 0]", ": gravity[1]: "},
    {"mass_1e308", "\"mass\": 1.0", "\"mass\": 1e308", ": bodies[0].mass: "},
    {"inertia_1e308", "\"inertia\": [0.0001, 0.08333333333333333, 0.08333333333333333]",
     "\"inertia\": [1e308, 1e308, 1e308]", ": bodies[0].inertia[0]: "},
    {"u0_1e200", "\"q0\": 1.0, \"u0\": 0", "\"q0\": 1.0, \"u0\": 1e200", ": joints[0].u0: "},
};
static void case_fail_nonfinite(void) {
  static const char *forms[2] = {"maximal", "joint"};
  for (size_t v = 0; v < sizeof g_overflow / sizeof g_overflow[0]; v++) {
    if (pendulum_variant(g_overflow[v].name, g_overflow[v].from, g_overflow[v].to)) {
      CHECK(0, "cannot write %s", g_overflow[v].name);
      continue;
    }
    for (int f = 0; f < 2; f++) {
      char args[4096], tag[128], label[160], csv[160], errf[160];
      snprintf(tag, sizeof tag, "%s_%s", g_overflow[v].name, forms[f]);
      snprintf(csv, sizeof csv, "%s.csv", tag);
      snprintf(errf, sizeof errf, "%s.err", tag);
      snprintf(args, sizeof args, "run %s.json --formulation %s -o %s", g_overflow[v].name, forms[f], csv);
      int rc = run_cli(args, tag);
      snprintf(label, sizeof label, "%s (%s)", g_overflow[v].name, forms[f]);
      int complete;
      double tl, tf = -1;
      int rows = csv_rows(csv, &complete, &tl);
      char *e = work_file(errf);
      int at_load = rc == 1 && count_prefix(e, "error:") == 1 && strstr(e, g_overflow[v].path) != NULL;
      if (at_load) printf("%s: rejected at load: %.*s\n", label, (int)strcspn(e, "\n"), e);
      free(e);
      if (at_load) {
        CHECK(rows == 0, "%s: %d rows after a rejection at load", label, rows);
        continue;
      }
      CHECK(rc != 124 && rc >= 0 && rc < 128, "%s: exit %d (124: hang, >= 128: a signal)", label, rc);
      CHECK(complete, "%s: a partial or non-finite row in the CSV (%d rows)", label, rows);
      if (rc == 0) {
        printf("%s: ran to the end, %d finite rows\n", label, rows);
        CHECK(rows == 101, "%s: %d rows for t_end 1, dt_out 0.01", label, rows);
        continue;
      }
      clear_error(label, errf, &tf);
      CHECK(rows == 0 || tl <= tf + 1e-12, "%s: a row after the failure (%g > %g)", label, tl, tf);
    }
  }
}

/* Set by a case whose premise no longer holds: main exits 77 (ctest SKIP_RETURN_CODE). */
static int g_skip = 0;

/* A run that fails part-way with t_end beyond the failure: the paper's rhombic
 * linkage started at 100 degrees (every pin's 20 degrees -> 100), which falls through
 * its all-horizontal configuration, where the loop loses rank, on the maximal path in
 * 3-D at rtol 1e-11: IDA_ERR_FAIL near t = 0.699 s after the multipliers' relaxation
 * and the attainable-accuracy floor (sim.c retry_looser). The double pendulum with a
 * tilted pin at rtol 1e-14, this case's run before, goes through since that floor.
 * Every row before the failure is in the CSV, complete and finite, one per dt_out up
 * to the failure, and the error line names the time and a joint or body. If the run
 * ever succeeds the case is skipped (exit 77) with a note: its premise is gone and it
 * needs another failing run. */
static void case_fail_rows_kept(void) {
  char path[4096];
  char *t = tu_slurp(scene_path(path, sizeof path, 0, "rhombic_linkage.json"));
  for (char *at = t; at && (at = strstr(at, "0.3490658503988659")); at += 18) memcpy(at, "1.7453292519943295", 18);
  snprintf(path, sizeof path, "%s/r100.json", g_work);
  FILE *f = t ? fopen(path, "w") : NULL;
  if (f) fputs(t, f), fclose(f);
  free(t);
  if (!f) {
    CHECK(0, "rows kept: cannot write the 100-degree linkage");
    return;
  }
  int rc = run_cli("run r100.json --formulation maximal --no-planar --rtol 1e-11 --atol 1e-13 --t-end 5 -o kept.csv",
                   "kept");
  int complete;
  double tl, tf = -1;
  int rows = csv_rows("kept.csv", &complete, &tl);
  if (rc == 0) {
    printf("note: rows kept: the run no longer fails (%d rows); skipped, choose another failing run\n", rows);
    g_skip = 1;
    return;
  }
  CHECK(rc != 124 && rc < 128, "rows kept: exit %d (hang or signal)", rc);
  clear_error("rows kept", "kept.err", &tf);
  printf("rows kept: exit %d; %d complete rows, last at t = %g, failure at t = %g\n", rc, rows, tl, tf);
  CHECK(complete, "rows kept: a partial or non-finite row");
  CHECK(tf >= 0 && tl <= tf + 1e-12 && tl > tf - 0.01 - 1e-12, "rows kept: last row %g, failure %g", tl, tf);
  CHECK(rows == (int)floor(tf / 0.01 + 1e-9) + 1, "rows kept: %d rows for a failure at %g (dt_out 0.01)", rows, tf);
}

/* The maximal path's planar mode (planar scenes: three coordinates per body) must end
 * its integration failures naming the time and the joint or body most involved, as the
 * contract asks (it named neither until planar_engine.c f4aa956). Two planar failures
 * (the double pendulum with 1e308 inertias, a third, is rejected at load since issue 13):
 * the exploding spring in the plane, the double pendulum at rtol 1e-17, below the
 * machine precision (IDA_TOO_MUCH_ACC;
 * at rtol 1e-14 it failed with IDA_CONV_FAIL until the attainable-accuracy floor of
 * planar_engine.c, and runs since). */
static void case_fail_planar_error_names(void) {
  char path[4096];
  char *t = tu_slurp(scene_path(path, sizeof path, 1, "exploding_spring.json"));
  char *at = t ? strstr(t, "[2, 0, 0.3]") : NULL;
  if (at) {
    memcpy(at, "[2, 0, 0.0]", 11);
    snprintf(path, sizeof path, "%s/explode_planar.json", g_work);
    FILE *f = fopen(path, "w");
    if (f) fputs(t, f), fclose(f);
  }
  free(t);
  double tf;
  run_cli("run explode_planar.json --formulation maximal -o p1.csv", "p1");
  clear_error("exploding spring in the plane (maximal)", "p1.err", &tf);
  snprintf(path, sizeof path, "run '%s/double_pendulum.json' --formulation maximal --rtol 1e-17 --atol 1e-19 -o p3.csv",
           g_scenes);
  run_cli(path, "p3");
  clear_error("double pendulum rtol 1e-17 (maximal, planar)", "p3.err", &tf);
}

/* ------------------------------------------------------- singular passages */

/* α, α̇ of the row of n parallelogram four-bars (gen fourbars: every crank at one
 * angle, J α̈ = −g cos α ((n + 1)/2 + n), J = (n + 1)/3 + n, bench_precision's
 * reference) from (π/2, −1) to t by RK4 at steps <= h. */
static double fourbars_angle(int n, double t, double h) {
  double y[2] = {PI / 2, -1.0}, J = (n + 1) / 3.0 + n, c = G * ((n + 1) / 2.0 + n) / J;
  int ns = (int)ceil(t / h - 1e-9);
  double dt = ns > 0 ? t / ns : 0;
  for (int s = 0; s < ns; s++) {
    double k1[2] = {y[1], -c * cos(y[0])};
    double k2[2] = {y[1] + 0.5 * dt * k1[1], -c * cos(y[0] + 0.5 * dt * k1[0])};
    double k3[2] = {y[1] + 0.5 * dt * k2[1], -c * cos(y[0] + 0.5 * dt * k2[0])};
    double k4[2] = {y[1] + dt * k3[1], -c * cos(y[0] + dt * k3[0])};
    y[0] += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
    y[1] += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
  }
  return y[0];
}

/* gen fourbars --n 4 through seven all-horizontal (singular) passages in 5 s,
 * maximal path in planar mode and in 3-D, rtol 1e-7: every crank angle at every
 * output against the one-DOF ODE. A rank switch on the step that passed an output
 * time used to restart IDA before that output was interpolated, and the output
 * kept the previous row (0.01 s behind at 4.8 rad/s: 5.0e-2 / 4.9e-2 rad on ground0,
 * planar / 3-D); with the check after the output the errors are 3.6e-4 / 1.4e-3 rad
 * (the drift of the loops while a dependent row is off). Bound 1e-2 rad. */
static void case_singular_passage_output(void) {
  char path[4096];
  snprintf(path, sizeof path, "%s/fourbars4.json", g_work);
  FILE *f = fopen(path, "w");
  if (!f || ks_gen_fourbars_write(f, 4)) {
    CHECK(0, "cannot write %s", path);
    if (f) fclose(f);
    return;
  }
  fclose(f);
  for (int planar = 1; planar >= 0; planar--) {
    ks_sim_options o = tu_options(1e-7, 1e-9);
    o.reactions = 0;
    o.no_planar = !planar;
    o.t_stop = 5.0;
    tu_run r;
    if (tu_open(&r, path, 1, &o)) return;
    int col[5];
    for (int k = 0; k < 5; k++) {
      char name[32];
      snprintf(name, sizeof name, "ground%d.q", k);
      col[k] = tu_col(&r, name);
    }
    double worst = 0, t_worst = 0;
    for (int i = 1; i <= 500 && !tu_advance(&r, 0.01 * i); i++) {
      double ref = fourbars_angle(4, 0.01 * i, 1e-4);
      for (int k = 0; k < 5; k++)
        if (fabs(r.row[col[k]] - ref) > worst) worst = fabs(r.row[col[k]] - ref), t_worst = 0.01 * i;
    }
    printf("fourbars 4 %s, rtol 1e-7: max |crank angle - one-DOF ODE| = %.3g rad (t = %.2f s) over 5 s\n",
           planar ? "planar" : "3-D", worst, t_worst);
    CHECK(ks_sim_time(r.sim) > 5.0 - 1e-9, "fourbars 4: stopped at t = %g", ks_sim_time(r.sim));
    CHECK(worst < 1e-2, "fourbars 4 %s: crank angle off the ODE by %.3g rad at t = %.2f", planar ? "planar" : "3-D",
          worst, t_worst);
    tu_close(&r);
  }
}

/* ------------------------------------------------------------------ main */

typedef struct {
  const char *name;
  void (*fn)(void);
} stress_case;

static void case_rhombic_joint(void) { g_formulation = KS_FORMULATION_JOINT; case_rhombic(); }
static void case_four_bar_joint(void) { g_formulation = KS_FORMULATION_JOINT; case_four_bar(); }
static void case_bricard_joint(void) { g_formulation = KS_FORMULATION_JOINT; case_bricard(); }
static void case_door_joint(void) { g_formulation = KS_FORMULATION_JOINT; case_door(); }

static const stress_case g_cases[] = {
    {"redundant_rhombic_joint", case_rhombic_joint}, {"redundant_four_bar_joint", case_four_bar_joint},
    {"redundant_bricard_joint", case_bricard_joint}, {"redundant_door_joint", case_door_joint},
    {"redundant_rhombic", case_rhombic}, {"redundant_four_bar", case_four_bar},
    {"redundant_bricard", case_bricard}, {"redundant_door", case_door},
    {"illcond_mass_ratio", case_mass_ratio}, {"illcond_stiff_spring", case_stiff_spring},
    {"illcond_stiff_spring_maximal", case_stiff_spring_maximal}, {"illcond_scale", case_scale},

    {"long_double_pendulum", case_long_maximal}, {"long_double_pendulum_joint", case_long_joint},
    {"putd_near_dependent", case_putd_near_dependent}, {"putd_sign", case_putd_sign},
    {"putd_perturb", case_putd_perturb}, {"fail_locked", case_fail_locked},
    {"fail_exploding_spring", case_fail_exploding_spring}, {"fail_max_steps", case_fail_max_steps},
    {"fail_max_steps_maximal", case_fail_max_steps_maximal},
    {"fail_exploding_spring_no_tstop", case_fail_exploding_spring_no_tstop},
    {"fail_exploding_spring_joint", case_fail_exploding_spring_joint},
    {"fail_nonfinite", case_fail_nonfinite},
    {"fail_rows_kept", case_fail_rows_kept}, {"fail_planar_error_names", case_fail_planar_error_names},
    {"singular_passage_output", case_singular_passage_output},
};

int main(int argc, char **argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: test_stress CASE SCENE_DIR STRESS_SCENE_DIR [KANESIM WORKDIR]\n");
    return 2;
  }
  static char abs_scenes[4096], abs_stress[4096];
  g_scenes = realpath(argv[2], abs_scenes) ? abs_scenes : argv[2];
  g_stress = realpath(argv[3], abs_stress) ? abs_stress : argv[3];
  if (argc >= 6) {
    g_cli = argv[4];
    g_work = argv[5];
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", g_work);
    if (system(cmd)) fprintf(stderr, "cannot make %s\n", g_work);
  }
  for (size_t k = 0; k < sizeof g_cases / sizeof g_cases[0]; k++) {
    if (strcmp(argv[1], g_cases[k].name)) continue;
    g_cases[k].fn();
    if (g_skip && !tu_failures) return 77;
    return tu_result(argv[1]);
  }
  fprintf(stderr, "unknown case '%s'\n", argv[1]);
  return 2;
}
