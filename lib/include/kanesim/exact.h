/* Closed-form reference solutions used by the default run, the tests and the
 * benchmarks. */
#ifndef KANESIM_EXACT_H
#define KANESIM_EXACT_H

#include "kanesim/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Jacobi elliptic functions sn, cn, dn of argument u and parameter mm = k²
 * (0 <= mm < 1), by the arithmetic-geometric mean (Abramowitz & Stegun 16.4). */
KANESIM_API void ks_jacobi_sncndn(double u, double mm, double *sn, double *cn, double *dn);

/* Complete elliptic integral of the first kind K(mm), mm = k² < 1. */
KANESIM_API double ks_ellip_k(double mm);

/* The pendulum θ̈ = −ω² sin θ released at rest from θ0 (|θ0| < π):
 * θ, θ̇, θ̈ at time t. The rhombic linkage has ω² = 6 g / (5 ℓ) (paper eq. 83). */
KANESIM_API void ks_exact_pendulum(double theta0, double omega, double t, double *theta,
                                   double *thetadot, double *thetaddot);

/* Period of that pendulum: 4 K(sin²(θ0/2)) / ω. */
KANESIM_API double ks_exact_pendulum_period(double theta0, double omega);

#ifdef __cplusplus
}
#endif

#endif
