/* Closed-form reference solutions: elliptic functions and the pendulum. */
#include "kanesim/exact.h"

#include <math.h>

#include "base/spatial.h"

/* Jacobi sn, cn, dn by the descending AGM (A&S 16.4.2-3). */
void ks_jacobi_sncndn(double u, double mm, double *sn, double *cn, double *dn) {
  double a[32], c[32];
  double b = sqrt(1.0 - mm);
  a[0] = 1.0;
  c[0] = sqrt(mm);
  int n = 0;
  while (n < 30 && fabs(c[n]) > 1e-17) {
    a[n + 1] = 0.5 * (a[n] + b);
    c[n + 1] = 0.5 * (a[n] - b);
    b = sqrt(a[n] * b);
    n++;
  }
  double phi = ldexp(a[n] * u, n), phi_next = phi;
  for (int k = n; k > 0; k--) {
    phi_next = phi;
    phi = 0.5 * (phi + asin(c[k] / a[k] * sin(phi)));
  }
  *sn = sin(phi);
  *cn = cos(phi);
  *dn = n > 0 ? cos(phi) / cos(phi_next - phi) : 1.0;
}

/* Complete elliptic integral K(mm) = π / (2 AGM(1, sqrt(1 - mm))). */
double ks_ellip_k(double mm) {
  double a = 1.0, b = sqrt(1.0 - mm);
  for (int i = 0; i < 40 && fabs(a - b) > 1e-16 * a; i++) {
    double an = 0.5 * (a + b);
    b = sqrt(a * b);
    a = an;
  }
  return KS_PI / (2.0 * a);
}

/* θ, θ̇, θ̈ of the pendulum released at rest from theta0. */
void ks_exact_pendulum(double theta0, double omega, double t, double *theta, double *thetadot,
                       double *thetaddot) {
  double k = sin(0.5 * theta0), mm = k * k;
  double sn, cn, dn;
  ks_jacobi_sncndn(ks_ellip_k(mm) - omega * t, mm, &sn, &cn, &dn);
  double th = 2.0 * asin(k * sn);
  if (theta) *theta = th;
  if (thetadot) *thetadot = -2.0 * k * omega * cn;
  if (thetaddot) *thetaddot = -omega * omega * sin(th);
}

/* Period 4 K / ω. */
double ks_exact_pendulum_period(double theta0, double omega) {
  double k = sin(0.5 * theta0);
  return 4.0 * ks_ellip_k(k * k) / omega;
}
