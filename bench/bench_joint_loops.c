/* Loop closures on the joint-coordinate path against the maximal path
 * (issue #6 phase 2).
 *
 *   bench_joint_loops [--scene PATH] [--repeat K] [--scale] [--t-end T]
 *
 * Work-precision on the rhombic linkage (default scene apps/scenes/rhombic_linkage.json
 * via --scene): for rtol = 1e-5 .. 1e-9 (atol = rtol / 100) on each path, the
 * largest |θ − θ_exact| over [0, 1] s every 0.01 s (eq. 83, pin1.q) and the
 * time of the integration alone (one ks_sim_advance to t = 1, no output rows;
 * median of K repeats, process CPU time and wall time). One line each:
 *
 *   bench=joint_loops scene=rhombic formulation=joint rtol=1e-06 theta_err=... steps=...
 *   cpu_s=... wall_s=...
 *
 * then per path the cheapest setting with theta_err <= 1e-6:
 *
 *   bench=joint_loops scene=rhombic formulation=joint target_err=1e-06 rtol=... cpu_s=...
 *
 * --scale: the cost against the number of closure rows nc, gen fourbars N
 * (N independent loops) and gen ladder N (N coupled loops), both paths at rtol
 * 1e-6 over [0, T] s (default 0.5), median of K repeats:
 *
 *   bench=joint_loops_scale gen=ladder n=10 nc=30 nu=... formulation=joint steps=... cpu_s=... wall_s=...
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream, clock_gettime */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "kanesim/exact.h"
#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"

/* Process CPU time in seconds (the machine is shared: wall time is noisier). */
static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Monotonic wall clock in seconds. */
static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Sort doubles ascending. */
static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Options for formulation f at rtol (atol rtol / 100), stopping at t_end. */
static ks_sim_options options(int f, double rtol, double t_end) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = rtol;
  o.atol = rtol * 1e-2;
  o.formulation = f;
  o.t_stop = t_end;
  return o;
}

/* One timed integration of model m to t_end: CPU and wall seconds of ks_sim_advance,
 * IDA steps. Returns 0 or -1 (printed). */
static int timed_run(const ks_model *m, int f, double rtol, double t_end, double *cpu, double *wall, long *steps) {
  ks_sim_options o = options(f, rtol, t_end);
  ks_sim *s = NULL;
  ks_error err = {0};
  if (ks_sim_create(m, &o, &s, &err)) {
    fprintf(stderr, "bench_joint_loops: %s\n", err.text);
    return -1;
  }
  double c0 = cpu_now(), w0 = wall_now();
  int rc = ks_sim_advance(s, t_end, &err);
  *cpu = cpu_now() - c0;
  *wall = wall_now() - w0;
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  *steps = st.steps;
  if (rc) fprintf(stderr, "bench_joint_loops: %s\n", err.text);
  ks_sim_free(&s);
  return rc ? -1 : 0;
}

/* Median CPU and wall time over reps runs. */
static int median_run(const ks_model *m, int f, double rtol, double t_end, int reps, double *cpu, double *wall,
                      long *steps) {
  double c[64], w[64];
  if (reps > 64) reps = 64;
  for (int r = 0; r < reps; r++)
    if (timed_run(m, f, rtol, t_end, c + r, w + r, steps)) return -1;
  qsort(c, (size_t)reps, sizeof(double), cmp_double);
  qsort(w, (size_t)reps, sizeof(double), cmp_double);
  *cpu = c[reps / 2];
  *wall = w[reps / 2];
  return 0;
}

/* Largest |θ − θ_exact| over [0, 1] s every 0.01 s on the rhombic linkage. */
static double theta_error(const ks_model *m, int f, double rtol) {
  const double ell = 0.5, g = 9.81, theta0 = 0.3490658503988659, omega = sqrt(6 * g / (5 * ell));
  ks_sim_options o = options(f, rtol, 1.0);
  ks_sim *s = NULL;
  ks_error err = {0};
  if (ks_sim_create(m, &o, &s, &err)) return INFINITY;
  int nc = ks_sim_ncolumns(s), col = -1;
  for (int c = 0; c < nc; c++)
    if (!strcmp(ks_sim_column_name(s, c), "pin1.q")) col = c;
  double *row = calloc(nc > 0 ? (size_t)nc : 1, sizeof(double)), worst = col < 0 ? INFINITY : 0;
  for (int k = 0; k <= 100 && col >= 0; k++) {
    double th, thd, thdd;
    if ((k > 0 && ks_sim_advance(s, 0.01 * k, &err)) || ks_sim_output_row(s, row, &err)) {
      worst = INFINITY;
      break;
    }
    ks_exact_pendulum(theta0, omega, 0.01 * k, &th, &thd, &thdd);
    worst = fmax(worst, fabs(row[col] - th));
  }
  free(row);
  ks_sim_free(&s);
  return worst;
}

/* Work-precision on the rhombic linkage, both paths. */
static void rhombic(const ks_model *m, int reps) {
  static const double rtols[] = {1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 1e-9};
  const int forms[2] = {KS_FORMULATION_JOINT, KS_FORMULATION_MAXIMAL};
  for (int fi = 0; fi < 2; fi++) {
    const char *fn = ks_formulation_name(forms[fi]);
    double best_cpu = INFINITY, best_rtol = 0, best_err = 0, best_wall = 0;
    for (size_t i = 0; i < sizeof rtols / sizeof rtols[0]; i++) {
      double err = theta_error(m, forms[fi], rtols[i]), cpu, wall;
      long steps = 0;
      if (median_run(m, forms[fi], rtols[i], 1.0, reps, &cpu, &wall, &steps)) continue;
      printf("bench=joint_loops scene=rhombic formulation=%s rtol=%.0e theta_err=%.3e steps=%ld cpu_s=%.4g "
             "wall_s=%.4g\n", fn, rtols[i], err, steps, cpu, wall);
      if (err <= 1e-6 && cpu < best_cpu) {
        best_cpu = cpu;
        best_rtol = rtols[i];
        best_err = err;
        best_wall = wall;
      }
    }
    printf("bench=joint_loops scene=rhombic formulation=%s target_err=1e-06 rtol=%.0e theta_err=%.3e cpu_s=%.4g "
           "wall_s=%.4g\n", fn, best_rtol, best_err, best_cpu, best_wall);
  }
}

/* A generated scene compiled (text kept alive with the scene). */
static int gen_model(const char *kind, long n, char **text, ks_scene **sc, ks_model **m) {
  size_t len = 0;
  FILE *f = open_memstream(text, &len);
  if (!f) return -1;
  int rc = !strcmp(kind, "ladder") ? ks_gen_ladder_write(f, n) : ks_gen_fourbars_write(f, n);
  fclose(f);
  ks_error err = {0};
  if (!rc) rc = ks_scene_load_string(*text, kind, sc, &err);
  if (!rc) rc = ks_model_compile(*sc, m, &err);
  if (rc) fprintf(stderr, "bench_joint_loops: gen %s %ld: %s\n", kind, n, err.text);
  return rc;
}

/* Cost against the number of closure rows. */
static void scale(int reps, double t_end) {
  static const char *kinds[2] = {"fourbars", "ladder"};
  static const long ns[] = {1, 3, 10, 30, 100};
  const int forms[2] = {KS_FORMULATION_JOINT, KS_FORMULATION_MAXIMAL};
  for (int k = 0; k < 2; k++)
    for (size_t i = 0; i < sizeof ns / sizeof ns[0]; i++) {
      char *text = NULL;
      ks_scene *sc = NULL;
      ks_model *m = NULL;
      if (gen_model(kinds[k], ns[i], &text, &sc, &m)) {
        free(text);
        continue;
      }
      for (int fi = 0; fi < 2; fi++) {
        double cpu, wall;
        long steps = 0;
        int r = ns[i] >= 30 ? 1 : reps;
        if (median_run(m, forms[fi], 1e-6, t_end, r, &cpu, &wall, &steps)) continue;
        printf("bench=joint_loops_scale gen=%s n=%ld nc=%d nv=%d formulation=%s t_end=%g steps=%ld cpu_s=%.4g "
               "wall_s=%.4g\n", kinds[k], ns[i], m->nclosure_row, m->nv, ks_formulation_name(forms[fi]), t_end,
               steps, cpu, wall);
        fflush(stdout);
      }
      ks_model_free(&m);
      ks_scene_free(&sc);
      free(text);
    }
}

int main(int argc, char **argv) {
  const char *path = "apps/scenes/rhombic_linkage.json";
  int reps = 5, do_scale = 0;
  double t_end = 0.5;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--scene") && i + 1 < argc) path = argv[++i];
    else if (!strcmp(argv[i], "--repeat") && i + 1 < argc) reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--t-end") && i + 1 < argc) t_end = atof(argv[++i]);
    else if (!strcmp(argv[i], "--scale")) do_scale = 1;
    else {
      fprintf(stderr, "usage: bench_joint_loops [--scene PATH] [--repeat K] [--scale] [--t-end T]\n");
      return 2;
    }
  }
  if (reps < 1) reps = 1;
  if (do_scale) {
    scale(reps, t_end);
    return 0;
  }
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  if (ks_scene_load_file(path, &sc, &err) || ks_model_compile(sc, &m, &err)) {
    fprintf(stderr, "bench_joint_loops: %s\n", err.text);
    return 1;
  }
  rhombic(m, reps);
  ks_model_free(&m);
  ks_scene_free(&sc);
  return 0;
}
