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
#include <sys/time.h>

#include "cli_opts.h"
#include "commands.h"
#include "kanesim/exact.h"
#include "kanesim/sim.h"
#include "kanesim/sink.h"
#include "scene_cli.h"

static const char run_usage[] =
    "usage: kanesim run [SCENE] [options]\n"
    "Simulate SCENE and write its trajectory: the CSV of every output time with -o,\n"
    "else a short table on stdout. SCENE: a .json file, '-' (JSON on standard input),\n"
    "gen:NAME:KEY=V.. (a generated scene built in memory: gen:chain:n=N,\n"
    "gen:tree:depth=D:branching=B, gen:ladder:n=N, gen:fourbars:n=N, gen:rope:n=N,\n"
    "gen:ropeladder:n=N; layouts: kanesim gen --help), or none (the embedded rhombic\n"
    "linkage of the PUTD paper, printed beside its exact solution).\n"
    "Every option also as --opt=value.\n"
    "  --t-end T            end time (default: the scene's, else 1.0)\n"
    "  --rtol R, --atol A   integrator tolerances (defaults 1e-6, 1e-8; a warning outside\n"
    "                       [1e-14, 1e-1])\n"
    "  --dt-out D           output interval (default: the scene's, else 0.01; the table\n"
    "                       without it: about ten evenly spaced times)\n"
    "  -o, --output FILE    write the rows there: HDF5 for FILE.h5 / FILE.hdf5, CSV otherwise\n"
    "                       ('-' = stdout); never onto the scene itself\n"
    "  --reactions          add the joint-load columns\n"
    "  --poses              add each body's orientation BODY.qw BODY.qx BODY.qy BODY.qz\n"
    "  --energy             add the kinetic and potential energy T, V (last)\n"
    "  --threads N          OpenMP threads (default 1; a warning above the cores available)\n"
    "  --formulation F      joint | maximal | reduced | auto (default auto; reduced: joint\n"
    "                       coordinates with the loop closures eliminated where they close, O(N))\n"
    "  --integrator I       bdf | erk | auto (default auto: bdf; erk runs on the joint path, and\n"
    "                       check's integrator_reason says whether a scene is stiff)\n"
    "  --no-planar          the maximal path in 3-D even for a planar scene\n"
    "  --ordering O         KLU ordering of the maximal path: auto (COLAMD) | metis | amd |\n"
    "                       colamd | natural\n"
    "  --max-rows N         write at most the first N rows (the run stops there)\n"
    "  --force              write an output estimated above 1 GB (refused otherwise;\n"
    "                       character devices such as /dev/null are not counted)\n"
    "  --strict             an unknown key in the scene is an error, not a warning\n"
    "  --stats              integrator statistics on stderr (stat.NAME=VALUE)\n"
    "  --progress[=S]       a progress line on stderr every S seconds of wall time, also\n"
    "                       between output rows (default: on while stderr is a terminal,\n"
    "                       every 0.2 s there; elsewhere every 2 s, one line each)\n"
    "  --no-progress, --quiet   no progress line\n"
    "  -h, --help           this text;  -V, --version  the version\n"
    "Exit status 0; 1 after an error (one 'error:' line); 130 / 143 after SIGINT /\n"
    "SIGTERM, every row computed before it written.\n";

/* Options of the run command. */
typedef struct {
  const char *scene, *output, *formulation, *ordering, *integrator;
  double t_end, dt_out, rtol, atol;
  int threads, reactions, stats;
  int poses, energy; /* --poses, --energy: the optional column groups */
  int no_planar;     /* --no-planar: the 3-D maximal path even for a planar scene */
  int progress;      /* -1 default (a terminal), 0 off, 1 on */
  double progress_s; /* --progress=S: the period (0: the default) */
  int force;         /* --force: outputs above 1 GB */
  long max_rows;     /* --max-rows N (0: no cap) */
  int strict;        /* --strict: unknown scene keys are errors */
} run_args;

/* The library's cancel flag (ks_sim_options.cancel): set by a stop signal
 * and by the progress timer; the advance returns, and the run loop decides. */
static volatile int cancel_flag = 0;
static volatile int stop_sig = 0; /* SIGINT / SIGTERM received; int stores are atomic here */
static volatile int tick = 0;     /* the progress period passed */

/* SIGINT/SIGTERM: finish the current row, then stop. */
static void on_signal(int sig) {
  stop_sig = sig;
  cancel_flag = 1;
}

/* SIGALRM: time for a progress line. */
static void on_alarm(int sig) {
  (void)sig;
  tick = 1;
  cancel_flag = 1;
}

/* The error line of a run stopped by signal sig at time t after writing
 * rows; returns the exit status 128 + sig (130 for SIGINT, 143 for SIGTERM). */
static int interrupted_status(int sig, double t, long rows) {
  ks_cli_error("interrupted by signal %d at t = %.9g; %ld rows written", sig, t, rows);
  return 128 + sig;
}

enum {
  OPT_T_END = 256, OPT_DT_OUT, OPT_RTOL, OPT_ATOL, OPT_REACTIONS, OPT_THREADS, OPT_FORMULATION,
  OPT_INTEGRATOR, OPT_ORDERING, OPT_NO_PLANAR, OPT_STATS, OPT_QUIET, OPT_PROGRESS, OPT_NO_PROGRESS,
  OPT_FORCE, OPT_MAX_ROWS, OPT_POSES, OPT_ENERGY, OPT_STRICT
};

static const struct option run_long[] = {
    {"t-end", required_argument, NULL, OPT_T_END},
    {"dt-out", required_argument, NULL, OPT_DT_OUT},
    {"rtol", required_argument, NULL, OPT_RTOL},
    {"atol", required_argument, NULL, OPT_ATOL},
    {"output", required_argument, NULL, 'o'},
    {"reactions", no_argument, NULL, OPT_REACTIONS},
    {"poses", no_argument, NULL, OPT_POSES},
    {"energy", no_argument, NULL, OPT_ENERGY},
    {"threads", required_argument, NULL, OPT_THREADS},
    {"formulation", required_argument, NULL, OPT_FORMULATION},
    {"integrator", required_argument, NULL, OPT_INTEGRATOR},
    {"ordering", required_argument, NULL, OPT_ORDERING},
    {"no-planar", no_argument, NULL, OPT_NO_PLANAR},
    {"stats", no_argument, NULL, OPT_STATS},
    {"quiet", no_argument, NULL, OPT_QUIET},
    {"progress", optional_argument, NULL, OPT_PROGRESS},
    {"no-progress", no_argument, NULL, OPT_NO_PROGRESS},
    {"force", no_argument, NULL, OPT_FORCE},
    {"max-rows", required_argument, NULL, OPT_MAX_ROWS},
    {"strict", no_argument, NULL, OPT_STRICT},
    {"help", no_argument, NULL, 'h'},
    {"version", no_argument, NULL, 'V'},
    {NULL, 0, NULL, 0}};

/* One of the words allowed for option opt, or an error line. */
static int pick(const char *opt, const char *val, const char *const *allowed, const char *list, const char **out) {
  for (int i = 0; allowed[i]; i++)
    if (!strcmp(val, allowed[i])) {
      *out = allowed[i];
      return 0;
    }
  return ks_cli_error("run: %s must be %s, got '%s'", opt, list, val);
}

/* Parse the command line of `run`: 0, 1 after an error line, 2 after the help or version. */
static int parse_args(int argc, char **argv, run_args *a) {
  static const char *const forms[] = {"joint", "maximal", "reduced", "auto", NULL};
  static const char *const integs[] = {"bdf", "erk", "auto", NULL};
  static const char *const orders[] = {"auto", "metis", "amd", "colamd", "natural", NULL};
  const ks_optspec spec = {"run", run_long, "ho:V", 0};
  memset(a, 0, sizeof *a);
  a->formulation = "auto";
  a->integrator = "auto";
  a->threads = 1;
  a->progress = -1;
  if (ks_opt_prescan(&spec, argc, argv)) return 1;
  int started = 0, c;
  long n;
  while ((c = ks_opt_next(&spec, argc, argv, &started)) != -1) {
    const char *v = optarg;
    switch (c) {
    case 1:
      if (a->scene) return ks_cli_error("run: more than one scene given ('%s', '%s')", a->scene, v);
      a->scene = v;
      break;
    case OPT_T_END: if (ks_opt_positive("run", "--t-end", v, &a->t_end)) return 1; break;
    case OPT_DT_OUT: if (ks_opt_positive("run", "--dt-out", v, &a->dt_out)) return 1; break;
    case OPT_RTOL: if (ks_opt_positive("run", "--rtol", v, &a->rtol)) return 1; break;
    case OPT_ATOL: if (ks_opt_positive("run", "--atol", v, &a->atol)) return 1; break;
    case 'o': a->output = v; break;
    case OPT_THREADS:
      if (ks_opt_count("run", "--threads", v, 1, 1024, &n)) return 1;
      a->threads = (int)n;
      break;
    case OPT_FORMULATION:
      if (pick("--formulation", v, forms, "joint, maximal, reduced or auto", &a->formulation)) return 1;
      break;
    case OPT_INTEGRATOR:
      if (pick("--integrator", v, integs, "bdf, erk or auto", &a->integrator)) return 1;
      break;
    case OPT_ORDERING:
      if (pick("--ordering", v, orders, "auto, metis, amd, colamd or natural", &a->ordering)) return 1;
      break;
    case OPT_REACTIONS: a->reactions = 1; break;
    case OPT_POSES: a->poses = 1; break;
    case OPT_ENERGY: a->energy = 1; break;
    case OPT_STATS: a->stats = 1; break;
    case OPT_QUIET:
    case OPT_NO_PROGRESS: a->progress = 0; break;
    case OPT_PROGRESS:
      a->progress = 1;
      if (v && ks_opt_positive("run", "--progress", v, &a->progress_s)) return 1;
      break;
    case OPT_NO_PLANAR: a->no_planar = 1; break;
    case OPT_FORCE: a->force = 1; break;
    case OPT_STRICT: a->strict = 1; break;
    case OPT_MAX_ROWS:
      if (ks_opt_count("run", "--max-rows", v, 1, LONG_MAX, &a->max_rows)) return 1;
      break;
    case 'h': fputs(run_usage, stdout); return 2;
    case 'V': ks_cli_print_version(); return 2;
    default: return 1; /* '?': its line is printed */
    }
  }
  for (int i = optind; i < argc; i++) { /* after "--" */
    if (a->scene) return ks_cli_error("run: more than one scene given ('%s', '%s')", a->scene, argv[i]);
    a->scene = argv[i];
  }
  return 0;
}

/* Warnings for settings that run but are likely mistakes: one line each. */
static void warn_settings(const run_args *a) {
  int cores = ks_opt_cores();
  if (a->threads > cores)
    ks_cli_warning("run: --threads %d is more than the %d core%s this process may use; the threads will take "
                   "turns on %s", a->threads, cores, cores == 1 ? "" : "s", cores == 1 ? "it" : "them");
  const double tol[2] = {a->rtol, a->atol};
  const char *name[2] = {"--rtol", "--atol"};
  for (int i = 0; i < 2; i++) {
    if (tol[i] <= 0) continue; /* not given */
    if (tol[i] < 1e-14)
      ks_cli_warning("run: %s %g is below 1e-14, outside [1e-14, 1e-1]: double precision cannot meet it "
                     "(the steps will shrink or fail)", name[i], tol[i]);
    else if (tol[i] > 1e-1)
      ks_cli_warning("run: %s %g is above 1e-1, outside [1e-14, 1e-1]: the results will have no accurate digit",
                     name[i], tol[i]);
  }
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

/* The progress report: on a terminal one line redrawn in place, elsewhere a
 * line each period. */
typedef struct {
  int on, tty;
  double period, start, t_goal;
  int shown; /* a terminal line is on screen (not ended by a newline) */
} progress_state;

/* Start the progress timer (SIGALRM every p->period seconds). */
static void progress_start(progress_state *p) {
  p->start = now_s();
  if (!p->on) return;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_alarm;
  sa.sa_flags = SA_RESTART;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGALRM, &sa, NULL);
  struct itimerval it;
  it.it_interval.tv_sec = (time_t)p->period;
  it.it_interval.tv_usec = (suseconds_t)((p->period - floor(p->period)) * 1e6);
  if (it.it_interval.tv_sec == 0 && it.it_interval.tv_usec == 0) it.it_interval.tv_usec = 1;
  it.it_value = it.it_interval;
  setitimer(ITIMER_REAL, &it, NULL);
}

/* Stop the progress timer. */
static void progress_stop(const progress_state *p) {
  if (!p->on) return;
  struct itimerval it;
  memset(&it, 0, sizeof it);
  setitimer(ITIMER_REAL, &it, NULL);
}

/* One progress report at simulated time t (final: the run's last). */
static void progress_print(progress_state *p, const ks_sim *s, double t, int final) {
  if (!p->on) return;
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  double el = now_s() - p->start, frac = p->t_goal > 0 ? fmin(t / p->t_goal, 1.0) : 1;
  double left = frac > 0 ? el * (1 - frac) / frac : 0;
  if (p->tty) {
    fprintf(stderr, "\r  t = %.4g / %.4g s  %5.1f %%  %.0f steps/s  %.0f s left   ", t, p->t_goal, 100 * frac,
            el > 0 ? st.steps / el : 0.0, left);
    p->shown = !final;
    if (final) fputc('\n', stderr);
  } else if (final) {
    fprintf(stderr, "progress: t = %.6g / %.6g s (%.1f %%), %ld steps, %.1f s elapsed, done\n", t, p->t_goal,
            100 * frac, st.steps, el);
  } else {
    fprintf(stderr, "progress: t = %.6g / %.6g s (%.1f %%), %ld steps, %.1f s elapsed, about %.1f s left\n", t,
            p->t_goal, 100 * frac, st.steps, el, left);
  }
  fflush(stderr);
}

/* Clear a terminal progress line before stdout writes to the same screen. */
static void progress_clear(progress_state *p) {
  if (!p->shown) return;
  fputs("\r                                                                      \r", stderr);
  p->shown = 0;
}

/* Advance to tout; a progress tick on the way (the library's cancel, its
 * "interrupted at t = T" naming the integrator's time) prints a report and
 * advances on, so the steps, and the rows, are those of a run without it.
 * Returns the library's status: nonzero on a failure or a stop signal. */
static int advance(ks_sim *sim, double tout, progress_state *p, ks_error *err) {
  for (;;) {
    int rc = ks_sim_advance(sim, tout, err);
    if (!rc || stop_sig || !tick) return rc;
    double t;
    if (sscanf(err->text, "interrupted at t = %lf", &t) != 1) return rc; /* a failure of its own */
    tick = 0;
    cancel_flag = 0;
    if (stop_sig) cancel_flag = 1; /* a stop signal since the check: the next advance returns at once */
    progress_print(p, sim, t, 0);
  }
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
  fprintf(stderr, "stat.singular_projections=%ld\n", st.singular_projections);
}

/* After an explicit run through a singular configuration of its loops: say so. */
static void warn_singular(const ks_sim *s, const char *source) {
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  if (st.integrator == KS_INTEGRATOR_ERK && st.singular_projections > 0)
    ks_cli_warning("%s: the explicit integrator passed a singular configuration of the loop closures (%ld "
                   "projection%s found a row's conditioning below 1e-3): it may leave the motion's branch there "
                   "(gen fourbars --n 40: its cranks part); --integrator bdf follows such passages",
                   source, st.singular_projections, st.singular_projections == 1 ? "" : "s");
}

/* The short table on stdout, printed row by row: the paper's Table 1 for the
 * embedded linkage (table1), else time and the first joints' columns. */
typedef struct {
  int table1;
  int shown;   /* columns printed (table1: the pin1 columns) */
  int iq;      /* table1: the column of pin1.q */
} table_state;

/* The paper's Table 1 (θ of rod 1, at t = 0.1, 0.2, .., 1.0). */
static const double paper_table1[10][3] = {
    {0.3095, -0.7758, -7.172}, {0.1997, -1.380, -4.670}, {0.0440, -1.672, -1.037},
    {-0.1217, -1.578, 2.858},  {-0.2595, -1.124, 6.041}, {-0.3381, -0.4178, 7.809},
    {-0.3400, 0.3799, 7.851},  {-0.2649, 1.094, 6.163},  {-0.1293, 1.564, 3.036},
    {0.0360, 1.676, -0.8461}};

/* The table's heading. */
static void table_header(table_state *tb, const ks_sim *s, int ncol) {
  if (tb->table1) {
    tb->iq = ks_sim_column_index(s, "pin1.q");
    printf("rhombic linkage (PUTD paper, example 2): theta of rod 1, kanesim vs exact eq. (83) vs paper Table 1\n");
    printf("%5s  %10s %10s %10s   %10s %10s %10s   %8s %8s %8s\n", "t", "theta", "theta'", "theta''",
           "exact", "exact'", "exact''", "paper", "paper'", "paper''");
    return;
  }
  tb->shown = ncol < 1 + 3 * 6 ? ncol : 1 + 3 * 6; /* t and about six joints */
  for (int i = 0; i < tb->shown; i++) printf(i ? " %14s" : "%10s", ks_sim_column_name(s, i));
  printf("\n");
}

/* One row of the table: Table 1 beside the exact solution of eq. (83) (the
 * paper's columns at the paper's times only), or the first columns. */
static void table_row(const table_state *tb, const double *r) {
  if (!tb->table1) {
    for (int i = 0; i < tb->shown; i++) printf(i ? " %14.6g" : "%10.4g", r[i]);
    printf("\n");
    return;
  }
  const double l = 0.5, g = 9.81, theta0 = 0.3490658503988659;
  double omega = sqrt(6 * g / (5 * l));
  int iq = tb->iq;
  double th, thd, thdd;
  ks_exact_pendulum(theta0, omega, r[0], &th, &thd, &thdd);
  printf("%5.2f  %10.6f %10.6f %10.5f   %10.6f %10.6f %10.5f", r[0], r[iq], r[iq + 1], r[iq + 2], th, thd, thdd);
  long p = lround(10 * r[0]) - 1; /* the paper's row at t = 0.1 (p + 1) */
  if (p >= 0 && p < 10 && fabs(r[0] - 0.1 * (double)(p + 1)) < 1e-9)
    printf("   %8.4f %8.4f %8.4f", paper_table1[p][0], paper_table1[p][1], paper_table1[p][2]);
  printf("\n");
}

/* The table's closing note. */
static void table_footer(const table_state *tb, int ncol) {
  if (!tb->table1 && tb->shown < ncol)
    printf("(%d more columns; -o FILE writes them all as CSV)\n", ncol - tb->shown);
}

/* 1 if the output is a character device other than a terminal (/dev/null,
 * /dev/full): no disk or screen to fill. */
static int output_is_device(const char *output) {
  struct stat st;
  if (!output || !strcmp(output, "-")) return fstat(1, &st) == 0 && S_ISCHR(st.st_mode) && !isatty(1);
  if (stat(output, &st) || !S_ISCHR(st.st_mode)) return 0;
  int fd = open(output, O_WRONLY | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return 0;
  int tty = isatty(fd);
  close(fd);
  return !tty;
}

/* kanesim run [SCENE] [options] */
int ks_cmd_run(int argc, char **argv) {
  run_args a;
  int pa = parse_args(argc, argv, &a);
  if (pa) return pa == 2 ? 0 : 1;
  if (ks_cli_same_file(a.scene, a.output)) {
    if (!strcmp(a.scene, "-"))
      return ks_cli_error("run: the output '%s' is the scene given on standard input (the same file); refusing to "
                          "overwrite it", a.output);
    return ks_cli_error("run: the output '%s' is the scene file '%s' (the same file); refusing to overwrite it",
                        a.output, a.scene);
  }
  warn_settings(&a);
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  if (ks_cli_load(a.scene, a.strict ? KS_SCENE_STRICT : 0, &scene, &model)) return 1;
  omp_set_num_threads(a.threads);
  double t_end = a.t_end > 0 ? a.t_end : scene->has_t_end ? scene->t_end : 1.0;
  double dt = a.dt_out > 0 ? a.dt_out : scene->has_dt_out ? scene->dt_out : 0.01;
  table_state tb = {!a.scene && !a.output, 0, 0};
  if (!a.output && !(a.dt_out > 0)) dt = tb.table1 ? 0.1 : t_end / 10; /* the short table: about ten times */
  ks_sim_options o;
  ks_sim_options_default(&o);
  if (a.rtol > 0) o.rtol = a.rtol;
  if (a.atol > 0) o.atol = a.atol;
  o.threads = a.threads;
  o.reactions = a.reactions;
  o.poses = a.poses;
  o.energy = a.energy;
  o.no_planar = a.no_planar;
  o.t_stop = t_end;
  o.cancel = &cancel_flag;
  o.ordering = a.ordering ? ks_ordering_parse_name(a.ordering) : 0;
  o.formulation = !strcmp(a.formulation, "joint")     ? KS_FORMULATION_JOINT
                  : !strcmp(a.formulation, "maximal") ? KS_FORMULATION_MAXIMAL
                  : !strcmp(a.formulation, "reduced") ? KS_FORMULATION_REDUCED
                                                      : KS_FORMULATION_AUTO;
  o.integrator = !strcmp(a.integrator, "bdf") ? KS_INTEGRATOR_BDF
                 : !strcmp(a.integrator, "erk") ? KS_INTEGRATOR_ERK
                                                : KS_INTEGRATOR_AUTO;
  ks_sim *sim = NULL;
  ks_error err = {0};
  int status = 0;
  ks_sink *out = NULL;
  double *row = NULL;
  long nrows = 0;
  ks_error cerr = {0};
  if (ks_output_count(t_end, dt, &nrows, &cerr) && ks_cli_error("run: %s", cerr.text)) {
    status = 1;
    goto done;
  }
  if (ks_sim_create(model, &o, &sim, &err)) {
    status = ks_cli_error("%s", err.text);
    goto done;
  }
  int ncol = ks_sim_ncolumns(sim);
  long first = tb.table1 ? 1 : 0; /* Table 1 starts at t = 0.1 */
  long last = nrows;              /* one past the last row written */
  if (a.max_rows > 0 && a.max_rows < nrows - first) last = first + a.max_rows;
  /* the output's size: about 20 bytes a CSV value (%.17g: 13 to 22 measured), at most 8 an HDF5 one
   * (float64 before deflate), a table's fixed widths */
  const char *ext = a.output ? strrchr(a.output, '.') : NULL;
  double per_value = ext && (!strcmp(ext, ".h5") || !strcmp(ext, ".hdf5")) ? 8.0 : 20.0;
  double bytes =
      (double)(last - first) * (a.output ? per_value * ncol : tb.table1 ? 100.0 : 15.0 * (ncol < 19 ? ncol : 19));
  if (bytes > 1e9 && !a.force && !output_is_device(a.output)) {
    status = ks_cli_error("run: the output would be about %.3g GB (%ld rows x %d columns); --max-rows N caps it, a "
                          "larger --dt-out thins it, --force writes it anyway", 1e-9 * bytes, last - first, ncol);
    goto done;
  }
  if (a.output) {
    /* HDF5's file attributes: the scene's source and the options as given */
    char opts[1024] = "";
    for (int i = 1, n = 0; i < argc && n < (int)sizeof opts - 1; i++)
      n += snprintf(opts + n, sizeof opts - (size_t)n, i > 1 ? " %s" : "%s", argv[i]);
    ks_sink_info info = {scene->source, opts};
    if (ks_sink_open(a.output, ncol, &info, &out, &err)) {
      status = ks_cli_error(err.code == KS_ERR_IO ? "run: %s" : "%s", err.text);
      goto done;
    }
    if (ks_sink_header(out, sim, &err)) {
      status = ks_cli_error("%s", err.text);
      goto done;
    }
  }
  row = malloc(sizeof(double) * (size_t)ncol);
  if (!row) {
    status = ks_cli_error("run: out of memory");
    goto done;
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  progress_state pr = {0};
  pr.tty = isatty(2);
  pr.on = a.progress == 1 || (a.progress == -1 && pr.tty);
  pr.period = a.progress_s > 0 ? a.progress_s : pr.tty ? 0.2 : 2.0;
  pr.t_goal = ks_output_time(last - 1, nrows, t_end, dt);
  int table_tty = !out && isatty(1);
  if (!out) table_header(&tb, sim, ncol);
  progress_start(&pr);
  long written = 0;
  for (long k = first; k < last; k++) {
    double t = ks_output_time(k, nrows, t_end, dt);
    if (k > 0 && advance(sim, t, &pr, &err)) {
      progress_clear(&pr);
      if (stop_sig)
        status = interrupted_status(stop_sig, ks_sim_time(sim), written);
      else
        status = ks_cli_error("%s", err.text);
      break;
    }
    if (ks_sim_output_row(sim, row, &err)) {
      progress_clear(&pr);
      status = ks_cli_error("%s", err.text);
      break;
    }
    int bad = first_nonfinite(row, ncol);
    if (bad >= 0) {
      progress_clear(&pr);
      status = ks_cli_error("%s: non-finite %s at t = %.9g; the integration diverged there",
                            scene->source, ks_sim_column_name(sim, bad), t);
      break;
    }
    if (out && ks_sink_row(out, row, &err)) {
      progress_clear(&pr);
      status = ks_cli_error("%s; stopped at t = %.9g, %ld rows written", err.text, t, written);
      break;
    }
    if (!out) {
      if (table_tty) progress_clear(&pr);
      table_row(&tb, row);
      if (ferror(stdout)) {
        progress_clear(&pr);
        status = ks_cli_error("stdout: write failed: %s; stopped at t = %.9g, %ld rows written",
                              strerror(errno ? errno : EIO), t, written);
        break;
      }
    }
    written++;
    if (stop_sig) {
      progress_clear(&pr);
      status = interrupted_status(stop_sig, t, written);
      break;
    }
  }
  progress_stop(&pr);
  if (status == 0) {
    progress_print(&pr, sim, ks_sim_time(sim), 1);
    if (!out) table_footer(&tb, ncol);
    if (last < nrows)
      ks_cli_warning("run: --max-rows %ld: stopped after %ld rows at t = %.9g (t_end %.9g)", a.max_rows, written,
                     ks_sim_time(sim), t_end);
  }
  if (a.stats) print_stats(sim);
done:
  if (sim && scene) warn_singular(sim, scene->source); /* also after a failure */
  if (ks_sink_close(&out, &err) && status == 0) status = ks_cli_error("%s", err.text);
  free(row);
  ks_sim_free(&sim);
  ks_model_free(&model);
  ks_scene_free(&scene);
  return status;
}
