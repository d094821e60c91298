/* kanesim's side of the peer benchmark (issue 6): the `gen chain` planar chain
 * (tip of the last rod at t = 1 s) and the paper's rhombic linkage (θ of rod 1
 * against eq. 83 every 0.01 s over [0, 1] s), through the public library.
 *
 *   peer_kanesim --case chain --n N | --case rhombic --scene FILE
 *                [--settings rtol_1e-6,...] [--reps R] [--ref X,Y] [--limit S]
 *                [--formulation joint|auto|maximal] [--integrator auto|bdf|erk]
 *                [--atol rtol/100|rtol|A]
 *
 * A setting rtol_R runs at rtol R, atol R/100 (`--atol rtol`: atol = R; a
 * number: that atol), with the library's integrator choice (default auto: erk
 * for the chain since issue 16; `--integrator bdf` for IDA). Wall and CPU
 * time of the ks_sim_advance calls alone (scene generation, model compile,
 * ks_sim_create and the initial state excluded), medians over R repeats; the
 * repeats go round all settings in turn. This is the integration alone: against
 * a peer, kanesim is timed as the whole `kanesim run` process, loading and CSV
 * included (bench/peers/harness.sh; issue 16), and that is the number quoted.
 * One line per setting:
 *   peer=kanesim case=chain n=1000 setting=rtol_1e-06 formulation=joint integrator=erk atol=... wall_s=...
 *   cpu_s=... err=... steps=... reps=... tip_x=... tip_y=...
 * err is |tip − ref| (chain, with --ref) or max |θ − θ_exact| (rhombic). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/exact.h"
#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"
#include "peer_util.h"

/* What one run measured. */
typedef struct {
  double wall, cpu, err, tip[2];
  long steps, res_evals;
  int formulation, integrator, timeout;
} run_result;

/* atol of a run at rtol: mode < 0 rtol/100, 0 rtol, > 0 the value atol_value. */
static double atol_for(double rtol, int mode, double atol_value) {
  return mode < 0 ? 1e-2 * rtol : mode == 0 ? rtol : atol_value;
}

/* World position of the far end (body x = +L/2) of body b in the maximal state. */
static void body_tip(const ks_model *m, const ks_sim *s, int b, double half, double tip[2]) {
  const double h[3] = {half, 0, 0};
  double x[3];
  ks_sim_body_point(s, b, h, x);
  tip[0] = x[0];
  tip[1] = x[1];
  (void)m;
}

/* One run of model m at rtol: chain (rhombic = 0) to t = 1 in 20 chunks, or
 * the rhombic linkage through its 101 output times; stops after limit s. */
static int run_once(const ks_model *m, int rhombic, double rtol, double atol, int formulation, int integrator,
                    double limit, run_result *out) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = rtol;
  o.atol = atol;
  o.integrator = integrator;
  o.t_stop = 1.0;
  o.formulation = formulation;
  ks_sim *s = NULL;
  ks_error err = {0};
  memset(out, 0, sizeof *out);
  if (ks_sim_create(m, &o, &s, &err)) {
    fprintf(stderr, "peer_kanesim: %s\n", err.text);
    return -1;
  }
  int col = -1, nc = ks_sim_ncolumns(s), rc = 0;
  double *row = malloc(sizeof(double) * (size_t)nc);
  for (int i = 0; i < nc; i++)
    if (!strcmp(ks_sim_column_name(s, i), "pin1.q")) col = i;
  const double omega = peer_rh_omega();
  int nout = rhombic ? PEER_RH_NOUT : 21;
  double w0 = peer_wall(), c0 = peer_cpu(), e = 0;
  for (int k = 1; k < nout && !rc; k++) {
    double t = rhombic ? 0.01 * k : 0.05 * k;
    rc = ks_sim_advance(s, t, &err);
    if (!rc && rhombic) {
      double th;
      ks_sim_output_row(s, row, &err);
      ks_exact_pendulum(PEER_RH_THETA0, omega, t, &th, NULL, NULL);
      e = fmax(e, fabs(row[col] - th));
    }
    if (peer_wall() - w0 > limit) {
      out->timeout = 1;
      break;
    }
  }
  out->wall = peer_wall() - w0;
  out->cpu = peer_cpu() - c0;
  if (rc) fprintf(stderr, "peer_kanesim: rtol %g: %s\n", rtol, err.text);
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  out->steps = st.steps;
  out->res_evals = st.res_evals;
  out->formulation = st.formulation;
  out->integrator = st.integrator;
  out->err = e;
  body_tip(m, s, m->nbody - 1, rhombic ? 0.25 : 0.5, out->tip);
  free(row);
  ks_sim_free(&s);
  return rc;
}

int main(int argc, char **argv) {
  const char *cas = "chain", *scene = NULL, *form = "joint", *integ = "auto";
  int atol_mode = -1;
  double atol_value = 0;
  char settings_buf[1024] = "rtol_1e-4,rtol_1e-6,rtol_1e-8";
  long n = 10;
  int reps = 5, have_ref = 0;
  double limit = 60, ref[2] = {0, 0};
  for (int i = 1; i + 1 < argc; i += 2) {
    const char *a = argv[i], *v = argv[i + 1];
    if (!strcmp(a, "--case")) cas = v;
    else if (!strcmp(a, "--n")) n = strtol(v, NULL, 10);
    else if (!strcmp(a, "--scene")) scene = v;
    else if (!strcmp(a, "--settings")) snprintf(settings_buf, sizeof settings_buf, "%s", v);
    else if (!strcmp(a, "--reps")) reps = atoi(v);
    else if (!strcmp(a, "--limit")) limit = atof(v);
    else if (!strcmp(a, "--formulation")) form = v;
    else if (!strcmp(a, "--integrator")) integ = v;
    else if (!strcmp(a, "--atol")) {
      atol_mode = !strcmp(v, "rtol/100") ? -1 : !strcmp(v, "rtol") ? 0 : 1;
      atol_value = atof(v);
    }
    else if (!strcmp(a, "--ref")) have_ref = sscanf(v, "%lf,%lf", &ref[0], &ref[1]) == 2;
    else {
      fprintf(stderr, "peer_kanesim: unknown option %s\n", a);
      return 2;
    }
  }
  int rhombic = !strcmp(cas, "rhombic");
  int formulation = !strcmp(form, "maximal") ? KS_FORMULATION_MAXIMAL
                    : !strcmp(form, "auto")  ? KS_FORMULATION_AUTO
                                             : KS_FORMULATION_JOINT;
  int integrator = !strcmp(integ, "bdf") ? KS_INTEGRATOR_BDF : !strcmp(integ, "erk") ? KS_INTEGRATOR_ERK
                                                                                    : KS_INTEGRATOR_AUTO;
  reps = reps < 1 ? 1 : reps > PEER_MAXREP ? PEER_MAXREP : reps;
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  int rc = rhombic ? (scene ? ks_scene_load_file(scene, &sc, &err) : ks_error_set(&err, KS_ERR_ARGUMENT, "--scene missing"))
                   : ks_gen_chain_scene(n, &sc, &err);
  if (rc || ks_model_compile(sc, &m, &err)) {
    fprintf(stderr, "peer_kanesim: %s\n", err.text);
    return 1;
  }
  char *set[PEER_MAXSET];
  int nset = peer_split(settings_buf, set, PEER_MAXSET);
  static double wall[PEER_MAXSET][PEER_MAXREP], cpu[PEER_MAXSET][PEER_MAXREP];
  run_result last[PEER_MAXSET];
  int done[PEER_MAXSET] = {0}, dead[PEER_MAXSET] = {0};
  for (int r = 0; r < reps; r++)
    for (int k = 0; k < nset; k++) {
      if (dead[k]) continue;
      double rtol = peer_setting_value(set[k]);
      if (run_once(m, rhombic, rtol, atol_for(rtol, atol_mode, atol_value), formulation, integrator, limit, &last[k]) ||
          last[k].timeout) {
        dead[k] = 1;
        printf("peer=kanesim case=%s n=%d setting=%s status=%s wall_s=%.4g\n", cas, m->nbody, set[k],
               last[k].timeout ? "over_limit" : "failed", last[k].wall);
        continue;
      }
      wall[k][done[k]] = last[k].wall;
      cpu[k][done[k]++] = last[k].cpu;
    }
  for (int k = 0; k < nset; k++) {
    if (dead[k]) continue;
    run_result *x = &last[k];
    double e = rhombic ? x->err : have_ref ? hypot(x->tip[0] - ref[0], x->tip[1] - ref[1]) : NAN;
    double rtol = peer_setting_value(set[k]);
    printf("peer=kanesim case=%s n=%d setting=%s formulation=%s integrator=%s atol=%.3g wall_s=%.6g cpu_s=%.6g "
           "err=%.3e steps=%ld res_evals=%ld reps=%d tip_x=%.17g tip_y=%.17g\n",
           cas, m->nbody, set[k], ks_formulation_name(x->formulation), ks_integrator_name(x->integrator),
           atol_for(rtol, atol_mode, atol_value), peer_median(wall[k], done[k]),
           peer_median(cpu[k], done[k]), e, x->steps, x->res_evals, done[k], x->tip[0], x->tip[1]);
  }
  ks_model_free(&m);
  ks_scene_free(&sc);
  return 0;
}
