/* Small dense 3-D math (lib/src spatial.c) against known answers and
 * identities: vector sums, products and cross products on exact integers
 * (e1 x e2 = e3, anti-commutativity, a . (a x b) = 0, Lagrange's identity and
 * a x (b x c) = b (a.c) - c (a.b) on random vectors); 3x3 products against an
 * explicit triple loop, transposed products against the transpose; Hamilton's
 * i j = k = -j i, i i = -1; rotation matrices against Rodrigues' formula
 * I + sin θ K + (1 - cos θ) K², R Rᵀ = I and det R = 1, R(a ⊗ b) = R(a) R(b),
 * q ⊗ (0, v) ⊗ q* = R v, scale invariance; quaternion -> matrix -> quaternion
 * round trips on random rotations (testrand.h) and near-half-turns about each
 * axis (every branch of Shepperd's method); G(q) against q̇ = ½ q ⊗ (0, ω) and
 * a finite difference of R(q(t)). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "spatial.h"
#include "testrand.h"
#include "testutil.h"

#define TOL 1e-14

static double maxdiff(const double *a, const double *b, int n) {
  double d = 0;
  for (int i = 0; i < n; i++) d = fmax(d, fabs(a[i] - b[i]));
  return d;
}

/* Exact vector operations on integers. */
static void check_vectors(void) {
  const double a[3] = {1, 2, 3}, b[3] = {-4, 5, 6}, e1[3] = {1, 0, 0}, e2[3] = {0, 1, 0}, e3[3] = {0, 0, 1};
  double r[3];
  ks_vec3_add(r, a, b);
  CHECK(r[0] == -3 && r[1] == 7 && r[2] == 9, "add: %g %g %g", r[0], r[1], r[2]);
  ks_vec3_sub(r, a, b);
  CHECK(r[0] == 5 && r[1] == -3 && r[2] == -3, "sub: %g %g %g", r[0], r[1], r[2]);
  ks_vec3_scale(r, a, -2);
  CHECK(r[0] == -2 && r[1] == -4 && r[2] == -6, "scale: %g %g %g", r[0], r[1], r[2]);
  ks_vec3_addscl(r, b, 0.5); /* -2 - 2, -4 + 2.5, -6 + 3 */
  CHECK(r[0] == -4 && r[1] == -1.5 && r[2] == -3, "addscl: %g %g %g", r[0], r[1], r[2]);
  CHECK(ks_vec3_dot(a, b) == 24, "dot: %g", ks_vec3_dot(a, b));
  const double c345[3] = {3, 4, 12};
  CHECK(ks_vec3_norm(c345) == 13, "norm: %g", ks_vec3_norm(c345));
  ks_vec3_cross(r, a, b); /* (2*6 - 3*5, 3*(-4) - 1*6, 1*5 - 2*(-4)) */
  CHECK(r[0] == -3 && r[1] == -18 && r[2] == 13, "cross: %g %g %g", r[0], r[1], r[2]);
  ks_vec3_cross(r, e1, e2);
  CHECK(maxdiff(r, e3, 3) == 0, "e1 x e2 = (%g %g %g)", r[0], r[1], r[2]);
  ks_vec3_cross(r, e2, e3);
  CHECK(maxdiff(r, e1, 3) == 0, "e2 x e3 = (%g %g %g)", r[0], r[1], r[2]);
  ks_vec3_cross(r, e3, e1);
  CHECK(maxdiff(r, e2, 3) == 0, "e3 x e1 = (%g %g %g)", r[0], r[1], r[2]);

  tu_rnd_seed(12345);
  for (int k = 0; k < 200; k++) {
    double x[3], y[3], z[3], xy[3], yx[3], yz[3], l[3], rr[3];
    for (int i = 0; i < 3; i++) { x[i] = tu_rnd(); y[i] = tu_rnd(); z[i] = tu_rnd(); }
    ks_vec3_cross(xy, x, y);
    ks_vec3_cross(yx, y, x);
    for (int i = 0; i < 3; i++) yx[i] = -yx[i];
    CHECK(maxdiff(xy, yx, 3) == 0, "x x y != -(y x x)");
    CHECK(fabs(ks_vec3_dot(x, xy)) < TOL && fabs(ks_vec3_dot(y, xy)) < TOL, "x x y not perpendicular");
    double lag = ks_vec3_dot(x, x) * ks_vec3_dot(y, y) - ks_vec3_dot(x, y) * ks_vec3_dot(x, y);
    CHECK(fabs(ks_vec3_dot(xy, xy) - lag) < TOL, "Lagrange: %g vs %g", ks_vec3_dot(xy, xy), lag);
    ks_vec3_cross(yz, y, z);
    ks_vec3_cross(l, x, yz);
    for (int i = 0; i < 3; i++) rr[i] = y[i] * ks_vec3_dot(x, z) - z[i] * ks_vec3_dot(x, y);
    CHECK(maxdiff(l, rr, 3) < TOL, "x x (y x z): %g", maxdiff(l, rr, 3));
  }
}

/* 3x3 products against the explicit definitions. */
static void check_matrices(void) {
  const double A[9] = {1, 2, 3, 4, 5, 6, 7, 8, 10}, B[9] = {-1, 0, 2, 3, 1, -2, 0, 4, 1}, v[3] = {1, -1, 2};
  double C[9], W[9], AT[9], r[3], w[3];
  ks_mat3_mulvec(r, A, v);
  CHECK(r[0] == 5 && r[1] == 11 && r[2] == 19, "mulvec: %g %g %g", r[0], r[1], r[2]);
  ks_mat3_tmulvec(r, A, v); /* columns: 1 - 4 + 14, 2 - 5 + 16, 3 - 6 + 20 */
  CHECK(r[0] == 11 && r[1] == 13 && r[2] == 17, "tmulvec: %g %g %g", r[0], r[1], r[2]);
  memcpy(r, v, sizeof r); /* in place */
  ks_mat3_mulvec(r, A, r);
  CHECK(r[0] == 5 && r[1] == 11 && r[2] == 19, "mulvec in place: %g %g %g", r[0], r[1], r[2]);
  memcpy(r, v, sizeof r);
  ks_mat3_tmulvec(r, A, r);
  CHECK(r[0] == 11 && r[1] == 13 && r[2] == 17, "tmulvec in place: %g %g %g", r[0], r[1], r[2]);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      AT[3 * j + i] = A[3 * i + j];
      W[3 * i + j] = 0;
      for (int k = 0; k < 3; k++) W[3 * i + j] += A[3 * i + k] * B[3 * k + j];
    }
  ks_mat3_mul(C, A, B);
  CHECK(maxdiff(C, W, 9) == 0, "mul: %g", maxdiff(C, W, 9));
  const double AB0[3] = {5, 14, 1}; /* first row of A B by hand */
  CHECK(maxdiff(C, AB0, 3) == 0, "mul row 0: %g %g %g", C[0], C[1], C[2]);
  ks_mat3_tmul(C, AT, B); /* (Aᵀ)ᵀ B = A B */
  CHECK(maxdiff(C, W, 9) == 0, "tmul: %g", maxdiff(C, W, 9));
  ks_mat3_mulvec(r, B, v);
  ks_mat3_mulvec(w, A, r);
  ks_mat3_mul(C, A, B);
  ks_mat3_mulvec(r, C, v);
  CHECK(maxdiff(r, w, 3) == 0, "(A B) v != A (B v)");
}

/* Hamilton products of the units, conjugate, normalisation. */
static void check_quaternions(void) {
  const double one[4] = {1, 0, 0, 0}, i[4] = {0, 1, 0, 0}, j[4] = {0, 0, 1, 0}, k[4] = {0, 0, 0, 1};
  const double mk[4] = {0, 0, 0, -1}, mone[4] = {-1, 0, 0, 0};
  double r[4];
  ks_quat_mul(r, i, j);
  CHECK(maxdiff(r, k, 4) == 0, "i j = (%g %g %g %g)", r[0], r[1], r[2], r[3]);
  ks_quat_mul(r, j, i);
  CHECK(maxdiff(r, mk, 4) == 0, "j i = (%g %g %g %g)", r[0], r[1], r[2], r[3]);
  ks_quat_mul(r, j, k);
  CHECK(maxdiff(r, i, 4) == 0, "j k = (%g %g %g %g)", r[0], r[1], r[2], r[3]);
  ks_quat_mul(r, k, i);
  CHECK(maxdiff(r, j, 4) == 0, "k i = (%g %g %g %g)", r[0], r[1], r[2], r[3]);
  const double *u[3] = {i, j, k};
  for (int a = 0; a < 3; a++) {
    ks_quat_mul(r, u[a], u[a]);
    CHECK(maxdiff(r, mone, 4) == 0, "unit %d squared = (%g %g %g %g)", a, r[0], r[1], r[2], r[3]);
  }
  const double p[4] = {1, 2, 3, 4}, q[4] = {-2, 1, 0.5, 3};
  ks_quat_mul(r, p, q); /* by hand */
  const double pq[4] = {1 * -2 - 2 * 1 - 3 * 0.5 - 4 * 3, 1 * 1 + 2 * -2 + 3 * 3 - 4 * 0.5,
                        1 * 0.5 - 2 * 3 + 3 * -2 + 4 * 1, 1 * 3 + 2 * 0.5 - 3 * 1 + 4 * -2};
  CHECK(maxdiff(r, pq, 4) == 0, "p q = (%g %g %g %g)", r[0], r[1], r[2], r[3]);
  ks_quat_mul(r, one, p);
  CHECK(maxdiff(r, p, 4) == 0, "1 p != p");
  ks_quat_conj(r, p);
  CHECK(r[0] == 1 && r[1] == -2 && r[2] == -3 && r[3] == -4, "conj");
  double pc[4], n2[4];
  ks_quat_mul(n2, p, r); /* p p* = |p|² */
  CHECK(n2[0] == 30 && n2[1] == 0 && n2[2] == 0 && n2[3] == 0, "p p* = (%g %g %g %g)", n2[0], n2[1], n2[2], n2[3]);
  memcpy(pc, p, sizeof pc);
  double n = ks_quat_normalize(pc);
  CHECK(fabs(n - sqrt(30.0)) < TOL && fabs(pc[3] - 4 / sqrt(30.0)) < TOL, "normalize: %g, %g", n, pc[3]);
  double z[4] = {0, 0, 0, 0};
  CHECK(ks_quat_normalize(z) == 0 && z[0] == 0 && z[1] == 0, "normalize 0");
}

/* Rodrigues: R = I + sin θ K + (1 - cos θ) K² for unit axis a, K = [a]x. */
static void rodrigues(double R[9], const double a[3], double th) {
  const double K[9] = {0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0};
  double K2[9];
  ks_mat3_mul(K2, K, K);
  for (int i = 0; i < 9; i++) R[i] = (i % 4 == 0) + sin(th) * K[i] + (1 - cos(th)) * K2[i];
}

static double det3(const double R[9]) {
  return R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
}

/* Rotation matrices of quaternions. */
static void check_rotations(void) {
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double R[9], Q[9], r[3];
  /* a quarter turn about z takes x to y */
  const double z[3] = {0, 0, 1}, ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
  double qz[4];
  ks_quat_from_axis_angle(qz, z, KS_PI / 2);
  CHECK(fabs(qz[0] - sqrt(0.5)) < TOL && fabs(qz[3] - sqrt(0.5)) < TOL && qz[1] == 0, "axis-angle z 90");
  ks_quat_rotate(r, qz, ex);
  CHECK(maxdiff(r, ey, 3) < TOL, "z 90 of x = (%g %g %g)", r[0], r[1], r[2]);
  const double zero[4] = {0, 0, 0, 0};
  ks_quat_to_mat(R, zero);
  CHECK(maxdiff(R, I, 9) == 0, "R(0) = I");

  tu_rnd_seed(2024);
  for (int k = 0; k < 500; k++) {
    double a[3] = {tu_rnd(), tu_rnd(), tu_rnd()}, th = KS_PI * tu_rnd(), q[4], q2[4], p[4], pq[4], Rp[9];
    double na = ks_vec3_norm(a);
    ks_vec3_scale(a, a, 1 / na);
    ks_quat_from_axis_angle(q, a, th);
    ks_quat_to_mat(R, q);
    rodrigues(Q, a, th);
    CHECK(maxdiff(R, Q, 9) < 1e-14, "R(q) vs Rodrigues: %g", maxdiff(R, Q, 9));
    ks_mat3_tmul(Q, R, R); /* Rᵀ R */
    CHECK(maxdiff(Q, I, 9) < 1e-14, "Rᵀ R - I: %g", maxdiff(Q, I, 9));
    CHECK(fabs(det3(R) - 1) < 1e-14, "det R = %.17g", det3(R));
    /* scale invariance: R(3q) = R(q) */
    for (int i = 0; i < 4; i++) q2[i] = 3 * q[i];
    ks_quat_to_mat(Q, q2);
    CHECK(maxdiff(Q, R, 9) < 1e-14, "R(3q) vs R(q): %g", maxdiff(Q, R, 9));
    /* composition */
    tu_rnd_quat(p);
    ks_quat_mul(pq, p, q);
    ks_quat_to_mat(Rp, p);
    ks_mat3_mul(Q, Rp, R);
    ks_quat_to_mat(Rp, pq);
    CHECK(maxdiff(Q, Rp, 9) < 1e-14, "R(p q) vs R(p) R(q): %g", maxdiff(Q, Rp, 9));
    /* rotation of a vector: q (0, v) q* = R v */
    double v[4] = {0, tu_rnd(), tu_rnd(), tu_rnd()}, t[4], qc[4], pv[4];
    ks_quat_conj(qc, q);
    ks_quat_mul(t, q, v);
    ks_quat_mul(pv, t, qc);
    ks_quat_rotate(r, q, v + 1);
    CHECK(maxdiff(r, pv + 1, 3) < 1e-14 && fabs(pv[0]) < 1e-15, "q (0,v) q* vs R v: %g", maxdiff(r, pv + 1, 3));
    /* round trip quaternion -> matrix -> quaternion (w >= 0) */
    double back[4], s = q[0] < 0 ? -1 : 1;
    ks_mat_to_quat(back, R);
    for (int i = 0; i < 4; i++) q2[i] = s * q[i];
    CHECK(back[0] >= 0 && maxdiff(back, q2, 4) < 1e-14, "round trip: %g", maxdiff(back, q2, 4));
  }

  /* near-half-turns about each axis and a diagonal: trace <= 0, every branch */
  const double axes[4][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.6, 0, -0.8}};
  const double angles[3] = {KS_PI, KS_PI - 1e-3, 0.9 * KS_PI};
  for (int a = 0; a < 4; a++)
    for (int k = 0; k < 3; k++) {
      double q[4], back[4], Rb[9];
      ks_quat_from_axis_angle(q, axes[a], angles[k]);
      ks_quat_to_mat(R, q);
      ks_mat_to_quat(back, R);
      ks_quat_to_mat(Rb, back);
      double s = q[0] < 0 ? -1 : 1, d = 0;
      for (int i = 0; i < 4; i++) d = fmax(d, fabs(back[i] - s * q[i]));
      if (q[0] == 0) /* a half turn: q and -q both have w = 0 */
        d = fmin(d, fmax(fmax(fabs(back[1] + q[1]), fabs(back[2] + q[2])), fabs(back[3] + q[3])));
      CHECK(d < 1e-13 && maxdiff(Rb, R, 9) < 1e-14, "half turn axis %d angle %g: q %g, R %g", a, angles[k], d,
            maxdiff(Rb, R, 9));
      CHECK(fabs(back[0] * back[0] + back[1] * back[1] + back[2] * back[2] + back[3] * back[3] - 1) < 1e-15,
            "half turn axis %d: not unit", a);
    }
}

/* G(q): ω = 2 G q̇ for q̇ = ½ q ⊗ (0, ω) (body ω); G Gᵀ = I, G q = 0; and
 * Rᵀ Ṙ = [ω]x by central differences of R(q(t)). */
static void check_gmat(void) {
  tu_rnd_seed(99);
  for (int k = 0; k < 100; k++) {
    double q[4], w[4] = {0, tu_rnd(), tu_rnd(), tu_rnd()}, qd[4], G[12], om[3] = {0, 0, 0}, Gq[3] = {0, 0, 0};
    tu_rnd_quat(q);
    ks_quat_mul(qd, q, w);
    for (int i = 0; i < 4; i++) qd[i] *= 0.5;
    ks_quat_gmat(G, q);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 4; c++) {
        om[r] += 2 * G[4 * r + c] * qd[c];
        Gq[r] += G[4 * r + c] * q[c];
      }
    CHECK(maxdiff(om, w + 1, 3) < 1e-14, "2 G q̇ vs ω: %g", maxdiff(om, w + 1, 3));
    CHECK(fabs(Gq[0]) + fabs(Gq[1]) + fabs(Gq[2]) < 1e-15, "G q != 0");
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) {
        double s = 0;
        for (int c = 0; c < 4; c++) s += G[4 * a + c] * G[4 * b + c];
        CHECK(fabs(s - (a == b)) < 1e-15, "G Gᵀ[%d][%d] = %g", a, b, s);
      }
    /* R(q ± h q̇): Rᵀ (R+ - R-) / 2h = [ω]x to O(h²) */
    double h = 1e-5, qp[4], qm[4], Rp[9], Rm[9], R[9], dR[9], S[9];
    for (int i = 0; i < 4; i++) { qp[i] = q[i] + h * qd[i]; qm[i] = q[i] - h * qd[i]; }
    ks_quat_to_mat(Rp, qp);
    ks_quat_to_mat(Rm, qm);
    ks_quat_to_mat(R, q);
    for (int i = 0; i < 9; i++) dR[i] = (Rp[i] - Rm[i]) / (2 * h);
    ks_mat3_tmul(S, R, dR);
    const double W[9] = {0, -w[3], w[2], w[3], 0, -w[1], -w[2], w[1], 0};
    CHECK(maxdiff(S, W, 9) < 1e-8, "Rᵀ Ṙ vs [ω]x: %g", maxdiff(S, W, 9));
  }
}

int main(void) {
  check_vectors();
  check_matrices();
  check_quaternions();
  check_rotations();
  check_gmat();
  return tu_result("spatial");
}
