/* Run time against error on the maximal path (issue #3): the paper's rhombic
 * linkage (error of θ against eq. 83 every 0.01 s over [0, 1] s) and a planar
 * chain of 10 rods from `gen chain` (error of the tip of the last rod against a
 * maximal-path run at rtol 1e-12, atol 1e-14, every 0.01 s over [0, 1] s), for
 * rtol = 1e-4 .. 1e-10 (atol = rtol / 100); the chain on both formulations.
 * Wall time is the median of the repeats.
 *
 *   bench_work_precision SCENE_DIR [--reps N] [--table FILE]
 * prints one line per measurement:
 *   bench=work_precision case=... rtol=... wall_s=... steps=... res_evals=... jac_evals=... error=... */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/exact.h"
#include "kanesim/model.h"
#include "kanesim/sim.h"

#define NOUT 101

/* One run: the tracked quantity at the 101 output times, and its statistics. */
static int run_case(const ks_model *m, double rtol, double atol, int which, int formulation,
                    double out[NOUT][2], ks_sim_stats *st) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.formulation = formulation;
  o.rtol = rtol;
  o.atol = atol;
  o.t_stop = 1.0;
  ks_sim *s = NULL;
  ks_error err = {0};
  if (ks_sim_create(m, &o, &s, &err)) {
    fprintf(stderr, "%s\n", err.text);
    return -1;
  }
  int col = -1;
  double *row = malloc(sizeof(double) * (size_t)ks_sim_ncolumns(s));
  for (int i = 0; i < ks_sim_ncolumns(s); i++)
    if (!strcmp(ks_sim_column_name(s, i), "pin1.q")) col = i;
  int rc = 0;
  for (int k = 0; k < NOUT && !rc; k++) {
    if (k > 0) rc = ks_sim_advance(s, 0.01 * k, &err);
    if (rc) break;
    if (which == 0) { /* θ of the rhombic linkage */
      ks_sim_output_row(s, row, &err);
      out[k][0] = row[col];
      out[k][1] = 0;
    } else { /* tip of the last rod */
      const double half[3] = {0.5, 0, 0};
      double tip[3];
      ks_sim_body_point(s, m->nbody - 1, half, tip);
      out[k][0] = tip[0];
      out[k][1] = tip[1];
    }
  }
  if (rc) fprintf(stderr, "rtol %g: %s\n", rtol, err.text);
  ks_sim_get_stats(s, st);
  free(row);
  ks_sim_free(&s);
  return rc;
}

/* Compare doubles for qsort. */
static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Load and compile a scene file. */
static ks_model *load(const char *path, ks_scene **s) {
  ks_error err = {0};
  ks_model *m = NULL;
  if (ks_scene_load_file(path, s, &err) || ks_model_compile(*s, &m, &err)) {
    fprintf(stderr, "%s\n", err.text);
    return NULL;
  }
  return m;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: bench_work_precision SCENE_DIR [--reps N] [--table FILE]\n");
    return 2;
  }
  int reps = 5;
  const char *table = NULL;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
    if (!strcmp(argv[i], "--table")) table = argv[i + 1];
  }
  char path[4096];
  ks_scene *s1 = NULL, *s2 = NULL;
  snprintf(path, sizeof path, "%s/rhombic_linkage.json", argv[1]);
  ks_model *rhombic = load(path, &s1);
  /* the chain from the generator, through a temporary file */
  char tmpl[] = "/tmp/kanesim_chain10_XXXXXX";
  int fd = mkstemp(tmpl);
  FILE *f = fdopen(fd, "w");
  ks_gen_chain_write(f, 10);
  fclose(f);
  ks_model *chain = load(tmpl, &s2);
  remove(tmpl);
  if (!rhombic || !chain) return 1;
  FILE *tf = table ? fopen(table, "w") : NULL;
  if (tf) {
    fprintf(tf, "| case | formulation | rtol | wall time (ms, median of %d) | steps | residual evals | Jacobian evals | max error |\n", reps);
    fprintf(tf, "|---|---|---|---|---|---|---|---|\n");
  }
  static double ref[NOUT][2], got[NOUT][2];
  ks_sim_stats st;
  const double omega = sqrt(6 * 9.81 / (5 * 0.5)), theta0 = 0.3490658503988659;
  for (int k = 0; k < NOUT; k++) {
    ks_exact_pendulum(theta0, omega, 0.01 * k, &ref[k][0], NULL, NULL);
    ref[k][1] = 0;
  }
  for (int which = 0; which < 3; which++) {
    const ks_model *m = which ? chain : rhombic;
    const char *name = which == 0 ? "rhombic_theta" : which == 1 ? "chain10_tip" : "chain10_tip";
    int form = which == 2 ? KS_FORMULATION_JOINT : KS_FORMULATION_MAXIMAL;
    if (which == 1 && run_case(m, 1e-12, 1e-14, 1, KS_FORMULATION_MAXIMAL, ref, &st)) return 1;
    for (int e = 4; e <= 10; e++) {
      double rtol = pow(10.0, -e), wall[64];
      double err = 0;
      int n = reps < 64 ? reps : 64;
      for (int r = 0; r < n; r++) {
        if (run_case(m, rtol, rtol * 1e-2, which ? 1 : 0, form, got, &st)) break;
        wall[r] = st.wall_s;
      }
      for (int k = 0; k < NOUT; k++)
        err = fmax(err, hypot(got[k][0] - ref[k][0], got[k][1] - ref[k][1]));
      qsort(wall, (size_t)n, sizeof(double), cmp);
      const char *fname = ks_formulation_name(form);
      printf("bench=work_precision case=%s formulation=%s rtol=%.0e wall_s=%.6f steps=%ld res_evals=%ld "
             "jac_evals=%ld error=%.3e reps=%d\n", name, fname, rtol, wall[n / 2], st.steps, st.res_evals,
             st.jac_evals, err, n);
      if (tf)
        fprintf(tf, "| %s | %s | %.0e | %.3f | %ld | %ld | %ld | %.2e |\n", name, fname, rtol, 1e3 * wall[n / 2],
                st.steps, st.res_evals, st.jac_evals, err);
      fflush(stdout);
    }
  }
  if (tf) fclose(tf);
  ks_model_free(&rhombic);
  ks_model_free(&chain);
  ks_scene_free(&s1);
  ks_scene_free(&s2);
  return 0;
}
