/* Small helpers shared by the peer benchmarks (C and C++): clocks, medians,
 * the settings list, the rhombic linkage's exact angle. Header-only. */
#ifndef KANESIM_PEER_UTIL_H
#define KANESIM_PEER_UTIL_H

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Largest number of repeats and of settings one invocation takes. */
#define PEER_MAXREP 64
#define PEER_MAXSET 32
/* Rhombic linkage of the paper: rod length (m), gravity, release angle θ0 = 20°. */
#define PEER_RH_L 0.5
#define PEER_RH_G 9.81
#define PEER_RH_THETA0 0.3490658503988659
/* θ is compared every 0.01 s over [0, 1] s: 101 samples. */
#define PEER_RH_NOUT 101

/* Monotonic wall clock in seconds. */
static inline double peer_wall(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU time of this process in seconds. */
static inline double peer_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Compare doubles for qsort. */
static inline int peer_cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Median of x[0..n-1] (sorts x in place). */
static inline double peer_median(double *x, int n) {
  qsort(x, (size_t)n, sizeof(double), peer_cmp);
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* Split a comma-separated list in place into at most max items; returns the count. */
static inline int peer_split(char *list, char **item, int max) {
  int n = 0;
  for (char *tok = strtok(list, ","); tok && n < max; tok = strtok(NULL, ",")) item[n++] = tok;
  return n;
}

/* The number after the last '_' of a setting name ("rkm_1e-6" -> 1e-6). */
static inline double peer_setting_value(const char *setting) {
  const char *u = strrchr(setting, '_');
  return u ? atof(u + 1) : 0.0;
}

/* ω of the paper's eq. 83, θ̈ = −(6 g / 5 ℓ) sin θ. */
static inline double peer_rh_omega(void) { return sqrt(6.0 * PEER_RH_G / (5.0 * PEER_RH_L)); }

#endif
