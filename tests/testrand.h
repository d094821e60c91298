/* Random states for the tests: a seeded xorshift generator and random unit
 * quaternions (header-only, static). */
#ifndef KANESIM_TESTRAND_H
#define KANESIM_TESTRAND_H

#include "base/spatial.h"

static unsigned long long tu_rng = 88172645463325252ULL;

/* Restart the sequence at seed (nonzero). */
static __attribute__((unused)) void tu_rnd_seed(unsigned long long seed) { tu_rng = seed; }

/* Uniform in [-1, 1) (xorshift). */
static __attribute__((unused)) double tu_rnd(void) {
  tu_rng ^= tu_rng << 13;
  tu_rng ^= tu_rng >> 7;
  tu_rng ^= tu_rng << 17;
  return (double)(tu_rng >> 11) / 4503599627370496.0 - 1.0;
}

/* A random unit quaternion. */
static __attribute__((unused)) void tu_rnd_quat(double q[4]) {
  for (int i = 0; i < 4; i++) q[i] = tu_rnd();
  ks_quat_normalize(q);
}

#endif
