/* Random states for the tests: a seeded xorshift generator and random unit
 * quaternions, and the tests' other reproducible generators on caller state
 * (an LCG, xorshift64*, splitmix64), header-only, static. */
#ifndef KANESIM_TESTRAND_H
#define KANESIM_TESTRAND_H

#include <stdint.h>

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

/* Uniform in [-1, 1) from a fixed 64-bit LCG on *s (Knuth's MMIX constants). */
static __attribute__((unused)) double tu_lcg(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 4503599627370496.0 - 1.0;
}

/* Next 64 bits of xorshift64* on *s (nonzero). */
static __attribute__((unused)) uint64_t tu_xorshift64s(uint64_t *s) {
  *s ^= *s >> 12;
  *s ^= *s << 25;
  *s ^= *s >> 27;
  return *s * 2685821657736338717ull;
}

/* Next 64 bits of splitmix64 on *s. */
static __attribute__((unused)) uint64_t tu_splitmix64(uint64_t *s) {
  uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

#endif
