/* One physical test per joint type with a known answer (issue #3), and the
 * simple-pendulum and spring tests. One program, one subcommand per case:
 *
 *   test_joint_physics CASE        (CASE = the names in the table at the end)
 *
 * Every case builds its scene as JSON text (frames computed here, mostly
 * turned and offset so that the joint axes are not the world axes), runs it
 * through the public API and compares with a closed form or a conserved
 * quantity.
 *
 * Tolerances. Every run uses rtol = 1e-10, atol = 1e-12. IDA keeps the local
 * error of each step below about rtol·|y| + atol, and each run prints its
 * number of steps N (50 to 5600). Two classes of checks follow:
 *   TOL_INT  = 1e-6 relative, for integrated quantities in general
 *              (oscillations, phase, conserved quantities, one run against
 *              another): the global error is at most the sum of the local
 *              errors, N·rtol <= 5.6e-7 for the longest run, when the flow does
 *              not amplify them (none of these runs is chaotic; the
 *              Dzhanibekov run only checks conserved quantities, which the
 *              flow carries unchanged).
 *   TOL_POLY = 1e-7 relative, for motions whose exact solution is a
 *              polynomial of degree <= 2 in t (uniform acceleration, constant
 *              spin): BDF of order >= 2 reproduces those exactly, so only
 *              round-off and the order-1 start-up steps remain (measured
 *              <= 4e-9 relative).
 * Loads are computed at the output state from the acceleration-level system,
 * so they carry the relative error of that state: checked with the class of
 * their run, relative to the weight m·g (moments: m·g times 1 m). Identities
 * at one state (joint coordinates against the body state) are checked to
 * round-off, or where the state is constrained to the constraint residual
 * IDA leaves (~ rtol·|y| + atol). Every check prints its measured error next
 * to its tolerance; a wrong formula (a missing factor, a sign, a wrong axis
 * or inertia) misses by 1e-3 or more. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/exact.h"
#include "base/spatial.h"
#include "testutil.h"

#define RTOL 1e-10
#define ATOL 1e-12
#define G 9.81
#define TOL_INT 1e-6  /* integrated quantities: N·rtol, N <= 5600 steps */
#define TOL_POLY 1e-7 /* exact polynomial-in-t motions: round-off and start-up only */

/* ------------------------------------------------------------------ helpers */

/* Print a measured error against its tolerance and count a failure when it is
 * larger (or not a number). */
static void report(const char *what, double err, double tol) {
  printf("  %-58s err %.3e  tol %.1e\n", what, err, tol);
  CHECK(err <= tol, "%s: error %.3e > tolerance %.1e", what, err, tol);
}

/* A JSON array of n numbers at full precision, in one of 32 rotating buffers
 * (so that several can appear in one strf call). */
static const char *V(int n, const double *v) {
  static char buf[32][256];
  static int next = 0;
  char *b = buf[next];
  next = (next + 1) % 32;
  int o = snprintf(b, 256, "[");
  for (int i = 0; i < n; i++) o += snprintf(b + o, (size_t)(256 - o), "%s%.17g", i ? ", " : "", v[i]);
  snprintf(b + o, (size_t)(256 - o), "]");
  return b;
}

/* Unit quaternion of the rotation whose matrix has columns x, y, z. */
static void quat_from_axes(double q[4], const double x[3], const double y[3], const double z[3]) {
  double R[9] = {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
  ks_mat_to_quat(q, R);
}

/* Quaternion of a rotation by angle about the (not necessarily unit) axis. */
static void quat_axis(double q[4], double ax, double ay, double az, double angle) {
  double a[3] = {ax, ay, az}, n = ks_vec3_norm(a);
  for (int i = 0; i < 3; i++) a[i] /= n;
  ks_quat_from_axis_angle(q, a, angle);
}

/* C = A Bᵀ (3x3, row-major; C aliases neither). */
static void mul_abt(double C[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
}

/* Symmetric 3x3 tensor (row-major) of [Ixx Iyy Izz Ixy Ixz Iyz]. */
static void tensor6(double T[9], const double I[6]) {
  double t[9] = {I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2]};
  memcpy(T, t, sizeof t);
}

/* A run stored row by row: output rows and the maximal state (q, v) at each
 * output time t_k = k dt, k = 0..n-1. */
typedef struct {
  tu_run r;
  int n, ncol, nq, nv;
  double dt;
  double *rows, *q, *v;
} series;

/* Load, compile and run text to t_end with output interval dt, storing every row. */
static int series_run(series *S, const char *text, double rtol, double atol, double t_end, double dt) {
  memset(S, 0, sizeof *S);
  ks_sim_options o = tu_options(rtol, atol);
  if (tu_open(&S->r, text, 0, &o)) return -1;
  int N = (int)lround(t_end / dt);
  S->ncol = S->r.ncol;
  S->nq = S->r.model->nq;
  S->nv = S->r.model->nv;
  S->dt = dt;
  S->rows = malloc(sizeof(double) * (size_t)(N + 1) * (size_t)S->ncol);
  S->q = malloc(sizeof(double) * (size_t)(N + 1) * (size_t)S->nq);
  S->v = malloc(sizeof(double) * (size_t)(N + 1) * (size_t)S->nv);
  if (!S->rows || !S->q || !S->v) abort();
  for (int k = 0; k <= N; k++) {
    if (k > 0 && tu_advance(&S->r, k * dt)) return -1;
    memcpy(S->rows + (size_t)k * S->ncol, S->r.row, sizeof(double) * (size_t)S->ncol);
    memcpy(S->q + (size_t)k * S->nq, ks_sim_q(S->r.sim), sizeof(double) * (size_t)S->nq);
    memcpy(S->v + (size_t)k * S->nv, ks_sim_v(S->r.sim), sizeof(double) * (size_t)S->nv);
    S->n = k + 1;
  }
  ks_sim_stats st;
  ks_sim_get_stats(S->r.sim, &st);
  printf("  (%ld IDA steps to t = %g, rtol %g, atol %g)\n", st.steps, N * dt, rtol, atol);
  return 0;
}

/* Value of column c at row k. */
static double at(const series *S, int k, int c) { return S->rows[(size_t)k * S->ncol + c]; }

/* Column c as a new array of S->n values (col < 0: the name lookup failed). */
static double *column(const series *S, const char *name) {
  int c = tu_col(&S->r, name);
  double *x = malloc(sizeof(double) * (size_t)S->n);
  if (!x) abort();
  for (int k = 0; k < S->n; k++) x[k] = at(S, k, c);
  return x;
}

static void series_free(series *S) {
  tu_close(&S->r);
  free(S->rows);
  free(S->q);
  free(S->v);
  memset(S, 0, sizeof *S);
}

/* Cubic Lagrange interpolant through samples k-1..k+2 of f (equally spaced
 * by h from t0 = 0), evaluated at t; clamped at the ends of the series. */
static double interp(const double *f, int n, double h, int k, double t) {
  int a = k - 1;
  if (a < 0) a = 0;
  if (a + 3 > n - 1) a = n - 4;
  double s = 0;
  for (int i = 0; i < 4; i++) {
    double li = 1, ti = (a + i) * h;
    for (int j = 0; j < 4; j++)
      if (j != i) li *= (t - (a + j) * h) / (ti - (a + j) * h);
    s += li * f[a + i];
  }
  return s;
}

/* Times of the strict sign changes of f (n samples, spacing h), each refined
 * by bisection on the cubic interpolant (error O(h⁴)); up to max of them. */
static int zero_crossings(const double *f, int n, double h, double *tz, int max) {
  int nz = 0;
  for (int k = 1; k + 1 < n && nz < max; k++) {
    if (!((f[k] < 0 && f[k + 1] > 0) || (f[k] > 0 && f[k + 1] < 0))) continue;
    double lo = k * h, hi = (k + 1) * h, flo = f[k];
    for (int it = 0; it < 100; it++) {
      double mid = 0.5 * (lo + hi), fm = interp(f, n, h, k, mid);
      if ((fm < 0) == (flo < 0)) { lo = mid; flo = fm; } else hi = mid;
    }
    tz[nz++] = 0.5 * (lo + hi);
  }
  return nz;
}

/* Largest |a_i - b_i| over 3 components. */
static double diff3(const double a[3], const double b[3]) {
  double e = 0;
  for (int i = 0; i < 3; i++) e = fmax(e, fabs(a[i] - b[i]));
  return e;
}

/* The reaction columns NAME.Fx..Mz of row k into F, M. */
static void load_at(const series *S, int k, const char *joint, double F[3], double M[3]) {
  static const char *lc[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
  for (int i = 0; i < 6; i++) {
    char name[128];
    snprintf(name, sizeof name, "%s.%s", joint, lc[i]);
    double x = at(S, k, tu_col(&S->r, name));
    if (i < 3) F[i] = x; else M[i - 3] = x;
  }
}

/* Mass-centre position NAME.x/y/z of row k. */
static void pos_at(const series *S, int k, const char *body, double x[3]) {
  static const char *ax[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; i++) {
    char name[128];
    snprintf(name, sizeof name, "%s.%s", body, ax[i]);
    x[i] = at(S, k, tu_col(&S->r, name));
  }
}

/* ---------------------------------------------------------------- 1 prismatic */

/* A block on a prismatic joint to ground whose axis runs down an incline of
 * angle α (gravity −y): s = ½ g sinα t², ṡ = g sinα t, s̈ = g sinα, and the
 * load the ground exerts on the block is the normal reaction m g cosα n
 * (n the upward normal of the incline), with the moment about the child
 * frame origin p_C (off the mass centre) (r_cm − p_C) × F, since the block
 * only translates. */
static void case_prismatic_incline(void) {
  const double alpha = 0.5, m = 2.0, T = 2.0, dt = 0.05;
  double d[3] = {cos(alpha), -sin(alpha), 0}, n[3] = {sin(alpha), cos(alpha), 0}, ez[3] = {0, 0, 1};
  double qP[4], qC[4], origin[3] = {0.3, 1.0, -0.2}, sC[3] = {0.1, 0.05, -0.02};
  quat_from_axes(qP, n, ez, d); /* joint frame: x = normal, y = world z, z = down the slope */
  quat_axis(qC, 1, 2, 3, 0.7);  /* the block's joint frame is turned on the block */
  char *scene = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"block\", \"mass\": %.17g, \"inertia\": [0.2, 0.25, 0.3, 0.01, 0, -0.02]}],"
      " \"joints\": [{\"name\": \"slide\", \"type\": \"prismatic\", \"parent\": \"ground\", \"child\": \"block\","
      "   \"parent_frame\": {\"position\": %s, \"rotation\": %s},"
      "   \"child_frame\": {\"position\": %s, \"rotation\": %s}, \"q0\": 0, \"u0\": 0}]}",
      -G, m, V(3, origin), V(4, qP), V(3, sC), V(4, qC));
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  int cq = tu_col(&S.r, "slide.q"), cu = tu_col(&S.r, "slide.u"), ca = tu_col(&S.r, "slide.a");
  double eq = 0, eu = 0, ea = 0, ex = 0, eF = 0, eM = 0;
  for (int k = 0; k < S.n; k++) {
    double t = k * dt, gs = G * sin(alpha);
    eq = fmax(eq, fabs(at(&S, k, cq) - 0.5 * gs * t * t));
    eu = fmax(eu, fabs(at(&S, k, cu) - gs * t));
    ea = fmax(ea, fabs(at(&S, k, ca) - gs));
    /* body: R_body = F_P R_Cᵀ (frames coincide), r_cm = p_C − R_body s_C */
    const double *qb = S.q + (size_t)k * S.nq;
    double Rb[9], off[3], pC[3], x[3], xe[3];
    ks_quat_to_mat(Rb, qb + 3);
    ks_mat3_mulvec(off, Rb, sC);
    for (int i = 0; i < 3; i++) pC[i] = origin[i] + 0.5 * gs * t * t * d[i];
    for (int i = 0; i < 3; i++) xe[i] = pC[i] - off[i];
    pos_at(&S, k, "block", x);
    ex = fmax(ex, diff3(x, xe));
    double F[3], M[3], Fe[3], Me[3], arm[3];
    load_at(&S, k, "slide", F, M);
    ks_vec3_scale(Fe, n, m * G * cos(alpha));
    ks_vec3_scale(arm, off, -1); /* r_cm − p_C */
    ks_vec3_cross(Me, arm, Fe);
    eF = fmax(eF, diff3(F, Fe));
    eM = fmax(eM, diff3(M, Me));
  }
  /* scales: s up to 9.4 m, ṡ up to 9.4 m/s; the motion is quadratic in t, so
   * the BDF error is round-off-sized; loads against m g = 19.6 N */
  report("prismatic: s - g sin(a) t^2/2 [m], |s| <= 9.4", eq, TOL_POLY * 9.4);
  report("prismatic: u - g sin(a) t [m/s]", eu, TOL_POLY * 9.4);
  report("prismatic: a - g sin(a) [m/s^2]", ea, TOL_POLY * G);
  report("prismatic: mass centre position [m]", ex, TOL_POLY * 9.4);
  report("prismatic: reaction F - m g cos(a) n [N]", eF, TOL_POLY * m * G);
  report("prismatic: reaction moment about child frame [N m]", eM, TOL_POLY * m * G);
  series_free(&S);
  free(scene);
}

/* ------------------------------------------------------- 2 spherical (conical) */

/* A uniform rod (length L, pivot at one end, spherical joint to ground) in
 * steady conical motion: the rod at angle β from the downward vertical turns
 * as a rigid body with ω = Ω ŷ. With A, C the transverse and axial inertia
 * about the pivot, the moment balance Ω × (I_O ω) = r_cm × m g gives
 *   Ω² = m g (L/2) / ((A − C) cos β)
 * (A = m L²/3, C = 0 gives the familiar 3 g / (2 L cos β)). The mass-centre
 * height stays −(L/2) cos β, its azimuth turns at Ω, the joint rates
 * (ω in child-frame axes) stay constant, and the pivot load is
 * m (a_cm − g) with a_cm = −Ω² (horizontal part of r_cm). */
static void case_spherical_conical(void) {
  const double L = 1.2, m = 1.5, beta = 0.6, Ia = 1e-3, It = m * L * L / 12;
  const double A = It + m * L * L / 4, C = Ia;
  const double Om = sqrt(m * G * (L / 2) / ((A - C) * cos(beta)));
  const double period = 2 * KS_PI / Om, T = 3 * period, dt = period / 200;
  double q0[4], R0[9], u0[3], wy[3] = {0, Om, 0};
  quat_axis(q0, 0, 0, 1, beta - KS_PI / 2); /* body x (the rod) to (sin β, −cos β, 0) */
  ks_quat_to_mat(R0, q0);
  ks_mat3_tmulvec(u0, R0, wy);
  double inertia[3] = {Ia, It, It};
  char *scene = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"rod\", \"mass\": %.17g, \"inertia\": %s}],"
      " \"joints\": [{\"name\": \"ball\", \"type\": \"spherical\", \"parent\": \"ground\", \"child\": \"rod\","
      "   \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [%.17g, 0, 0]},"
      "   \"q0\": %s, \"u0\": %s}]}",
      -G, m, V(3, inertia), -L / 2, V(4, q0), V(3, u0));
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  double ey = 0, exz = 0, eu = 0, ea = 0, eF = 0;
  int cu[3] = {tu_col(&S.r, "ball.u1"), tu_col(&S.r, "ball.u2"), tu_col(&S.r, "ball.u3")};
  int ca[3] = {tu_col(&S.r, "ball.a1"), tu_col(&S.r, "ball.a2"), tu_col(&S.r, "ball.a3")};
  for (int k = 0; k < S.n; k++) {
    double t = k * dt, x[3], ph = Om * t, rr = 0.5 * L * sin(beta);
    pos_at(&S, k, "rod", x);
    ey = fmax(ey, fabs(x[1] + 0.5 * L * cos(beta)));
    exz = fmax(exz, fmax(fabs(x[0] - rr * cos(ph)), fabs(x[2] + rr * sin(ph))));
    for (int i = 0; i < 3; i++) eu = fmax(eu, fabs(at(&S, k, cu[i]) - u0[i]));
    for (int i = 0; i < 3; i++) ea = fmax(ea, fabs(at(&S, k, ca[i])));
    double F[3], M[3], Fe[3] = {-m * Om * Om * x[0], m * G, -m * Om * Om * x[2]};
    load_at(&S, k, "ball", F, M);
    eF = fmax(eF, diff3(F, Fe));
  }
  /* scales: L = 1.2 m, Ω = 4.2 rad/s, over three turns */
  report("spherical: mass-centre height + (L/2) cos(b) [m]", ey, TOL_INT * L);
  report("spherical: azimuth at Omega t (x, z of mass centre) [m]", exz, TOL_INT * L);
  report("spherical: joint rates constant [rad/s]", eu, TOL_INT * Om);
  report("spherical: joint accelerations zero [rad/s^2]", ea, TOL_INT * Om * Om);
  report("spherical: pivot load m (a_cm - g) [N]", eF, TOL_INT * m * G);
  series_free(&S);
  free(scene);
}

/* ------------------------------------------------------------- 3 free joint */

/* Torque-free body (inertia 1, 2, 3) on a free joint, no gravity, spinning at
 * |ω| = 2 rad/s mostly about body axis `axis` (1: intermediate, 2: major)
 * with a 1e-3 perturbation on the other axes. Checks: world angular momentum
 * R I ω and kinetic energy constant, the mass centre moving uniformly, the
 * free joint's coordinates equal to the body state; returns through *dotmin
 * the smallest value over the run of (body axis `axis` in world) · Ĥ. */
static void free_body_run(int axis, const char *tag, double *dotmin) {
  const double m = 1.3, T = 20.0, dt = 0.01, I[3] = {1, 2, 3};
  double v0[3] = {0.2, -0.1, 0.3}, w0[3] = {1e-3, 1e-3, 1e-3};
  w0[axis] = 2.0;
  double u0[6] = {v0[0], v0[1], v0[2], w0[0], w0[1], w0[2]};
  char *scene = tu_strf(
      "{\"bodies\": [{\"name\": \"box\", \"mass\": %.17g, \"inertia\": %s}],"
      " \"joints\": [{\"name\": \"float\", \"type\": \"free\", \"parent\": \"ground\", \"child\": \"box\","
      "   \"q0\": [0, 0, 0, 1, 0, 0, 0], \"u0\": %s}]}",
      m, V(3, I), V(6, u0));
  series S;
  *dotmin = 1;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  double H0[3] = {I[0] * w0[0], I[1] * w0[1], I[2] * w0[2]}, nH = ks_vec3_norm(H0), Hhat[3];
  double E0 = 0.5 * (I[0] * w0[0] * w0[0] + I[1] * w0[1] * w0[1] + I[2] * w0[2] * w0[2]) +
              0.5 * m * ks_vec3_dot(v0, v0);
  ks_vec3_scale(Hhat, H0, 1 / nH);
  double eH = 0, eE = 0, ex = 0, ejq = 0, eju = 0;
  int cq[7], cu[6];
  for (int i = 0; i < 7; i++) {
    char nm[32];
    snprintf(nm, sizeof nm, "float.q%d", i + 1);
    cq[i] = tu_col(&S.r, nm);
    if (i < 6) {
      snprintf(nm, sizeof nm, "float.u%d", i + 1);
      cu[i] = tu_col(&S.r, nm);
    }
  }
  for (int k = 0; k < S.n; k++) {
    double t = k * dt;
    const double *q = S.q + (size_t)k * S.nq, *v = S.v + (size_t)k * S.nv;
    double R[9], Iw[3] = {I[0] * v[3], I[1] * v[4], I[2] * v[5]}, H[3];
    ks_quat_to_mat(R, q + 3);
    ks_mat3_mulvec(H, R, Iw);
    eH = fmax(eH, diff3(H, H0));
    double E = 0.5 * (Iw[0] * v[3] + Iw[1] * v[4] + Iw[2] * v[5]) + 0.5 * m * ks_vec3_dot(v, v);
    eE = fmax(eE, fabs(E - E0));
    double xe[3] = {v0[0] * t, v0[1] * t, v0[2] * t}, x[3];
    pos_at(&S, k, "box", x);
    ex = fmax(ex, diff3(x, xe));
    /* joint coordinates: position, quaternion (sign-free), rates */
    double dq = 0, dqn = 0;
    for (int i = 0; i < 3; i++) ejq = fmax(ejq, fabs(at(&S, k, cq[i]) - q[i]));
    double qn[4];
    memcpy(qn, q + 3, sizeof qn);
    ks_quat_normalize(qn); /* the state's quaternion is unit only to the tolerance */
    for (int i = 0; i < 4; i++) {
      dq = fmax(dq, fabs(at(&S, k, cq[3 + i]) - qn[i]));
      dqn = fmax(dqn, fabs(at(&S, k, cq[3 + i]) + qn[i]));
    }
    ejq = fmax(ejq, fmin(dq, dqn));
    for (int i = 0; i < 6; i++) eju = fmax(eju, fabs(at(&S, k, cu[i]) - v[i]));
    double bx[3] = {R[axis], R[3 + axis], R[6 + axis]};
    *dotmin = fmin(*dotmin, ks_vec3_dot(bx, Hhat));
  }
  char what[128];
  /* scales: |H| = 4 or 6 N m s, E = 4 or 6 J; the linear motion is exact for BDF */
  snprintf(what, sizeof what, "free (%s): world angular momentum [N m s]", tag);
  report(what, eH / nH, TOL_INT);
  snprintf(what, sizeof what, "free (%s): kinetic energy / E0", tag);
  report(what, eE / E0, TOL_INT);
  snprintf(what, sizeof what, "free (%s): mass centre x = v0 t [m]", tag);
  report(what, ex, TOL_POLY * ks_vec3_norm(v0) * T);
  snprintf(what, sizeof what, "free (%s): joint q = body pose (round-off)", tag);
  report(what, ejq, 1e-12 * (1 + ks_vec3_norm(v0) * T));
  snprintf(what, sizeof what, "free (%s): joint u = body v, omega (round-off)", tag);
  report(what, eju, 1e-12 * 2);
  series_free(&S);
  free(scene);
}

/* Torque-free body: conservation, and the intermediate-axis (Dzhanibekov)
 * flip: spun about the intermediate axis with a 1e-3 perturbation the axis
 * grows away at rate Ω sqrt((I2−I1)(I3−I2)/(I1 I3)) = 1.15 /s and reverses in
 * world within ~7 s, so over 20 s (body y · Ĥ) reaches below −0.99; spun
 * about the major axis it only nutates by ~1e-3 rad, (body z · Ĥ) > 0.9999. */
static void case_free_torque_free(void) {
  double dmin_mid, dmin_major;
  free_body_run(1, "intermediate axis", &dmin_mid);
  free_body_run(2, "major axis", &dmin_major);
  printf("  free: min (body y . H) intermediate = %.6f, min (body z . H) major = %.9f\n", dmin_mid,
         dmin_major);
  CHECK(dmin_mid < -0.99, "intermediate axis did not flip: min dot %.6f", dmin_mid);
  CHECK(dmin_major > 0.9999, "major axis not stable: min dot %.9f", dmin_major);
}

/* ------------------------------------------------------------ 4 fixed joint */

/* Two bodies welded by a fixed joint (frames turned and offset on both),
 * the pair pinned to ground by a revolute, against one body with the
 * combined mass, mass centre and inertia (parallel-axis theorem, B's tensor
 * turned into A's axes) on the same pin: the pin angles agree. The weld load
 * on B is checked against Newton-Euler for B in its known planar motion
 * (θ, θ̇, θ̈ from the pin columns): F = m_B (a_B − g),
 * M about the weld's B-frame origin = I_B,w α + ω × I_B,w ω − (p_C − r_B) × F. */
static void case_fixed_weld(void) {
  const double mA = 1.0, mB = 0.7, T = 3.0, dt = 0.01, th0 = 1.0;
  double IA6[6] = {1e-4, 1.0 / 12, 1.0 / 12, 0, 0, 0}, IB6[6] = {0.02, 0.03, 0.04, 0.001, -0.002, 0.003};
  double sA[3] = {0.5, 0.1, 0.05}, sB[3] = {-0.1, 0.02, -0.03}, pin[3] = {-0.5, 0, 0};
  double qp[4], qc[4], qdown[4], Rp[9], Rc[9], RAB[9], IA[9], IB[9];
  quat_axis(qp, 0, 0, 1, 0.3);
  quat_axis(qc, 1, 1, 0, 0.4);
  quat_axis(qdown, 0, 0, 1, -KS_PI / 2);
  ks_quat_to_mat(Rp, qp);
  ks_quat_to_mat(Rc, qc);
  tensor6(IA, IA6);
  tensor6(IB, IB6);
  /* R_AB (B axes -> A axes) = Rp Rcᵀ; B's mass centre in A axes cB = sA − R_AB sB */
  mul_abt(RAB, Rp, Rc);
  double cB[3], t3[3], c[3], Ic[9];
  ks_mat3_mulvec(t3, RAB, sB);
  ks_vec3_sub(cB, sA, t3);
  double mt = mA + mB;
  ks_vec3_scale(c, cB, mB / mt);
  /* I = IA + mA(|c|²1 − c cᵀ) + R_AB IB R_ABᵀ + mB(|e|²1 − e eᵀ), e = cB − c */
  double IBA[9], tmp[9], e[3];
  ks_mat3_mul(tmp, RAB, IB);
  mul_abt(IBA, tmp, RAB);
  ks_vec3_sub(e, cB, c);
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 3; k++) {
      double dA = (i == k) * ks_vec3_dot(c, c) - c[i] * c[k];
      double dB = (i == k) * ks_vec3_dot(e, e) - e[i] * e[k];
      Ic[3 * i + k] = IA[3 * i + k] + mA * dA + IBA[3 * i + k] + mB * dB;
    }
  double Ic6[6] = {Ic[0], Ic[4], Ic[8], Ic[1], Ic[2], Ic[5]}, pinc[3];
  ks_vec3_sub(pinc, pin, c);
  char *two = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"A\", \"mass\": %.17g, \"inertia\": %s},"
      "              {\"name\": \"B\", \"mass\": %.17g, \"inertia\": %s}],"
      " \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"A\","
      "   \"parent_frame\": {\"position\": [0, 0, 0], \"rotation\": %s},"
      "   \"child_frame\": {\"position\": %s}, \"q0\": %.17g, \"u0\": 0},"
      "  {\"name\": \"weld\", \"type\": \"fixed\", \"parent\": \"A\", \"child\": \"B\","
      "   \"parent_frame\": {\"position\": %s, \"rotation\": %s},"
      "   \"child_frame\": {\"position\": %s, \"rotation\": %s}}]}",
      -G, mA, V(6, IA6), mB, V(6, IB6), V(4, qdown), V(3, pin), th0, V(3, sA), V(4, qp), V(3, sB),
      V(4, qc));
  char *one = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"AB\", \"mass\": %.17g, \"inertia\": %s}],"
      " \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"AB\","
      "   \"parent_frame\": {\"position\": [0, 0, 0], \"rotation\": %s},"
      "   \"child_frame\": {\"position\": %s}, \"q0\": %.17g, \"u0\": 0}]}",
      -G, mt, V(6, Ic6), V(4, qdown), V(3, pinc), th0);
  series S2 = {0}, S1 = {0};
  int rc = series_run(&S2, two, RTOL, ATOL, T, dt);
  if (!rc) rc = series_run(&S1, one, RTOL, ATOL, T, dt);
  if (rc) {
    series_free(&S2);
    series_free(&S1);
    free(two);
    free(one);
    return;
  }
  int q2 = tu_col(&S2.r, "pin.q"), u2 = tu_col(&S2.r, "pin.u"), a2 = tu_col(&S2.r, "pin.a");
  int q1 = tu_col(&S1.r, "pin.q"), u1 = tu_col(&S1.r, "pin.u");
  double eq = 0, eu = 0, eF = 0, eM = 0, ec = 0;
  for (int k = 0; k < S2.n; k++) {
    eq = fmax(eq, fabs(at(&S2, k, q2) - at(&S1, k, q1)));
    eu = fmax(eu, fabs(at(&S2, k, u2) - at(&S1, k, u1)));
    /* combined mass centre */
    double xa[3], xb[3], x1[3], xc[3];
    pos_at(&S2, k, "A", xa);
    pos_at(&S2, k, "B", xb);
    pos_at(&S1, k, "AB", x1);
    for (int i = 0; i < 3; i++) xc[i] = (mA * xa[i] + mB * xb[i]) / mt;
    ec = fmax(ec, diff3(xc, x1));
    /* Newton-Euler for B: rotation about world z through the pin at the origin */
    double th = at(&S2, k, q2), w = at(&S2, k, u2), al = at(&S2, k, a2);
    double wv[3] = {0, 0, w}, av[3] = {0, 0, al}, aB[3], t1[3], t2[3];
    ks_vec3_cross(t1, av, xb);
    ks_vec3_cross(t2, wv, xb);
    ks_vec3_cross(aB, wv, t2);
    ks_vec3_add(aB, aB, t1);
    double Fe[3] = {mB * aB[0], mB * (aB[1] + G), mB * aB[2]};
    double RA[9], RB[9], IBw[9], tt[9];
    double qa[4];
    quat_axis(qa, 0, 0, 1, th);
    double qA[4];
    ks_quat_mul(qA, qdown, qa); /* A's rotation: frame on ground turned by θ, pin child frame identity */
    ks_quat_to_mat(RA, qA);
    ks_mat3_mul(RB, RA, RAB);
    ks_mat3_mul(tt, RB, IB);
    mul_abt(IBw, tt, RB);
    double Ia[3], Iw[3], gyr[3], Mcm[3], pC[3], arm[3], Me[3], F[3], M[3];
    ks_mat3_mulvec(Ia, IBw, av);
    ks_mat3_mulvec(Iw, IBw, wv);
    ks_vec3_cross(gyr, wv, Iw);
    ks_vec3_add(Mcm, Ia, gyr);
    ks_mat3_mulvec(t1, RB, sB);
    ks_vec3_add(pC, xb, t1);
    ks_vec3_sub(arm, pC, xb);
    ks_vec3_cross(t2, arm, Fe);
    ks_vec3_sub(Me, Mcm, t2);
    load_at(&S2, k, "weld", F, M);
    eF = fmax(eF, diff3(F, Fe));
    eM = fmax(eM, diff3(M, Me));
  }
  /* scales: amplitude 1 rad, rates up to ~4 rad/s, loads against m_B g = 6.9 N (moments ×1 m) */
  report("fixed: pin angle two bodies vs combined body [rad]", eq, TOL_INT);
  report("fixed: pin rate two bodies vs combined body [rad/s]", eu, TOL_INT * 4);
  report("fixed: combined mass centre [m]", ec, TOL_INT);
  report("fixed: weld load F = m_B (a_B - g) [N]", eF, TOL_INT * mB * G);
  report("fixed: weld moment (Newton-Euler for B) [N m]", eM, TOL_INT * mB * G);
  series_free(&S2);
  series_free(&S1);
  free(two);
  free(one);
}

/* ----------------------------------------------------- 5 driven joint torque */

/* A rod (1 kg, 1 m) pinned at its end, gravity on, driven by a constant
 * joint torque τ = 3 N m from rest at θ0 = 0.5. The work ∫ τ u dt by the
 * trapezoid rule over the dense rows (h = 1e-3) equals the change of kinetic
 * plus potential energy within the quadrature error, estimated from the data
 * by Euler-Maclaurin as (h²/12) τ Σ|a_{k+1} − a_k| (+ the integration
 * tolerance); and exactly W = τ (q − q0). */
static void case_torque_work(void) {
  const double tau = 3.0, T = 3.0, dt = 1e-3, L = 1.0, m = 1.0;
  double qdown[4];
  quat_axis(qdown, 0, 0, 1, -KS_PI / 2);
  char *scene = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"rod\", \"mass\": %.17g, \"inertia\": [1e-4, %.17g, %.17g]}],"
      " \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod\","
      "   \"parent_frame\": {\"position\": [0.1, 0.2, 0.3], \"rotation\": %s},"
      "   \"child_frame\": {\"position\": [%.17g, 0, 0]}, \"q0\": 0.5, \"u0\": 0}],"
      " \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"pin\", \"value\": %.17g}]}",
      -G, m, m * L * L / 12, m * L * L / 12, V(4, qdown), -L / 2, tau);
  ks_sim_options o = tu_options(RTOL, ATOL);
  tu_run r;
  if (tu_open(&r, scene, 0, &o)) { free(scene); return; }
  int cq = tu_col(&r, "pin.q"), cu = tu_col(&r, "pin.u"), ca = tu_col(&r, "pin.a");
  double K0, P0, q0 = r.row[cq], uprev = r.row[cu], aprev = r.row[ca];
  ks_sim_energy(r.sim, &K0, &P0);
  double W = 0, quad = 0, ew = 0, ewq = 0, Escale = m * G * L;
  int N = (int)lround(T / dt);
  for (int k = 1; k <= N; k++) {
    if (tu_advance(&r, k * dt)) break;
    double u = r.row[cu], a = r.row[ca], K, P;
    ks_sim_energy(r.sim, &K, &P);
    W += 0.5 * dt * tau * (u + uprev);
    quad += dt * dt / 12 * tau * fabs(a - aprev);
    double dE = K + P - K0 - P0;
    ew = fmax(ew, fabs(W - dE) - quad);
    ewq = fmax(ewq, fabs(tau * (r.row[cq] - q0) - dE));
    uprev = u;
    aprev = a;
  }
  printf("  torque: trapezoid quadrature bound at the end %.3e J\n", quad);
  /* energy scale m g L = 9.81 J */
  report("torque: |trapezoid W - dE| beyond quadrature bound [J]", fmax(ew, 0), TOL_INT * Escale);
  report("torque: tau (q - q0) - dE [J]", ewq, TOL_INT * Escale);
  tu_close(&r);
  free(scene);
}

/* A free rotor: a body on a revolute through its mass centre, the axis
 * inclined and not a principal axis of the body, no gravity, constant
 * torque τ: u = τ t / I_n, q = τ t² / (2 I_n), I_n = n·I n (the constraint
 * takes the rest of the gyroscopic moment). */
static void case_torque_rotor(void) {
  const double tau = 0.5, T = 2.0, dt = 0.01;
  double I6[6] = {0.3, 0.2, 0.25, 0.02, -0.03, 0.01}, Ib[9], qP[4], qC[4], Rc[9], nb[3], In[3];
  quat_axis(qP, 1, -1, 2, 0.9);
  quat_axis(qC, 2, 1, -1, 0.6);
  tensor6(Ib, I6);
  ks_quat_to_mat(Rc, qC);
  nb[0] = Rc[2]; nb[1] = Rc[5]; nb[2] = Rc[8]; /* joint axis in body axes: child frame z */
  ks_mat3_mulvec(In, Ib, nb);
  double Inn = ks_vec3_dot(nb, In);
  char *scene = tu_strf(
      "{\"bodies\": [{\"name\": \"rotor\", \"mass\": 2.0, \"inertia\": %s}],"
      " \"joints\": [{\"name\": \"axle\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rotor\","
      "   \"parent_frame\": {\"position\": [1, 2, 3], \"rotation\": %s},"
      "   \"child_frame\": {\"position\": [0, 0, 0], \"rotation\": %s}, \"q0\": 0, \"u0\": 0}],"
      " \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"axle\", \"value\": %.17g}]}",
      V(6, I6), V(4, qP), V(4, qC), tau);
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  int cq = tu_col(&S.r, "axle.q"), cu = tu_col(&S.r, "axle.u"), ca = tu_col(&S.r, "axle.a");
  double eq = 0, eu = 0, ea = 0;
  for (int k = 0; k < S.n; k++) {
    double t = k * dt;
    eq = fmax(eq, fabs(at(&S, k, cq) - 0.5 * tau * t * t / Inn));
    eu = fmax(eu, fabs(at(&S, k, cu) - tau * t / Inn));
    ea = fmax(ea, fabs(at(&S, k, ca) - tau / Inn));
  }
  double umax = tau * T / Inn;
  report("torque rotor: q - tau t^2/(2 I_n) [rad]", eq, TOL_POLY * 0.5 * umax * T);
  report("torque rotor: u - tau t / I_n [rad/s]", eu, TOL_POLY * umax);
  report("torque rotor: a - tau / I_n [rad/s^2]", ea, TOL_POLY * tau / Inn);
  series_free(&S);
  free(scene);
}

/* A bead on a prismatic joint along a radius of a disk that a constant joint
 * torque τ spins up from rest about a vertical axle (no gravity): the
 * prismatic joint's parent moves, so its rates carry the ω_P × d terms. The
 * bead is flung outwards; about the axle the angular momentum
 * (I_disk + I_bead + m s²) θ̇ = τ t and the energy
 * ½ (I_disk + I_bead + m s²) θ̇² + ½ m ṡ² = τ θ (s, ṡ: the prismatic
 * coordinate and rate; the bead's frame is at its mass centre). */
static void case_prismatic_on_rotor(void) {
  const double tau = 0.8, Id = 2.0, Ib = 0.01, mb = 0.5, s0 = 0.2, T = 3.0, dt = 0.01;
  double qx[4];
  quat_axis(qx, 0, 1, 0, KS_PI / 2); /* the slide's z along the disk's x */
  char *scene = tu_strf(
      "{\"bodies\": [{\"name\": \"disk\", \"mass\": 3.0, \"inertia\": [1.0, 1.0, %.17g]},"
      "              {\"name\": \"bead\", \"mass\": %.17g, \"inertia\": [%.17g, %.17g, %.17g]}],"
      " \"joints\": [{\"name\": \"axle\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"disk\","
      "   \"parent_frame\": {\"position\": [0.1, -0.2, 0.3]}, \"q0\": 0.4, \"u0\": 0},"
      "  {\"name\": \"slide\", \"type\": \"prismatic\", \"parent\": \"disk\", \"child\": \"bead\","
      "   \"parent_frame\": {\"rotation\": %s}, \"child_frame\": {\"rotation\": %s},"
      "   \"q0\": %.17g, \"u0\": 0}],"
      " \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"axle\", \"value\": %.17g}]}",
      Id, mb, Ib, Ib, Ib, V(4, qx), V(4, qx), s0, tau);
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  int cth = tu_col(&S.r, "axle.q"), cw = tu_col(&S.r, "axle.u"), cs = tu_col(&S.r, "slide.q"),
      csd = tu_col(&S.r, "slide.u");
  double eH = 0, eE = 0, Hmax = tau * T, Emax = 0;
  for (int k = 0; k < S.n; k++) {
    double t = k * dt, th = at(&S, k, cth), w = at(&S, k, cw), s = at(&S, k, cs), sd = at(&S, k, csd);
    double Iz = Id + Ib + mb * s * s;
    eH = fmax(eH, fabs(Iz * w - tau * t));
    eE = fmax(eE, fabs(0.5 * Iz * w * w + 0.5 * mb * sd * sd - tau * (th - 0.4)));
    Emax = fmax(Emax, tau * (th - 0.4));
  }
  printf("  bead on rotor: s(T) = %.6f m, theta(T) - theta0 = %.6f rad\n", at(&S, S.n - 1, cs),
         at(&S, S.n - 1, cth) - 0.4);
  report("bead on rotor: angular momentum = tau t [N m s]", eH, TOL_INT * Hmax);
  report("bead on rotor: energy = tau (theta - theta0) [J]", eE, TOL_INT * Emax);
  series_free(&S);
  free(scene);
}

/* ----------------------------------------------------------- 6 universal */

/* A box hanging from a universal joint (frames turned on both sides), gravity
 * on, started with both coordinates and rates nonzero: a 2-DOF motion.
 * Checks: energy conserved; the body pose equals F_P Rz(q1) Rx(q2) R_Cᵀ and its
 * world angular velocity F_P (u1 ẑ + u2 Rz(q1) x̂) (the coordinates and rates
 * read back consistently); u = dq/dt and a = du/dt against five-point
 * differences of the dense rows (h = 1e-3, truncation h⁴/30·|f⁽⁵⁾| ~ 1e-11,
 * noise 1.5·(step-to-step jumps of the interpolant ~1e-9)/h ~ 1e-6). */
static void case_universal_energy(void) {
  const double m = 1.2, T = 4.0, dt = 1e-3;
  double I6[6] = {0.05, 0.03, 0.04, 0.002, 0, -0.001}, qP[4], qC[4], sC[3] = {0.1, 0.4, -0.05};
  double q0[2] = {0.9, -0.7}, u0[2] = {0, 0};
  quat_axis(qP, 1, 0.2, 0, 0.5);
  quat_axis(qC, 0, 1, 1, 0.3);
  char *scene = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"box\", \"mass\": %.17g, \"inertia\": %s}],"
      " \"joints\": [{\"name\": \"hooke\", \"type\": \"universal\", \"parent\": \"ground\", \"child\": \"box\","
      "   \"parent_frame\": {\"position\": [0, 0.5, 0], \"rotation\": %s},"
      "   \"child_frame\": {\"position\": %s, \"rotation\": %s}, \"q0\": %s, \"u0\": %s}]}",
      -G, m, V(6, I6), V(4, qP), V(3, sC), V(4, qC), V(2, q0), V(2, u0));
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  int cq[2] = {tu_col(&S.r, "hooke.q1"), tu_col(&S.r, "hooke.q2")};
  int cu[2] = {tu_col(&S.r, "hooke.u1"), tu_col(&S.r, "hooke.u2")};
  int ca[2] = {tu_col(&S.r, "hooke.a1"), tu_col(&S.r, "hooke.a2")};
  double FP[9], Rc[9], E0 = 0, eE = 0, eR = 0, ew = 0, edq = 0, edu = 0, Iw[9];
  ks_quat_to_mat(FP, qP);
  ks_quat_to_mat(Rc, qC);
  tensor6(Iw, I6);
  for (int k = 0; k < S.n; k++) {
    const double *q = S.q + (size_t)k * S.nq, *v = S.v + (size_t)k * S.nv;
    double Ib[3], E;
    ks_mat3_mulvec(Ib, Iw, v + 3);
    E = 0.5 * m * ks_vec3_dot(v, v) + 0.5 * ks_vec3_dot(v + 3, Ib) + m * G * q[1];
    if (k == 0) E0 = E;
    eE = fmax(eE, fabs(E - E0));
    double q1 = at(&S, k, cq[0]), q2 = at(&S, k, cq[1]), u1 = at(&S, k, cu[0]), u2 = at(&S, k, cu[1]);
    double Rzq[9] = {cos(q1), -sin(q1), 0, sin(q1), cos(q1), 0, 0, 0, 1};
    double Rxq[9] = {1, 0, 0, 0, cos(q2), -sin(q2), 0, sin(q2), cos(q2)};
    double A1[9], A2[9], Rexp[9], Rb[9];
    ks_mat3_mul(A1, FP, Rzq);
    ks_mat3_mul(A2, A1, Rxq);
    mul_abt(Rexp, A2, Rc);
    ks_quat_to_mat(Rb, q + 3);
    for (int i = 0; i < 9; i++) eR = fmax(eR, fabs(Rb[i] - Rexp[i]));
    double wrel[3] = {u2 * cos(q1), u2 * sin(q1), u1}, wexp[3], wb[3];
    ks_mat3_mulvec(wexp, FP, wrel);
    ks_mat3_mulvec(wb, Rb, v + 3);
    ew = fmax(ew, diff3(wb, wexp));
    if (k >= 2 && k + 2 < S.n)
      for (int i = 0; i < 2; i++) {
        double dq = (at(&S, k - 2, cq[i]) - 8 * at(&S, k - 1, cq[i]) + 8 * at(&S, k + 1, cq[i]) -
                     at(&S, k + 2, cq[i])) / (12 * dt);
        double du = (at(&S, k - 2, cu[i]) - 8 * at(&S, k - 1, cu[i]) + 8 * at(&S, k + 1, cu[i]) -
                     at(&S, k + 2, cu[i])) / (12 * dt);
        edq = fmax(edq, fabs(dq - at(&S, k, cu[i])));
        edu = fmax(edu, fabs(du - at(&S, k, ca[i])));
      }
  }
  /* scales: energy m g L ~ 5 J; rates ~ 5 rad/s, accelerations ~ 50 rad/s² */
  report("universal: energy drift [J]", eE, TOL_INT * m * G * 0.5);
  report("universal: body R = F_P Rz(q1) Rx(q2) R_C^T", eR, 1e-10);
  report("universal: body omega from (q, u) [rad/s]", ew, 1e-9);
  report("universal: u - dq/dt (five-point) [rad/s]", edq, 1e-5);
  report("universal: a - du/dt (five-point) [rad/s^2]", edu, 1e-4);
  series_free(&S);
  free(scene);
}

/* The universal joint swinging about its first axis only (q2 = u2 = 0, the
 * first axis horizontal and a principal axis of the body about the pivot, so
 * nothing drives q2) against a revolute pendulum of the same body: q1 follows
 * the revolute angle, q2 stays zero. */
static void case_universal_vs_revolute(void) {
  const double T = 3.0, dt = 0.01;
  double qdown[4];
  quat_axis(qdown, 0, 0, 1, -KS_PI / 2);
  const char *body = "{\"name\": \"rod\", \"mass\": 1.0, \"inertia\": [0.001, 0.08, 0.08]}";
  char *uni = tu_strf(
      "{\"gravity\": [0, %.17g, 0], \"bodies\": [%s],"
      " \"joints\": [{\"name\": \"j\", \"type\": \"universal\", \"parent\": \"ground\", \"child\": \"rod\","
      "   \"parent_frame\": {\"rotation\": %s}, \"child_frame\": {\"position\": [-0.5, 0, 0]},"
      "   \"q0\": [1.2, 0], \"u0\": [0, 0]}]}",
      -G, body, V(4, qdown));
  char *rev = tu_strf(
      "{\"gravity\": [0, %.17g, 0], \"bodies\": [%s],"
      " \"joints\": [{\"name\": \"j\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod\","
      "   \"parent_frame\": {\"rotation\": %s}, \"child_frame\": {\"position\": [-0.5, 0, 0]},"
      "   \"q0\": 1.2, \"u0\": 0}]}",
      -G, body, V(4, qdown));
  series U = {0}, R = {0};
  int rc = series_run(&U, uni, RTOL, ATOL, T, dt);
  if (!rc) rc = series_run(&R, rev, RTOL, ATOL, T, dt);
  if (rc) {
    series_free(&U);
    series_free(&R);
    free(uni);
    free(rev);
    return;
  }
  int u1 = tu_col(&U.r, "j.q1"), u2 = tu_col(&U.r, "j.q2"), rq = tu_col(&R.r, "j.q");
  double e1 = 0, e2 = 0;
  for (int k = 0; k < U.n; k++) {
    e1 = fmax(e1, fabs(at(&U, k, u1) - at(&R, k, rq)));
    e2 = fmax(e2, fabs(at(&U, k, u2)));
  }
  report("universal vs revolute: q1 - q [rad]", e1, TOL_INT);
  report("universal vs revolute: q2 stays 0 [rad]", e2, TOL_INT);
  series_free(&U);
  series_free(&R);
  free(uni);
  free(rev);
}

/* --------------------------------------------------------- 7 cylindrical */

/* A spool symmetric about its cylindrical joint's axis, the axis vertical
 * (world z, gravity −z), the child frame on the axis but off the mass centre,
 * spun at ω0 and dropped: translation and rotation decouple, s = −½ g t²,
 * φ = ω0 t, u = (−g t, ω0), a = (−g, 0); the joint carries no load (free fall,
 * spin about a symmetry axis needs no moment). The axis is world-aligned on
 * purpose: with an inclined axis a spinning start trips the multiplier
 * tolerance problem of the integrator at t = 0 (see the report of issue #3). */
static void case_cylindrical(void) {
  const double m = 1.5, w0 = 7.0, T = 2.0, dt = 0.01, zc = 0.2;
  char *scene = tu_strf(
      "{\"gravity\": [0, 0, %.17g],"
      " \"bodies\": [{\"name\": \"spool\", \"mass\": %.17g, \"inertia\": [0.2, 0.2, 0.1]}],"
      " \"joints\": [{\"name\": \"cyl\", \"type\": \"cylindrical\", \"parent\": \"ground\", \"child\": \"spool\","
      "   \"parent_frame\": {\"position\": [0.5, -0.3, 3]}, \"child_frame\": {\"position\": [0, 0, %.17g]},"
      "   \"q0\": [0, 0], \"u0\": [0, %.17g]}]}",
      -G, m, zc, w0);
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  int cq[2] = {tu_col(&S.r, "cyl.q1"), tu_col(&S.r, "cyl.q2")};
  int cu[2] = {tu_col(&S.r, "cyl.u1"), tu_col(&S.r, "cyl.u2")};
  int ca[2] = {tu_col(&S.r, "cyl.a1"), tu_col(&S.r, "cyl.a2")};
  double es = 0, ephi = 0, eu = 0, ea = 0, ex = 0, eF = 0, eM = 0;
  for (int k = 0; k < S.n; k++) {
    double t = k * dt, x[3], F[3], M[3], zero[3] = {0, 0, 0};
    es = fmax(es, fabs(at(&S, k, cq[0]) + 0.5 * G * t * t));
    ephi = fmax(ephi, fabs(at(&S, k, cq[1]) - w0 * t));
    eu = fmax(eu, fmax(fabs(at(&S, k, cu[0]) + G * t), fabs(at(&S, k, cu[1]) - w0)));
    ea = fmax(ea, fmax(fabs(at(&S, k, ca[0]) + G), fabs(at(&S, k, ca[1]))));
    pos_at(&S, k, "spool", x);
    double xe[3] = {0.5, -0.3, 3 - zc - 0.5 * G * t * t};
    ex = fmax(ex, diff3(x, xe));
    load_at(&S, k, "cyl", F, M);
    eF = fmax(eF, diff3(F, zero));
    eM = fmax(eM, diff3(M, zero));
  }
  /* scales: s up to 19.6 m, φ up to 14 rad, rates up to 19.6, loads m g = 14.7 N */
  report("cylindrical: s + g t^2/2 [m]", es, TOL_POLY * 19.6);
  report("cylindrical: phi - w0 t [rad]", ephi, TOL_POLY * 14);
  report("cylindrical: rates [m/s, rad/s]", eu, TOL_POLY * 19.6);
  report("cylindrical: accelerations [m/s^2, rad/s^2]", ea, TOL_POLY * G);
  report("cylindrical: mass centre [m]", ex, TOL_POLY * 19.6);
  report("cylindrical: load force = 0 [N]", eF, TOL_POLY * m * G);
  report("cylindrical: load moment = 0 [N m]", eM, TOL_POLY * m * G);
  series_free(&S);
  free(scene);
}

/* ------------------------------------------------------------- 8 planar */

/* A body on a planar joint to ground, the plane vertical (its normal world z,
 * its x axis turned by γ in the plane), gravity in the plane, started with
 * (x, y, φ) rates: the mass centre flies the parabola x = x0 + v t + ½ g_P t²
 * (g_P gravity in plane axes), the spin stays constant (no moment about the
 * normal) even though the normal is not a principal axis; the load has no
 * force, and its moment is the gyroscopic ω × I_w ω that keeps the spin axis
 * fixed. */
static void case_planar(void) {
  const double m = 0.9, gam = 0.4, T = 2.0, dt = 0.01;
  double I6[6] = {0.3, 0.2, 0.25, 0.02, -0.03, 0.01}, Ib[9], qP[4], FP[9], gw[3] = {0, -G, 0}, gP[3];
  double p0[3] = {0.3, 0.2, 0.1}, q0[3] = {0.5, -0.2, 0.3}, u0[3] = {2.0, 6.0, 5.0};
  quat_axis(qP, 0, 0, 1, gam);
  ks_quat_to_mat(FP, qP);
  ks_mat3_tmulvec(gP, FP, gw);
  tensor6(Ib, I6);
  char *scene = tu_strf(
      "{\"gravity\": %s,"
      " \"bodies\": [{\"name\": \"plate\", \"mass\": %.17g, \"inertia\": %s}],"
      " \"joints\": [{\"name\": \"plane\", \"type\": \"planar\", \"parent\": \"ground\", \"child\": \"plate\","
      "   \"parent_frame\": {\"position\": %s, \"rotation\": %s}, \"q0\": %s, \"u0\": %s}]}",
      V(3, gw), m, V(6, I6), V(3, p0), V(4, qP), V(3, q0), V(3, u0));
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  int cq[3], cu[3];
  for (int i = 0; i < 3; i++) {
    char nm[32];
    snprintf(nm, sizeof nm, "plane.q%d", i + 1);
    cq[i] = tu_col(&S.r, nm);
    snprintf(nm, sizeof nm, "plane.u%d", i + 1);
    cu[i] = tu_col(&S.r, nm);
  }
  double eq = 0, eu = 0, ex = 0, eF = 0, eM = 0;
  for (int k = 0; k < S.n; k++) {
    double t = k * dt, qe[3], ue[3];
    for (int i = 0; i < 2; i++) {
      qe[i] = q0[i] + u0[i] * t + 0.5 * gP[i] * t * t;
      ue[i] = u0[i] + gP[i] * t;
    }
    qe[2] = q0[2] + u0[2] * t;
    ue[2] = u0[2];
    for (int i = 0; i < 3; i++) {
      eq = fmax(eq, fabs(at(&S, k, cq[i]) - qe[i]));
      eu = fmax(eu, fabs(at(&S, k, cu[i]) - ue[i]));
    }
    double pl[3] = {qe[0], qe[1], 0}, xe[3], x[3];
    ks_mat3_mulvec(xe, FP, pl);
    ks_vec3_add(xe, xe, p0);
    pos_at(&S, k, "plate", x);
    ex = fmax(ex, diff3(x, xe));
    /* expected moment: ω × I_w ω, ω = u3 ẑ, I_w = R I Rᵀ with R = F_P Rz(φ) */
    double Rz[9] = {cos(qe[2]), -sin(qe[2]), 0, sin(qe[2]), cos(qe[2]), 0, 0, 0, 1}, R[9], RI[9];
    ks_mat3_mul(R, FP, Rz);
    ks_mat3_mul(RI, R, Ib);
    double w[3] = {0, 0, u0[2]}, wb[3], Iwb[3], Iww[3], Me[3], F[3], M[3], zero[3] = {0, 0, 0};
    ks_mat3_tmulvec(wb, R, w);
    ks_mat3_mulvec(Iwb, Ib, wb);
    ks_mat3_mulvec(Iww, R, Iwb);
    ks_vec3_cross(Me, w, Iww);
    load_at(&S, k, "plane", F, M);
    eF = fmax(eF, diff3(F, zero));
    eM = fmax(eM, diff3(M, Me));
  }
  /* scales: coordinates up to ~10 m / rad, rates up to ~20, loads against m g = 8.8 N */
  report("planar: coordinates (parabola, phi = phi0 + w t)", eq, TOL_POLY * 10);
  report("planar: rates", eu, TOL_POLY * 20);
  report("planar: mass centre [m]", ex, TOL_POLY * 10);
  report("planar: load force = 0 [N]", eF, TOL_POLY * m * G);
  report("planar: load moment = w x I_w w [N m]", eM, TOL_POLY * m * G);
  series_free(&S);
  free(scene);
}

/* ------------------------------------------------------- 9 simple pendulum */

/* Period and phase checks of a pendulum released at rest from θ0 with
 * ω² = g / ℓ_eq: turning points (zeros of θ̇, refined on a cubic
 * interpolant) at (i+1) T/2, T the exact elliptic-integral period. */
static void period_checks(const char *tag, const double *rate, int n, double dt, double theta0,
                          double omega) {
  double Tex = ks_exact_pendulum_period(theta0, omega), tz[64];
  int nz = zero_crossings(rate, n, dt, tz, 64);
  double eT = 0, ephase = 0;
  for (int i = 0; i < nz; i++) {
    ephase = fmax(ephase, fabs(tz[i] - (i + 1) * Tex / 2));
    if (i >= 2) eT = fmax(eT, fabs(tz[i] - tz[i - 2] - Tex));
  }
  char what[128];
  printf("  %s: exact period %.12f s, %d turning points\n", tag, Tex, nz);
  CHECK(nz >= 4, "%s: only %d turning points", tag, nz);
  /* relative to the period; the cubic root refinement adds < 1e-11 s */
  snprintf(what, sizeof what, "%s: period from turning points [s]", tag);
  report(what, eT, TOL_INT * Tex);
  snprintf(what, sizeof what, "%s: turning-point times vs (i+1) T/2 [s]", tag);
  report(what, ephase, TOL_INT * Tex);
}

/* (a) A uniform rod (m, L) on a revolute at its end, θ0 = 2.5 rad:
 * ω² = m g (L/2) / (m L²/3). θ(t) against ks_exact_pendulum; the period; and
 * the pivot load in θ, θ̇: with ℓ = L/2, e_r = (sin θ, −cos θ) from pivot to mass
 * centre and e_t = (cos θ, sin θ), m a_cm = m ℓ θ̈ e_t − m ℓ θ̇² e_r with
 * θ̈ = −ω² sin θ, so F = m a_cm − m g:
 *   along −e_r (pulling the rod in): m g cos θ + m ℓ θ̇²,
 *   along  e_t:                      m ℓ θ̈ + m g sin θ = (1/4) m g sin θ,
 * and no moment (principal axes, planar motion). */
static void case_pendulum_rod(void) {
  const double m = 1.0, L = 1.0, th0 = 2.5, l = L / 2;
  const double omega = sqrt(m * G * l / (m * L * L / 3)), dt = 1e-3;
  const double T = 3.2 * ks_exact_pendulum_period(th0, omega);
  double qdown[4];
  quat_axis(qdown, 0, 0, 1, -KS_PI / 2);
  char *scene = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"rod\", \"mass\": %.17g, \"inertia\": [1e-4, %.17g, %.17g]}],"
      " \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod\","
      "   \"parent_frame\": {\"rotation\": %s}, \"child_frame\": {\"position\": [%.17g, 0, 0]},"
      "   \"q0\": %.17g, \"u0\": 0}]}",
      -G, m, m * L * L / 12, m * L * L / 12, V(4, qdown), -l, th0);
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  double *u = column(&S, "pin.u");
  int cq = tu_col(&S.r, "pin.q");
  double eth = 0, eT = 0, eN = 0, eM = 0;
  for (int k = 0; k < S.n; k++) {
    double th, thd, F[3], M[3];
    ks_exact_pendulum(th0, omega, k * dt, &th, &thd, NULL);
    eth = fmax(eth, fabs(at(&S, k, cq) - th));
    double q = at(&S, k, cq), w = u[k], thdd = -omega * omega * sin(q);
    double er[3] = {sin(q), -cos(q), 0}, et[3] = {cos(q), sin(q), 0};
    load_at(&S, k, "pin", F, M);
    double tension = m * G * cos(q) + m * l * w * w, tang = m * l * thdd + m * G * sin(q);
    eT = fmax(eT, fabs(-ks_vec3_dot(F, er) - tension));
    eT = fmax(eT, fabs(ks_vec3_dot(F, et) - tang));
    eN = fmax(eN, fabs(F[2]));
    eM = fmax(eM, ks_vec3_norm(M));
  }
  /* scales: θ 2.5 rad; loads ~ m g (up to ~5 m g at the bottom) */
  report("rod pendulum: theta vs exact elliptic solution [rad]", eth, TOL_INT * th0);
  period_checks("rod pendulum", u, S.n, dt, th0, omega);
  report("rod pendulum: pivot load in-plane (tension, tangential) [N]", eT, TOL_INT * m * G);
  report("rod pendulum: pivot load out of plane [N]", eN, TOL_INT * m * G);
  report("rod pendulum: pivot moment about the pin [N m]", eM, TOL_INT * m * G * L);
  free(u);

  /* The same pin written the other way round (parent the rod, child the
   * ground): the tree then places the rod from the joint's child side, the
   * coordinate is −θ and the load is the one the rod exerts on the ground,
   * −F, with the moment about the ground frame origin (the pivot), −M = 0. */
  char *rev = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"rod\", \"mass\": %.17g, \"inertia\": [1e-4, %.17g, %.17g]}],"
      " \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"rod\", \"child\": \"ground\","
      "   \"parent_frame\": {\"position\": [%.17g, 0, 0]}, \"child_frame\": {\"rotation\": %s},"
      "   \"q0\": %.17g, \"u0\": 0}]}",
      -G, m, m * L * L / 12, m * L * L / 12, -l, V(4, qdown), -th0);
  series Rv = {0};
  if (!series_run(&Rv, rev, RTOL, ATOL, T, dt)) {
    int rq = tu_col(&Rv.r, "pin.q"), ru = tu_col(&Rv.r, "pin.u"), cu = tu_col(&S.r, "pin.u");
    double eq = 0, eu = 0, eF = 0, eMr = 0;
    for (int k = 0; k < S.n && k < Rv.n; k++) {
      double Fr[3], Mr[3], zero[3] = {0, 0, 0};
      /* one run against the other: both carry their own integration error */
      eq = fmax(eq, fabs(at(&Rv, k, rq) + at(&S, k, cq)));
      eu = fmax(eu, fabs(at(&Rv, k, ru) + at(&S, k, cu)));
      /* the load against the closed form in this run's own θ = −q, θ̇ = −u */
      double q = -at(&Rv, k, rq), w = -at(&Rv, k, ru), thdd = -omega * omega * sin(q);
      double er[3] = {sin(q), -cos(q), 0}, et[3] = {cos(q), sin(q), 0};
      load_at(&Rv, k, "pin", Fr, Mr);
      double tension = m * G * cos(q) + m * l * w * w, tang = m * l * thdd + m * G * sin(q);
      eF = fmax(eF, fabs(ks_vec3_dot(Fr, er) - tension));
      eF = fmax(eF, fabs(-ks_vec3_dot(Fr, et) - tang));
      eF = fmax(eF, fabs(Fr[2]));
      eMr = fmax(eMr, diff3(Mr, zero));
    }
    report("rod pendulum reversed: q = -theta of the direct run [rad]", eq, TOL_INT * th0);
    report("rod pendulum reversed: u = -thetadot of the direct run [rad/s]", eu, TOL_INT * 2 * omega);
    report("rod pendulum reversed: load on the ground = -(closed form) [N]", eF, TOL_INT * m * G);
    report("rod pendulum reversed: moment about the pivot [N m]", eMr, TOL_INT * m * G * L);
  }
  series_free(&Rv);
  free(rev);
  series_free(&S);
  free(scene);
}

/* (b) A particle (no inertia) at distance L from a ground point, held by a
 * `distance` link, released at rest from θ0 = 2.5 rad: ω² = g / L. θ from the
 * particle position, θ̇ = (x v_y − y v_x)/L² from its velocity; the link
 * load on the particle is the tension T = m g cos θ + m L θ̇² towards the
 * pivot, nothing tangential, no moment. */
static void case_pendulum_particle(void) {
  const double m = 0.6, L = 0.8, th0 = 2.5, omega = sqrt(G / L), dt = 1e-3;
  const double T = 3.2 * ks_exact_pendulum_period(th0, omega);
  double p0[3] = {L * sin(th0), -L * cos(th0), 0};
  char *scene = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"bob\", \"mass\": %.17g, \"position\": %s}],"
      " \"joints\": [{\"name\": \"link\", \"type\": \"distance\", \"parent\": \"ground\", \"child\": \"bob\"}]}",
      -G, m, V(3, p0));
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  double *rate = malloc(sizeof(double) * (size_t)S.n);
  if (!rate) abort();
  double eth = 0, eL = 0, eT = 0, eM = 0;
  for (int k = 0; k < S.n; k++) {
    double x[3], F[3], M[3], th, thx;
    const double *v = S.v + (size_t)k * S.nv;
    pos_at(&S, k, "bob", x);
    double q = atan2(x[0], -x[1]);
    rate[k] = (x[0] * v[1] - x[1] * v[0]) / (L * L);
    ks_exact_pendulum(th0, omega, k * dt, &th, &thx, NULL);
    eth = fmax(eth, fabs(q - th));
    eL = fmax(eL, fabs(ks_vec3_norm(x) - L));
    double er[3] = {x[0] / L, x[1] / L, x[2] / L}, et[3] = {-er[1], er[0], 0};
    load_at(&S, k, "link", F, M);
    double tension = m * G * cos(q) + m * L * rate[k] * rate[k];
    eT = fmax(eT, fabs(-ks_vec3_dot(F, er) - tension));
    eT = fmax(eT, fabs(ks_vec3_dot(F, et)));
    eT = fmax(eT, fabs(F[2]));
    eM = fmax(eM, ks_vec3_norm(M));
  }
  report("particle pendulum: theta vs exact elliptic solution [rad]", eth, TOL_INT * th0);
  report("particle pendulum: link length kept [m]", eL, TOL_POLY * L); /* φ = 0 is solved every step */
  period_checks("particle pendulum", rate, S.n, dt, th0, omega);
  report("particle pendulum: link tension m g cos + m L thd^2 [N]", eT, TOL_INT * m * G);
  report("particle pendulum: moment about the particle [N m]", eM, TOL_INT * m * G * L);
  free(rate);
  series_free(&S);
  free(scene);
}

/* ------------------------------------------------------------- 10 springs */

/* A body on a prismatic joint down an incline (angle α), a spring (k, rest
 * length l0) from the joint's ground origin to the body's mass centre along
 * the axis: s(t) = s_e + (s0 − s_e) cos ω t with ω = sqrt(k/m) and
 * s_e = l0 + m g sinα / k; the period from the zeros of ṡ is 2π sqrt(m/k);
 * energy (kinetic + gravity + spring) conserved. */
static void case_spring_prismatic(void) {
  const double m = 0.8, k = 50.0, l0 = 1.0, s0 = 1.3, alpha = 0.3, dt = 1e-3;
  const double w = sqrt(k / m), Tp = 2 * KS_PI / w, T = 3.2 * Tp, se = l0 + m * G * sin(alpha) / k;
  double d[3] = {cos(alpha), -sin(alpha), 0}, n[3] = {sin(alpha), cos(alpha), 0}, ez[3] = {0, 0, 1};
  double qP[4], origin[3] = {0.2, 0.1, 0};
  quat_from_axes(qP, n, ez, d);
  char *scene = tu_strf(
      "{\"gravity\": [0, %.17g, 0],"
      " \"bodies\": [{\"name\": \"mass\", \"mass\": %.17g, \"inertia\": [0.01, 0.02, 0.03]}],"
      " \"joints\": [{\"name\": \"slide\", \"type\": \"prismatic\", \"parent\": \"ground\", \"child\": \"mass\","
      "   \"parent_frame\": {\"position\": %s, \"rotation\": %s}, \"q0\": %.17g, \"u0\": 0}],"
      " \"forces\": [{\"type\": \"spring\", \"body1\": \"ground\", \"point1\": %s, \"body2\": \"mass\","
      "   \"point2\": [0, 0, 0], \"stiffness\": %.17g, \"damping\": 0, \"rest_length\": %.17g}]}",
      -G, m, V(3, origin), V(4, qP), s0, V(3, origin), k, l0);
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  int cq = tu_col(&S.r, "slide.q");
  double *u = column(&S, "slide.u");
  double es = 0, eE = 0, E0 = 0;
  for (int i = 0; i < S.n; i++) {
    double t = i * dt, s = at(&S, i, cq);
    es = fmax(es, fabs(s - (se + (s0 - se) * cos(w * t))));
    const double *q = S.q + (size_t)i * S.nq, *v = S.v + (size_t)i * S.nv;
    double E = 0.5 * m * ks_vec3_dot(v, v) + m * G * q[1] + 0.5 * k * (s - l0) * (s - l0);
    if (i == 0) E0 = E;
    eE = fmax(eE, fabs(E - E0));
  }
  double tz[64], eT = 0;
  int nz = zero_crossings(u, S.n, dt, tz, 64);
  for (int i = 0; i < nz; i++) eT = fmax(eT, fabs(tz[i] - (i + 1) * Tp / 2));
  printf("  spring: period 2 pi sqrt(m/k) = %.12f s, %d turning points\n", Tp, nz);
  CHECK(nz >= 5, "spring: only %d turning points", nz);
  /* scales: amplitude 0.3 m, period 0.8 s, energy k A² / 2 = 2.25 J */
  report("spring: s(t) vs s_e + (s0 - s_e) cos(w t) [m]", es, TOL_INT * 0.3);
  report("spring: turning points at (i+1) pi sqrt(m/k) [s]", eT, TOL_INT * Tp);
  report("spring: energy drift [J]", eE, TOL_INT * 2.25);
  free(u);
  series_free(&S);
  free(scene);
}

/* A particle (no joints, no gravity) on a damped spring (k, c) to a ground
 * point, released at rest from extension A0 along x: with ω0 = sqrt(k/m),
 * ζ = c / (2 sqrt(k m)), ω_d = ω0 sqrt(1 − ζ²),
 *   x − l0 = A0 e^{−ζ ω0 t} (cos ω_d t + (ζ ω0/ω_d) sin ω_d t),
 * and ẋ ∝ e^{−ζω0 t} sin ω_d t, so the extrema fall at t_n = nπ/ω_d and lie on
 * the envelope A0 e^{−ζ ω0 t_n} (alternating sign). */
static void case_spring_damped(void) {
  const double m = 0.5, k = 20.0, c = 0.8, l0 = 1.0, A0 = 0.2, dt = 1e-3;
  const double w0 = sqrt(k / m), z = c / (2 * sqrt(k * m)), wd = w0 * sqrt(1 - z * z);
  const double T = 6 * KS_PI / wd + 0.1;
  char *scene = tu_strf(
      "{\"bodies\": [{\"name\": \"bead\", \"mass\": %.17g, \"position\": [%.17g, 0, 0]}],"
      " \"joints\": [],"
      " \"forces\": [{\"type\": \"spring\", \"body1\": \"ground\", \"point1\": [0, 0, 0], \"body2\": \"bead\","
      "   \"point2\": [0, 0, 0], \"stiffness\": %.17g, \"damping\": %.17g, \"rest_length\": %.17g}]}",
      m, l0 + A0, k, c, l0);
  series S;
  if (series_run(&S, scene, RTOL, ATOL, T, dt)) { series_free(&S); free(scene); return; }
  double *x = column(&S, "bead.x"), *vx = malloc(sizeof(double) * (size_t)S.n);
  if (!vx) abort();
  double ex = 0, eyz = 0;
  int cy = tu_col(&S.r, "bead.y"), cz = tu_col(&S.r, "bead.z");
  for (int i = 0; i < S.n; i++) {
    double t = i * dt, xe = l0 + A0 * exp(-z * w0 * t) * (cos(wd * t) + z * w0 / wd * sin(wd * t));
    vx[i] = S.v[(size_t)i * S.nv];
    ex = fmax(ex, fabs(x[i] - xe));
    eyz = fmax(eyz, fmax(fabs(at(&S, i, cy)), fabs(at(&S, i, cz))));
  }
  double tz[64], et = 0, eenv = 0;
  int nz = zero_crossings(vx, S.n, dt, tz, 64);
  for (int i = 0; i < nz; i++) {
    double tn = (i + 1) * KS_PI / wd;
    int kk = (int)(tz[i] / dt);
    double xn = interp(x, S.n, dt, kk, tz[i]) - l0;
    double env = A0 * exp(-z * w0 * tn) * ((i % 2) ? 1 : -1);
    et = fmax(et, fabs(tz[i] - tn));
    eenv = fmax(eenv, fabs(xn - env));
  }
  printf("  damped spring: zeta = %.6f, %d extrema, last envelope %.6f m\n", z, nz,
         A0 * exp(-z * w0 * nz * KS_PI / wd));
  CHECK(nz >= 5, "damped spring: only %d extrema", nz);
  /* scales: amplitude 0.2 m, half period 0.5 s */
  report("damped spring: x(t) vs closed form [m]", ex, TOL_INT * A0);
  report("damped spring: stays on the x axis [m]", eyz, 1e-12);
  report("damped spring: extrema at n pi / w_d [s]", et, TOL_INT * KS_PI / wd);
  report("damped spring: extrema on the envelope A0 exp(-z w0 t) [m]", eenv, TOL_INT * A0);
  free(x);
  free(vx);
  series_free(&S);
  free(scene);
}

/* ------------------------------------------------------------------- main */

typedef struct {
  const char *name;
  void (*fn)(void);
} test_case;

static const test_case cases[] = {
    {"prismatic_incline", case_prismatic_incline},
    {"prismatic_on_rotor", case_prismatic_on_rotor},
    {"spherical_conical", case_spherical_conical},
    {"free_torque_free", case_free_torque_free},
    {"fixed_weld", case_fixed_weld},
    {"torque_work", case_torque_work},
    {"torque_rotor", case_torque_rotor},
    {"universal_energy", case_universal_energy},
    {"universal_vs_revolute", case_universal_vs_revolute},
    {"cylindrical", case_cylindrical},
    {"planar", case_planar},
    {"pendulum_rod", case_pendulum_rod},
    {"pendulum_particle", case_pendulum_particle},
    {"spring_prismatic", case_spring_prismatic},
    {"spring_damped", case_spring_damped},
};

int main(int argc, char **argv) {
  int ncase = (int)(sizeof cases / sizeof cases[0]);
  if (argc == 2)
    for (int i = 0; i < ncase; i++)
      if (!strcmp(argv[1], cases[i].name)) {
        printf("%s\n", cases[i].name);
        cases[i].fn();
        return tu_result(cases[i].name);
      }
  fprintf(stderr, "usage: %s CASE\ncases:", argv[0]);
  for (int i = 0; i < ncase; i++) fprintf(stderr, " %s", cases[i].name);
  fputc('\n', stderr);
  return 2;
}
