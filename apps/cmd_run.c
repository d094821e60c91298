/* kanesim run: simulate a scene and write its trajectory. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <time.h>
#include <unistd.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "commands.h"
#include "kanesim/exact.h"
#include "kanesim/sim.h"
#include "kanesim/sink.h"
#include "scene_cli.h"

/* Options of the run command. */
typedef struct {
  const char *scene, *output, *formulation, *ordering, *integrator;
  double t_end, dt_out, rtol, atol;
  int threads, reactions, stats, quiet;
  int no_planar; /* --no-planar: the 3-D maximal path even for a planar scene */
} run_args;

static volatile int interrupted = 0; /* set by the signal handler; int stores are atomic here */

/* SIGINT/SIGTERM: finish the current row, then stop. */
static void on_signal(int sig) { interrupted = sig; }

/* The error line of a run stopped by signal sig at time t after writing
 * rows; returns the exit status 128 + sig (130 for SIGINT, 143 for SIGTERM). */
static int interrupted_status(int sig, double t, long rows) {
  ks_cli_error("interrupted by signal %d at t = %.9g; %ld rows written", sig, t, rows);
  return 128 + sig;
}

/* Parse a positive finite number for option opt. */
static int parse_positive(const char *opt, const char *text, double *out) {
  char *end = NULL;
  double v = text ? strtod(text, &end) : 0;
  if (!text || end == text || *end || !isfinite(v) || v <= 0)
    return ks_cli_error("run: %s needs a positive number, got '%s'", opt, text ? text : "");
  *out = v;
  return 0;
}

/* Parse the command line of `run`. */
static int parse_args(int argc, char **argv, run_args *a) {
  memset(a, 0, sizeof *a);
  a->formulation = "auto";
  a->integrator = "auto";
  a->threads = 1;
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i];
    const char *val = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(o, "--t-end")) { if (parse_positive(o, val, &a->t_end)) return 1; i++; }
    else if (!strcmp(o, "--dt-out")) { if (parse_positive(o, val, &a->dt_out)) return 1; i++; }
    else if (!strcmp(o, "--rtol")) { if (parse_positive(o, val, &a->rtol)) return 1; i++; }
    else if (!strcmp(o, "--atol")) { if (parse_positive(o, val, &a->atol)) return 1; i++; }
    else if (!strcmp(o, "-o") || !strcmp(o, "--output")) {
      if (!val) return ks_cli_error("run: %s needs a file name ('-' for stdout)", o);
      a->output = val; i++;
    } else if (!strcmp(o, "--threads")) {
      double t = 0;
      if (parse_positive(o, val, &t) || t != floor(t) || t > 1024)
        return val ? ks_cli_error("run: --threads needs a whole number 1..1024") : 1;
      a->threads = (int)t; i++;
    } else if (!strcmp(o, "--formulation")) {
      if (!val || (strcmp(val, "joint") && strcmp(val, "maximal") && strcmp(val, "auto")))
        return ks_cli_error("run: --formulation must be joint, maximal or auto");
      a->formulation = val; i++;
    } else if (!strcmp(o, "--integrator")) {
      if (!val || (strcmp(val, "bdf") && strcmp(val, "erk") && strcmp(val, "auto")))
        return ks_cli_error("run: --integrator must be bdf, erk or auto");
      a->integrator = val; i++;
    } else if (!strcmp(o, "--ordering")) {
      if (!val || ks_ordering_parse_name(val) < 0)
        return ks_cli_error("run: --ordering must be auto, metis, amd, colamd or natural");
      a->ordering = val; i++;
    } else if (!strcmp(o, "--reactions")) a->reactions = 1;
    else if (!strcmp(o, "--stats")) a->stats = 1;
    else if (!strcmp(o, "--quiet")) a->quiet = 1;
    else if (!strcmp(o, "--no-planar")) a->no_planar = 1;
    else if (o[0] == '-' && o[1]) return ks_cli_error("run: unknown option '%s'", o);
    else if (!a->scene) a->scene = o;
    else return ks_cli_error("run: more than one scene given ('%s', '%s')", a->scene, o);
  }
  return 0;
}

/* The number of output rows into *nrows: times k·dt for k = 0.. while below
 * t_end, then t_end. Counted in double; more rows than a double counts
 * exactly (2^53) or than a long holds is an error. A k·dt within 1e-12 of
 * t_end (relative) is t_end itself, within 1e-3 dt when there are more than
 * 10^9 rows (else the margin would add rows after t_end). Returns 0, or 1
 * after an error line. */
static int count_rows(double t_end, double dt, long *nrows) {
  double r = t_end / dt;
  double n = r < 1e9 ? floor(r * (1 + 1e-12)) : floor(r + 1e-3);
  const double max_rows = fmin(0x1p53, (double)(LONG_MAX / 2));
  if (!(n < max_rows))
    return ks_cli_error("run: t_end %g / dt_out %g gives %.3g output rows, more than %.0f", t_end,
                        dt, n, max_rows);
  if (n * dt < t_end * (1 - 1e-12)) n++;
  *nrows = (long)n + 1;
  return 0;
}

/* Time of output row k. */
static double row_time(long k, long nrows, double t_end, double dt) {
  return k == nrows - 1 ? t_end : k * dt;
}

/* First non-finite entry of a row, -1 if none. */
static int first_nonfinite(const double *row, int n) {
  for (int i = 0; i < n; i++)
    if (!isfinite(row[i])) return i;
  return -1;
}

/* Monotonic seconds. */
static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Progress on stderr while it is a terminal (at most five updates a second):
 * simulated time, percent, steps per second, time left. final: end the line. */
static void progress(const ks_sim *s, double t, double t_end, double start, double *last, int final) {
  double now = now_s();
  if (!final && now - *last < 0.2) return;
  *last = now;
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  double el = now - start, frac = t_end > 0 ? t / t_end : 1;
  double left = frac > 0 ? el * (1 - frac) / frac : 0;
  fprintf(stderr, "\r  t = %.4g / %.4g s  %5.1f %%  %.0f steps/s  %.0f s left   ", t, t_end, 100 * frac,
          el > 0 ? st.steps / el : 0.0, left);
  if (final) fputc('\n', stderr);
  fflush(stderr);
}

/* Print the statistics as stat.NAME=VALUE lines. */
static void print_stats(const ks_sim *s) {
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  fprintf(stderr, "stat.steps=%ld\nstat.res_evals=%ld\nstat.jac_evals=%ld\n", st.steps, st.res_evals, st.jac_evals);
  fprintf(stderr, "stat.lin_setups=%ld\nstat.newton_iters=%ld\nstat.newton_fails=%ld\n", st.lin_setups,
          st.newton_iters, st.newton_fails);
  fprintf(stderr, "stat.error_test_fails=%ld\nstat.accel_solves=%ld\nstat.jac_colours=%ld\n",
          st.error_test_fails, st.accel_solves, st.colours);
  fprintf(stderr, "stat.wall_s=%.6g\nstat.max_position_violation=%.3g\nstat.max_velocity_violation=%.3g\n",
          st.wall_s, st.max_position_violation, st.max_velocity_violation);
  fprintf(stderr, "stat.rank_checks=%ld\nstat.rank_switches=%ld\n", st.rank_checks, st.rank_switches);
  fprintf(stderr, "stat.tolerance_relaxations=%ld\n", st.tolerance_relaxations);
  fprintf(stderr, "stat.t_end=%.17g\nstat.formulation=%s\n", st.t, ks_formulation_name(st.formulation));
  fprintf(stderr, "stat.planar=%d\n", st.planar);
  fprintf(stderr, "stat.integrator=%s\n", ks_integrator_name(st.integrator));
}

/* Index of column name, -1 if absent. */
static int column_index(const ks_sim *s, const char *name) {
  for (int i = 0; i < ks_sim_ncolumns(s); i++)
    if (!strcmp(ks_sim_column_name(s, i), name)) return i;
  return -1;
}

/* The paper's Table 1 (θ of rod 1, at t = 0.1, 0.2, .., 1.0) beside the
 * exact solution of eq. (83); other times without the paper's columns. */
static void print_table1(const double *rows, int ncol, long nrows, const ks_sim *s) {
  static const double paper[10][3] = {
      {0.3095, -0.7758, -7.172}, {0.1997, -1.380, -4.670}, {0.0440, -1.672, -1.037},
      {-0.1217, -1.578, 2.858},  {-0.2595, -1.124, 6.041}, {-0.3381, -0.4178, 7.809},
      {-0.3400, 0.3799, 7.851},  {-0.2649, 1.094, 6.163},  {-0.1293, 1.564, 3.036},
      {0.0360, 1.676, -0.8461}};
  int iq = column_index(s, "pin1.q");
  const double l = 0.5, g = 9.81, theta0 = 0.3490658503988659;
  double omega = sqrt(6 * g / (5 * l));
  printf("rhombic linkage (PUTD paper, example 2): theta of rod 1, kanesim vs exact eq. (83) vs paper Table 1\n");
  printf("%5s  %10s %10s %10s   %10s %10s %10s   %8s %8s %8s\n", "t", "theta", "theta'", "theta''",
         "exact", "exact'", "exact''", "paper", "paper'", "paper''");
  for (long k = 0; k < nrows; k++) {
    const double *r = rows + (size_t)k * ncol;
    double th, thd, thdd;
    ks_exact_pendulum(theta0, omega, r[0], &th, &thd, &thdd);
    printf("%5.2f  %10.6f %10.6f %10.5f   %10.6f %10.6f %10.5f", r[0], r[iq], r[iq + 1], r[iq + 2], th, thd, thdd);
    long p = lround(10 * r[0]) - 1; /* the paper's row at t = 0.1 (p + 1) */
    if (p >= 0 && p < 10 && fabs(r[0] - 0.1 * (double)(p + 1)) < 1e-9)
      printf("   %8.4f %8.4f %8.4f", paper[p][0], paper[p][1], paper[p][2]);
    printf("\n");
  }
}

/* A short human-readable table: time, then each joint's coordinates, rates, accelerations. */
static void print_table(const double *rows, int ncol, long nrows, const ks_sim *s) {
  int shown = ncol;
  int limit = 1 + 3 * 6; /* t and about six joints */
  if (shown > limit) shown = limit;
  for (int i = 0; i < shown; i++) printf(i ? " %14s" : "%10s", ks_sim_column_name(s, i));
  printf("\n");
  for (long k = 0; k < nrows; k++) {
    const double *r = rows + (size_t)k * ncol;
    for (int i = 0; i < shown; i++) printf(i ? " %14.6g" : "%10.4g", r[i]);
    printf("\n");
  }
  if (shown < ncol)
    printf("(%d more columns; -o FILE writes them all as CSV)\n", ncol - shown);
}

/* kanesim run [SCENE] [options] */
int ks_cmd_run(int argc, char **argv) {
  run_args a;
  if (parse_args(argc, argv, &a)) return 1;
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  if (ks_cli_load(a.scene, &scene, &model)) return 1;
  omp_set_num_threads(a.threads);
  double t_end = a.t_end > 0 ? a.t_end : scene->has_t_end ? scene->t_end : 1.0;
  double dt = a.dt_out > 0 ? a.dt_out : scene->has_dt_out ? scene->dt_out : 0.01;
  int table1 = !a.scene && !a.output;
  if (!a.output) dt = table1 ? 0.1 : t_end / 10; /* the short table: about ten times */
  ks_sim_options o;
  ks_sim_options_default(&o);
  if (a.rtol > 0) o.rtol = a.rtol;
  if (a.atol > 0) o.atol = a.atol;
  o.threads = a.threads;
  o.reactions = a.reactions;
  o.no_planar = a.no_planar;
  o.t_stop = t_end;
  o.cancel = &interrupted;
  o.ordering = a.ordering ? ks_ordering_parse_name(a.ordering) : 0;
  o.formulation = !strcmp(a.formulation, "joint")     ? KS_FORMULATION_JOINT
                  : !strcmp(a.formulation, "maximal") ? KS_FORMULATION_MAXIMAL
                                                      : KS_FORMULATION_AUTO;
  o.integrator = !strcmp(a.integrator, "bdf") ? KS_INTEGRATOR_BDF
                 : !strcmp(a.integrator, "erk") ? KS_INTEGRATOR_ERK
                                                : KS_INTEGRATOR_AUTO;
  ks_sim *sim = NULL;
  ks_error err = {0};
  int status = 0;
  ks_sink *out = NULL;
  double *rows = NULL, *row = NULL;
  if (ks_sim_create(model, &o, &sim, &err)) {
    status = ks_cli_error("%s", err.text);
    goto done;
  }
  int ncol = ks_sim_ncolumns(sim);
  long nrows = 0;
  if (count_rows(t_end, dt, &nrows)) {
    status = 1;
    goto done;
  }
  if (a.output) {
    if (ks_sink_open_csv(a.output, ncol, &out, &err)) {
      status = ks_cli_error(err.code == KS_ERR_IO ? "run: %s" : "%s", err.text);
      goto done;
    }
    if (ks_sink_header(out, sim, &err)) {
      status = ks_cli_error("%s", err.text);
      goto done;
    }
    row = malloc(sizeof(double) * (size_t)ncol);
  } else { /* the table: every row kept for printing at the end */
    int fits = (size_t)nrows <= SIZE_MAX / sizeof(double) / (size_t)ncol;
    rows = fits ? malloc(sizeof(double) * (size_t)ncol * (size_t)nrows) : NULL;
    if (!rows) {
      status = ks_cli_error("run: out of memory for the table of %ld rows x %d columns (%.3g GB); -o FILE writes "
                            "the rows as they are computed", nrows, ncol, 8e-9 * (double)nrows * ncol);
      goto done;
    }
  }
  if (!row && !rows) {
    status = ks_cli_error("run: out of memory");
    goto done;
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  long written = 0;
  int show_progress = !a.quiet && isatty(2);
  double start = now_s(), last = 0;
  for (long k = table1 ? 1 : 0; k < nrows; k++) {
    double t = row_time(k, nrows, t_end, dt);
    if (k > 0 && ks_sim_advance(sim, t, &err)) {
      if (interrupted)
        status = interrupted_status(interrupted, ks_sim_time(sim), written);
      else
        status = ks_cli_error("%s", err.text);
      break;
    }
    double *r = row ? row : rows + (size_t)written * ncol;
    if (ks_sim_output_row(sim, r, &err)) {
      status = ks_cli_error("%s", err.text);
      break;
    }
    int bad = first_nonfinite(r, ncol);
    if (bad >= 0) {
      status = ks_cli_error("%s: non-finite %s at t = %.9g; the integration diverged there",
                            scene->source, ks_sim_column_name(sim, bad), t);
      break;
    }
    if (out && ks_sink_row(out, r, &err)) {
      status = ks_cli_error("%s; stopped at t = %.9g, %ld rows written", err.text, t, written);
      break;
    }
    written++;
    if (show_progress) progress(sim, t, t_end, start, &last, k == nrows - 1);
    if (interrupted) {
      status = interrupted_status(interrupted, t, written);
      break;
    }
  }
  if (!out && status == 0) { /* the table; main() reports a failed write to stdout */
    if (table1)
      print_table1(rows, ncol, written, sim);
    else
      print_table(rows, ncol, written, sim);
  }
  if (a.stats) print_stats(sim);
done:
  if (ks_sink_close(&out, &err) && status == 0) status = ks_cli_error("%s", err.text);
  free(row);
  free(rows);
  ks_sim_free(&sim);
  ks_model_free(&model);
  ks_scene_free(&scene);
  return status;
}
