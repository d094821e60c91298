/* Cost per step against size (issue #4, "Benchmark (bench/scaling)"): one
 * case per process, so that /usr/bin/time -v around it gives that case's
 * peak memory (bench/run_scaling.sh runs the sweep).
 *
 *   bench_scaling --scene chain|ladder|fourbars|rope --n N [--formulation maximal|joint|auto]
 *                 [--ordering auto|metis|amd|colamd|natural] [--threads T] [--warmup W]
 *                 [--steps S] [--t-end T] [--pieces K] [--rtol R] [--atol A] [--no-planar 1|0]
 *   bench_scaling --file SCENE.json [the same options]
 *
 * The scene is the generator's (`kanesim gen SCENE --n N`: chain built
 * directly, the others through their JSON text), integrated at the CLI's
 * defaults (rtol 1e-6, atol 1e-8) in slices of t_end / 2000 (t_end default
 * 1 s). The first W steps (default 10: IDA growing its first step from
 * 1e-3 of the first slice) are not measured; the window is the next S steps
 * (default 30), or up to t_end: the same number of steps at every N, so
 * per-step figures compare like with like.
 *
 * --no-planar 1 (default): the maximal path in 3-D coordinates; 0: planar
 * scenes run the planar engine (3 coordinates per body; formulation=planar,
 * no KLU counters or piece times). Measured from outside the library: wall time of ks_sim_advance over the
 * whole run and ks_sim_stats' counters; the KLU solver's own counters (its
 * analysis, full factorisations, refactorisations, refactorisations it
 * rejected for a tiny rcond, solves, each with its wall time, and nnz(L+U));
 * and, at the final state, the library's pieces timed directly
 * (ks_sim_time_evaluations, medians of K calls): the residual and the
 * Newton-matrix fill. One machine-readable line per case:
 *
 *   bench=scaling scene=chain n=1000 bodies=1000 formulation=maximal ordering=colamd threads=1
 *   ny=... nnz=... steps=... s_per_step=... us_per_step_per_body=... ...
 *
 * Memory by stage (Linux /proc/self/status, KB): resident set after the scene
 * (rss_scene_kb), after ks_model_compile (rss_model_kb), after ks_sim_create
 * (rss_create_kb), and the process's peak so far at each (hwm_*_kb; hwm_kb at
 * the end), so that the stage where the peak is reached shows. --file PATH
 * loads a scene file as `kanesim run` does (ks_scene_load_file) instead of
 * the generator.
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream, clock_gettime */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"

/* Monotonic wall clock in seconds. */
static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU seconds of this process (all threads). */
static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A "Vm..." line of /proc/self/status in KB (VmRSS: resident now, VmHWM: peak); -1 if unreadable. */
static long status_kb(const char *key) {
  FILE *f = fopen("/proc/self/status", "r");
  char line[256];
  long kb = -1;
  size_t n = strlen(key);
  while (f && fgets(line, sizeof line, f))
    if (!strncmp(line, key, n) && line[n] == ':') {
      kb = strtol(line + n + 1, NULL, 10);
      break;
    }
  if (f) fclose(f);
  return kb;
}

/* The generator's scene for name and n: 0, or nonzero with a message on stderr. */
static int build_scene(const char *name, long n, ks_scene **out) {
  ks_error err = {0};
  if (!strcmp(name, "chain")) {
    if (ks_gen_chain_scene(n, out, &err)) {
      fprintf(stderr, "bench_scaling: %s\n", err.text);
      return 1;
    }
    return 0;
  }
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return 1;
  int rc = !strcmp(name, "ladder")     ? ks_gen_ladder_write(f, n)
           : !strcmp(name, "fourbars") ? ks_gen_fourbars_write(f, n)
           : !strcmp(name, "rope")     ? ks_gen_rope_write(f, n)
                                       : -1;
  fclose(f);
  if (rc == -1) fprintf(stderr, "bench_scaling: unknown scene '%s'\n", name);
  if (!rc && ks_scene_load_string(buf, name, out, &err)) {
    fprintf(stderr, "bench_scaling: %s\n", err.text);
    rc = 1;
  }
  free(buf);
  return rc;
}

int main(int argc, char **argv) {
  const char *scene_name = "chain", *file = NULL;
  long n = 100, steps_max = 30, warmup = 10;
  int threads = 1, pieces = 5, ordering = 0, formulation = KS_FORMULATION_MAXIMAL;
  const char *ordering_name = "auto";
  int no_planar = 1; /* the 3-D maximal path unless --no-planar 0 (planar scenes then run planar) */
  double t_end = 1.0, rtol = 1e-6, abs_tol = 1e-8;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!v) {
      fprintf(stderr, "bench_scaling: %s needs a value\n", a);
      return 2;
    }
    i++;
    if (!strcmp(a, "--scene")) scene_name = v;
    else if (!strcmp(a, "--file")) file = v;
    else if (!strcmp(a, "--n")) n = strtol(v, NULL, 10);
    else if (!strcmp(a, "--threads")) threads = atoi(v);
    else if (!strcmp(a, "--steps")) steps_max = strtol(v, NULL, 10);
    else if (!strcmp(a, "--warmup")) warmup = strtol(v, NULL, 10);
    else if (!strcmp(a, "--no-planar")) no_planar = atoi(v);
    else if (!strcmp(a, "--t-end")) t_end = atof(v);
    else if (!strcmp(a, "--pieces")) pieces = atoi(v);
    else if (!strcmp(a, "--rtol")) rtol = atof(v);
    else if (!strcmp(a, "--atol")) abs_tol = atof(v);
    else if (!strcmp(a, "--ordering")) {
      ordering_name = v;
      if ((ordering = ks_ordering_parse_name(v)) < 0) {
        fprintf(stderr, "bench_scaling: unknown ordering '%s'\n", v);
        return 2;
      }
    } else if (!strcmp(a, "--formulation")) {
      formulation = !strcmp(v, "joint") ? KS_FORMULATION_JOINT
                    : !strcmp(v, "auto") ? KS_FORMULATION_AUTO : KS_FORMULATION_MAXIMAL;
    } else {
      fprintf(stderr, "bench_scaling: unknown option %s\n", a);
      return 2;
    }
  }
  if (pieces < 1) pieces = 1;

  ks_error err = {0};
  ks_scene *scene = NULL;
  ks_model *m = NULL;
  ks_sim *s = NULL;
  double t0 = wall_now();
  if (file) {
    if (ks_scene_load_file(file, &scene, &err)) {
      fprintf(stderr, "bench_scaling: %s\n", err.text);
      return 1;
    }
    scene_name = file;
  } else if (build_scene(scene_name, n, &scene)) {
    return 1;
  }
  double scene_s = wall_now() - t0;
  long rss_scene = status_kb("VmRSS"), hwm_scene = status_kb("VmHWM");
  t0 = wall_now();
  if (ks_model_compile(scene, &m, &err)) {
    fprintf(stderr, "bench_scaling: %s\n", err.text);
    return 1;
  }
  double compile_s = wall_now() - t0;
  long rss_model = status_kb("VmRSS"), hwm_model = status_kb("VmHWM");

  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = rtol;
  o.atol = abs_tol;
  o.threads = threads;
  o.ordering = ordering;
  o.formulation = formulation;
  o.no_planar = no_planar;
  o.t_stop = t_end;
  t0 = wall_now();
  if (ks_sim_create(m, &o, &s, &err)) {
    fprintf(stderr, "bench_scaling: %s\n", err.text);
    return 1;
  }
  double create_s = wall_now() - t0;
  long rss_create = status_kb("VmRSS"), hwm_create = status_kb("VmHWM");

  /* advance in small slices: `warmup` steps first (IDA growing its first
   * step), then the measured window of `steps_max` steps, or up to t_end */
  ks_sim_stats st0, st;
  memset(&st0, 0, sizeof st0);
  int rc = 0, in_window = warmup == 0;
  double wall = 0, cpu = 0, dt = t_end / 2000.0;
  ks_sim_get_stats(s, &st);
  for (int k = 1; k <= 2000; k++) {
    double w0 = wall_now(), c0 = cpu_now();
    rc = ks_sim_advance(s, k * dt, &err);
    if (in_window) {
      wall += wall_now() - w0;
      cpu += cpu_now() - c0;
    }
    ks_sim_get_stats(s, &st);
    if (rc) break;
    if (!in_window && st.steps >= warmup) {
      in_window = 1;
      st0 = st;
    } else if (in_window && st.steps - st0.steps >= steps_max) break;
  }
  if (rc) fprintf(stderr, "bench_scaling: %s\n", err.text);
  ks_linsol_stats kc = st.linsol, kc0 = st0.linsol;
  /* the window's counts */
  st.steps -= st0.steps;
  st.res_evals -= st0.res_evals;
  st.jac_evals -= st0.jac_evals;
  st.lin_setups -= st0.lin_setups;
  st.newton_iters -= st0.newton_iters;
  st.newton_fails -= st0.newton_fails;
  st.error_test_fails -= st0.error_test_fails;
  long factors_run = kc.factors; /* full factorisations over the whole run (the first is in the warm-up) */
  double factor_run_s = kc.factor_s;
  kc.factors -= kc0.factors;
  kc.refactors -= kc0.refactors;
  kc.refactor_s -= kc0.refactor_s;
  kc.rejected -= kc0.rejected;
  kc.solves -= kc0.solves;
  kc.solve_s -= kc0.solve_s;

  int form = st.formulation;
  double res_s = -1, jac_s = -1;
  long long ny = st.unknowns, nnz = st.newton_nnz;
  int ord = st.ordering;
  ks_sim_time_evaluations(s, pieces, &res_s, &jac_s);
  long nb = m->nbody;
  double per_step = st.steps ? wall / (double)st.steps : -1;
  printf("bench=scaling scene=%s n=%ld bodies=%ld formulation=%s asked=%s ordering=%s threads=%d ok=%d "
         "ny=%lld nnz=%lld t=%.6g steps=%ld wall_s=%.6g cpu_s=%.6g s_per_step=%.6g "
         "us_per_step_per_body=%.6g res_evals=%ld jac_evals=%ld lin_setups=%ld newton_iters=%ld "
         "newton_fails=%ld err_fails=%ld analyse_s=%.6g run_factors=%ld factor_s=%.6g refactors=%ld "
         "refactor_s=%.6g window_factors=%ld rejected=%ld solves=%ld solve_s=%.6g lu_nnz=%lld res_s=%.6g jac_s=%.6g "
         "warmup=%ld scene_s=%.4g compile_s=%.4g create_s=%.4g rss_scene_kb=%ld rss_model_kb=%ld "
         "rss_create_kb=%ld hwm_scene_kb=%ld hwm_model_kb=%ld hwm_create_kb=%ld hwm_kb=%ld\n",
         scene_name, n, nb, st.planar ? "planar" : ks_formulation_name(form), ordering_name, ks_ordering_option_name(ord), threads,
         rc == 0, (long long)ny, (long long)nnz, st.t, st.steps, wall, cpu, per_step,
         per_step > 0 ? 1e6 * per_step / (double)nb : -1, st.res_evals, st.jac_evals, st.lin_setups,
         st.newton_iters, st.newton_fails, st.error_test_fails, kc.analyse_s, factors_run,
         factors_run ? factor_run_s / (double)factors_run : 0, kc.refactors,
         kc.refactors ? kc.refactor_s / (double)kc.refactors : 0, kc.factors, kc.rejected, kc.solves,
         kc.solves ? kc.solve_s / (double)kc.solves : 0, (long long)kc.lu_nnz, res_s, jac_s, warmup, scene_s,
         compile_s, create_s, rss_scene, rss_model, rss_create, hwm_scene, hwm_model, hwm_create,
         status_kb("VmHWM"));
  fflush(stdout);
  ks_sim_free(&s);
  ks_model_free(&m);
  ks_scene_free(&scene);
  return rc ? 1 : 0;
}
