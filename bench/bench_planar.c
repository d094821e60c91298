/* Planar mode against the 3-D maximal path on the same planar scene (issue
 * #4): steps, CPU and wall time per step (medians over --reps runs, each mode
 * alternating with the other so both see the same machine load), and the ratio.
 * Peak memory: run one mode per process under /usr/bin/time -v (--mode).
 *
 *   bench_planar --gen chain|ladder --n N [--t-end T] [--reps R] [--rtol X]
 *                [--mode both|planar|3d|none]   (none: scene and model only, the memory baseline)
 * One line per mode: bench=planar scene=... n=... mode=... steps=...
 * cpu_us_per_step=... wall_us_per_step=...; then bench=planar_ratio. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"

/* Seconds of the clock c. */
static double now(clockid_t c) {
  struct timespec ts;
  clock_gettime(c, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Median of n values (sorts them). */
static double median(double *x, int n) {
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0 && x[j] < x[j - 1]; j--) {
      double t = x[j]; x[j] = x[j - 1]; x[j - 1] = t;
    }
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* The scene of a generator (chain directly, ladder through its JSON text). */
static int make_scene(const char *gen, long n, ks_scene **sc, ks_error *err) {
  if (!strcmp(gen, "chain")) return ks_gen_chain_scene(n, sc, err);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return KS_ERR_MEMORY;
  int rc = ks_gen_ladder_write(f, n);
  fclose(f);
  if (!rc) rc = ks_scene_load_string(buf, "<gen ladder>", sc, err);
  free(buf);
  return rc;
}

/* One run: steps, CPU and wall seconds inside ks_sim_advance. */
static int run(const ks_model *m, int no_planar, double rtol, double t_end, long *steps, double *cpu,
               double *wall, int *planar) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = rtol;
  o.formulation = KS_FORMULATION_MAXIMAL;
  o.no_planar = no_planar;
  o.t_stop = t_end;
  ks_sim *s = NULL;
  ks_error err = {0};
  if (ks_sim_create(m, &o, &s, &err)) {
    fprintf(stderr, "bench_planar: %s\n", err.text);
    return 1;
  }
  double c0 = now(CLOCK_PROCESS_CPUTIME_ID), w0 = now(CLOCK_MONOTONIC);
  int rc = ks_sim_advance(s, t_end, &err);
  *cpu = now(CLOCK_PROCESS_CPUTIME_ID) - c0;
  *wall = now(CLOCK_MONOTONIC) - w0;
  if (rc) fprintf(stderr, "bench_planar: %s\n", err.text);
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  *steps = st.steps;
  *planar = st.planar;
  ks_sim_free(&s);
  return rc;
}

int main(int argc, char **argv) {
  const char *gen = "chain", *mode = "both";
  long n = 100;
  int reps = 3;
  double t_end = 0.5, rtol = 1e-6;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--gen")) gen = argv[i + 1];
    else if (!strcmp(argv[i], "--n")) n = atol(argv[i + 1]);
    else if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
    else if (!strcmp(argv[i], "--t-end")) t_end = atof(argv[i + 1]);
    else if (!strcmp(argv[i], "--rtol")) rtol = atof(argv[i + 1]);
    else if (!strcmp(argv[i], "--mode")) mode = argv[i + 1];
    else { fprintf(stderr, "bench_planar: unknown option %s\n", argv[i]); return 2; }
  }
  if (reps < 1 || reps > 99 || n < 1) return 2;
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  if (make_scene(gen, n, &sc, &err) || ks_model_compile(sc, &m, &err)) {
    fprintf(stderr, "bench_planar: %s\n", err.text);
    return 1;
  }
  int none = !strcmp(mode, "none");
  int modes[2] = {!none && strcmp(mode, "3d") != 0, !none && strcmp(mode, "planar") != 0}; /* planar, 3-D */
  double cpu[2][99], wall[2][99], per[2] = {0, 0};
  long steps[2] = {0, 0};
  for (int r = 0; r < reps; r++)
    for (int k = 0; k < 2; k++) {
      if (!modes[k]) continue;
      int planar = 0;
      if (run(m, k, rtol, t_end, &steps[k], &cpu[k][r], &wall[k][r], &planar)) return 1;
      if (planar != !k) { fprintf(stderr, "bench_planar: mode %d ran planar=%d\n", k, planar); return 1; }
    }
  for (int k = 0; k < 2; k++) {
    if (!modes[k]) continue;
    double c = median(cpu[k], reps), w = median(wall[k], reps);
    per[k] = c / (double)steps[k];
    printf("bench=planar scene=%s n=%ld mode=%s rtol=%g t_end=%g reps=%d steps=%ld cpu_us_per_step=%.2f "
           "wall_us_per_step=%.2f cpu_s=%.4f cpu_us_per_step_per_body=%.4f\n",
           gen, n, k ? "3d" : "planar", rtol, t_end, reps, steps[k], 1e6 * per[k], 1e6 * w / (double)steps[k], c,
           1e6 * per[k] / (double)m->nbody);
  }
  if (modes[0] && modes[1])
    printf("bench=planar_ratio scene=%s n=%ld cpu_per_step_3d_over_planar=%.2f cpu_total_3d_over_planar=%.2f\n", gen, n,
           per[1] / per[0], median(cpu[1], reps) / median(cpu[0], reps));
  ks_model_free(&m);
  ks_scene_free(&sc);
  return 0;
}
