/* Per-step cost of the joint-coordinate engine on the contract's chain
 * (`gen chain`, N rods on revolute joints falling from horizontal), against
 * the maximal-coordinate engine at equal tolerance for the smaller N.
 *
 *   bench_joint_chain [--n N]... [--rtol R] [--atol A] [--t-end T] [--maximal-max N]
 *                     [--newton recursive|every|dense] [--repeat K] [--maximal-repeat K] [--rope]
 *                     [--maximal-fd 0|1]
 *
 * --rope: a 3-D chain of spherical joints instead (bench=joint_rope).
 * --maximal-fd: the maximal path's Newton matrix, 1 coloured differences, 0
 * analytic (engine=maximal_fd / maximal_analytic; default the library's).
 * Defaults: N = 100 1000 10000, rtol 1e-6, atol 1e-8 (the CLI defaults),
 * t_end 0.2 s, maximal engine for N <= 1000, median of 3 repeats (1 for the
 * maximal engine) of the process
 * CPU time of ks_*_advance alone (no output rows; CPU rather than wall time
 * because the machine is shared — both are printed). One line per engine and N:
 *
 *   bench=joint_chain engine=joint n=1000 rtol=1e-06 t_end=0.2 steps=... s_per_step=...
 *   s_per_step_per_body=... newton_iters=... conv_fails=... matrices=... res_evals=... wall_s=...
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream, clock_gettime */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"

/* A 3-D chain of n rods on spherical joints along +x (1 kg, 1 m, the chain's
 * inertia), gravity −y, the last rod flicked sideways: JSON text, caller frees. */
static char *rope_json(long n) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  fprintf(f, "{\"name\": \"rope of %ld rods\", \"gravity\": [0, -9.81, 0], \"bodies\": [", n);
  for (long k = 1; k <= n; k++)
    fprintf(f, "%s{\"name\": \"rod%ld\", \"mass\": 1, \"inertia\": [0.0001, 0.08333333333333333, "
               "0.08333333333333333], \"position\": [%.17g, 0, 0]}",
            k > 1 ? ", " : "", k, k - 0.5);
  fprintf(f, "], \"joints\": [");
  for (long k = 1; k <= n; k++) {
    char parent[32];
    if (k == 1) snprintf(parent, sizeof parent, "ground"); else snprintf(parent, sizeof parent, "rod%ld", k - 1);
    fprintf(f, "%s{\"name\": \"ball%ld\", \"type\": \"spherical\", \"parent\": \"%s\", \"child\": \"rod%ld\", "
               "\"parent_frame\": {\"position\": [%s, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}%s}",
            k > 1 ? ", " : "", k, parent, k, k == 1 ? "0" : "0.5", k == n ? ", \"u0\": [0, 2, 0]" : "");
  }
  fprintf(f, "], \"forces\": []}");
  fclose(f);
  return buf;
}

/* Sort doubles ascending. */
static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* CPU time of this process in seconds (the machine may be shared: wall time
 * counts waiting for a core, CPU time does not). */
static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* One run of one engine: CPU time of the integration (*cpu), its statistics
 * (wall time in st->wall_s). */
static int run_once(const ks_model *m, int joint, const ks_sim_options *o, const char *newton, double t_end,
                    ks_sim_stats *st, double *cpu) {
  ks_error err = {0};
  ks_sim_options oj = *o;
  oj.formulation = joint ? KS_FORMULATION_JOINT : KS_FORMULATION_MAXIMAL;
  if (joint) setenv("KS_JOINT_NEWTON", newton, 1); /* the experiment knob (lib/src/base/tuning.h) */
  ks_sim *s = NULL;
  int rc = ks_sim_create(m, &oj, &s, &err);
  unsetenv("KS_JOINT_NEWTON");
  double c0 = cpu_now();
  if (!rc) rc = ks_sim_advance(s, t_end, &err);
  *cpu = cpu_now() - c0;
  if (s) ks_sim_get_stats(s, st);
  ks_sim_free(&s);
  if (rc) fprintf(stderr, "bench_joint_chain: %s\n", err.text);
  return rc;
}

int main(int argc, char **argv) {
  long ns[32];
  int nn = 0, repeat = 3, maximal_repeat = 1, rope = 0;
  const char *newton = "recursive";
  double rtol = 1e-6, abs_tol = 1e-8, t_end = 0.2;
  long maximal_max = 1000;
  int maximal_fd = -1; /* -1: the library's default Newton matrix for the maximal path */
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--rope")) {
      rope = 1;
      continue;
    }
    if (!v) {
      fprintf(stderr, "bench_joint_chain: %s needs a value\n", a);
      return 2;
    }
    if (!strcmp(a, "--n") && nn < 32) ns[nn++] = strtol(v, NULL, 10);
    else if (!strcmp(a, "--rtol")) rtol = atof(v);
    else if (!strcmp(a, "--atol")) abs_tol = atof(v);
    else if (!strcmp(a, "--t-end")) t_end = atof(v);
    else if (!strcmp(a, "--maximal-max")) maximal_max = strtol(v, NULL, 10);
    else if (!strcmp(a, "--repeat")) repeat = atoi(v);
    else if (!strcmp(a, "--maximal-repeat")) maximal_repeat = atoi(v);
    else if (!strcmp(a, "--maximal-fd")) maximal_fd = atoi(v);
    else if (!strcmp(a, "--newton"))
      newton = !strcmp(v, "dense") ? "dense" : !strcmp(v, "every") ? "every" : "recursive";
    else {
      fprintf(stderr, "bench_joint_chain: unknown option %s\n", a);
      return 2;
    }
    i++;
  }
  if (!nn) {
    ns[0] = 100, ns[1] = 1000, ns[2] = 10000;
    nn = 3;
  }
  if (repeat < 1) repeat = 1;
  for (int k = 0; k < nn; k++) {
    ks_scene *sc = NULL;
    ks_model *m = NULL;
    ks_error err = {0};
    char *text = rope ? rope_json(ns[k]) : NULL;
    int rc = rope ? (text ? ks_scene_load_string(text, "<rope>", &sc, &err) : KS_ERR_MEMORY)
                  : ks_gen_chain_scene(ns[k], &sc, &err);
    free(text);
    if (rc || ks_model_compile(sc, &m, &err)) {
      fprintf(stderr, "bench_joint_chain: %s\n", err.text);
      return 1;
    }
    ks_sim_options o;
    ks_sim_options_default(&o);
    o.rtol = rtol;
    o.atol = abs_tol;
    o.t_stop = t_end;
    if (maximal_fd >= 0) o.fd_jacobian = maximal_fd; /* the joint engine ignores it */
    for (int joint = 1; joint >= 0; joint--) {
      if (!joint && ns[k] > maximal_max) continue;
      double wall[64], cpu[64];
      ks_sim_stats st;
      memset(&st, 0, sizeof st);
      int ok = 1, nr = joint ? repeat : maximal_repeat;
      nr = nr < 1 ? 1 : nr > 64 ? 64 : nr;
      for (int r = 0; r < nr && ok; r++) {
        if (run_once(m, joint, &o, newton, t_end, &st, &cpu[r])) ok = 0;
        wall[r] = st.wall_s;
      }
      if (!ok) continue;
      qsort(wall, (size_t)nr, sizeof(double), cmp_double);
      qsort(cpu, (size_t)nr, sizeof(double), cmp_double);
      double med = cpu[nr / 2], sps = st.steps ? med / st.steps : 0;
      printf("bench=%s engine=%s%s n=%ld rtol=%g t_end=%g steps=%ld s_per_step=%.4g "
             "s_per_step_per_body=%.4g newton_iters=%ld conv_fails=%ld matrices=%ld res_evals=%ld cpu_s=%.4g "
             "wall_s=%.4g\n",
             rope ? "joint_rope" : "joint_chain", joint ? "joint" : "maximal",
             joint || maximal_fd < 0 ? "" : o.fd_jacobian ? "_fd" : "_analytic", ns[k], rtol, t_end, st.steps, sps, sps / ns[k], st.newton_iters,
             st.newton_fails, st.jac_evals, st.res_evals, med, wall[nr / 2]);
      fflush(stdout);
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  return 0;
}
