/* Cost per evaluation of the joint path's planar recursions against its 3-D
 * ones (issue 16 item 3; the knob KS_JOINT_PLANAR, lib/src/base/tuning.h) on
 * gen chain and gen tree, through the public API:
 *
 *   residual  the IDA residual (positions, velocities, applied, inverse
 *             dynamics, q̇): ks_sim_time_evaluations' median of 41 calls at
 *             the state after a short BDF run (t = 0.01 s);
 *   rhs       the explicit path's right-hand side (forward dynamics: the
 *             residual's stages plus factor + solve + one more outward pass):
 *             CPU seconds of an ERK run over t_rhs divided by its right-hand-side
 *             evaluations (ARKODE's vector work included, a few % at these sizes);
 *   fs        rhs − residual: an estimate of factor + solve (public pieces only).
 *
 *   bench_joint_planar [--chain N]... [--tree DEPTH]... [--repeat K] [--t-rhs T]
 *
 * Modes alternate within each repeat (3-D, planar, 3-D, ...) so that a shared
 * machine's load falls on both; medians of K (default 5). One line per scene
 * and mode:
 *
 *   bench=joint_planar scene=chain n=1000 mode=planar residual_s=... rhs_s=... fs_s=...
 *   residual_us_per_body=... rhs_us_per_body=... rhs_evals=... */
#define _POSIX_C_SOURCE 200809L /* open_memstream, setenv, clock_gettime */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* A simulation of m with the given integrator and recursions (the knob is read at create). */
static ks_sim *make(const ks_model *m, int integrator, int planar) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.formulation = KS_FORMULATION_JOINT;
  o.integrator = integrator;
  ks_error err = {0};
  ks_sim *s = NULL;
  setenv("KS_JOINT_PLANAR", planar ? "1" : "0", 1);
  if (ks_sim_create(m, &o, &s, &err)) fprintf(stderr, "bench_joint_planar: %s\n", err.text);
  unsetenv("KS_JOINT_PLANAR");
  return s;
}

/* One measurement of one mode: residual seconds, rhs seconds and evaluations. */
static int measure(const ks_model *m, int planar, double t_rhs, double *res, double *rhs, long *nrhs) {
  ks_error err = {0};
  ks_sim *s = make(m, KS_INTEGRATOR_BDF, planar);
  double newton;
  if (!s || ks_sim_advance(s, 0.01, &err)) return 1;
  ks_sim_time_evaluations(s, 41, res, &newton);
  ks_sim_free(&s);
  s = make(m, KS_INTEGRATOR_ERK, planar);
  if (!s) return 1;
  double c0 = cpu_now();
  int rc = ks_sim_advance(s, t_rhs, &err);
  double c = cpu_now() - c0;
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  ks_sim_free(&s);
  if (rc) {
    fprintf(stderr, "bench_joint_planar: %s\n", err.text);
    return 1;
  }
  *nrhs = st.res_evals;
  *rhs = st.res_evals ? c / st.res_evals : 0;
  return 0;
}

/* The scene's text: gen chain n or gen tree depth (branching 2). */
static char *scene_text(int tree, long a) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  int rc = tree ? ks_gen_tree_write(f, a, 2) : ks_gen_chain_write(f, a);
  fclose(f);
  if (rc) {
    free(buf);
    return NULL;
  }
  return buf;
}

int main(int argc, char **argv) {
  long chains[16], trees[16];
  int nc = 0, nt = 0, repeat = 5;
  double t_rhs = 0.02;
  for (int i = 1; i + 1 < argc; i += 2) {
    const char *a = argv[i], *v = argv[i + 1];
    if (!strcmp(a, "--chain") && nc < 16) chains[nc++] = strtol(v, NULL, 10);
    else if (!strcmp(a, "--tree") && nt < 16) trees[nt++] = strtol(v, NULL, 10);
    else if (!strcmp(a, "--repeat")) repeat = atoi(v);
    else if (!strcmp(a, "--t-rhs")) t_rhs = atof(v);
    else {
      fprintf(stderr, "bench_joint_planar: unknown option %s\n", a);
      return 2;
    }
  }
  if (!nc && !nt) {
    chains[nc++] = 1000;
    chains[nc++] = 10000;
    trees[nt++] = 14;
  }
  repeat = repeat < 1 ? 1 : repeat > 31 ? 31 : repeat;
  for (int k = 0; k < nc + nt; k++) {
    int tree = k >= nc;
    long a = tree ? trees[k - nc] : chains[k];
    char *text = scene_text(tree, a);
    ks_scene *sc = NULL;
    ks_model *m = NULL;
    ks_error err = {0};
    if (!text || ks_scene_load_string(text, "<gen>", &sc, &err) || ks_model_compile(sc, &m, &err)) {
      fprintf(stderr, "bench_joint_planar: %s\n", err.text);
      return 1;
    }
    free(text);
    double res[2][31], rhs[2][31];
    long nrhs[2] = {0, 0};
    int ok = 1;
    for (int r = 0; r < repeat && ok; r++)
      for (int p = 0; p < 2 && ok; p++)
        if (measure(m, p, t_rhs, &res[p][r], &rhs[p][r], &nrhs[p])) ok = 0;
    for (int p = 0; ok && p < 2; p++) {
      qsort(res[p], (size_t)repeat, sizeof(double), cmp_double);
      qsort(rhs[p], (size_t)repeat, sizeof(double), cmp_double);
      double rs = res[p][repeat / 2], hs = rhs[p][repeat / 2];
      printf("bench=joint_planar scene=%s n=%d mode=%s residual_s=%.4g rhs_s=%.4g fs_s=%.4g "
             "residual_us_per_body=%.4g rhs_us_per_body=%.4g rhs_evals=%ld\n",
             tree ? "tree" : "chain", m->nbody, p ? "planar" : "3d", rs, hs, hs - rs, 1e6 * rs / m->nbody,
             1e6 * hs / m->nbody, nrhs[p]);
    }
    fflush(stdout);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  return 0;
}
