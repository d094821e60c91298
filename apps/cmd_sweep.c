/* kanesim sweep: parameter sweeps and scaling studies, run through GNU
 * parallel or a SLURM job array, collected into one table. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_opts.h"
#include "commands.h"
#include "sweep_case.h"
#include "sweep_collect.h"
#include "sweep_launch.h"
#include "sweep_spec.h"

static const char sweep_usage[] =
    "usage: kanesim sweep SPEC.json [--jobs N] [--resume | --retry-failed] [--dir DIR]\n"
    "       kanesim sweep SPEC.json --slurm [--resume | --retry-failed] [--submit] [--dir DIR]\n"
    "       kanesim sweep SPEC.json --collect [-o FILE] [--dir DIR]\n"
    "       kanesim sweep SPEC.json --list\n"
    "Many runs of one scene: SPEC names a base scene and what varies; sweep writes one\n"
    "case per combination into DIR/cases/NNNN/ and runs each as `kanesim run SCENE ARGS\n"
    "--stats -o out.csv` through GNU parallel on this machine's cores (or, with --slurm,\n"
    "writes DIR/sweep.sbatch, a SLURM job array of the cases); each case leaves its\n"
    "result.json. --collect gathers them into one CSV table. The spec (JSON; paths\n"
    "relative to the spec's directory):\n"
    "  \"base\": \"scene.json\" | {\"gen\": \"chain\", \"n\": 100}   the scene (any model run takes),\n"
    "                          or a generator (chain, ladder, fourbars, rope, ropeladder: n;\n"
    "                          tree: depth, branching), built in memory by each run\n"
    "  \"vary\": {KEY: [V1, V2, ..], ..}   a grid: every combination of the lists (the last\n"
    "                          key fastest). KEY: a scene JSON path (bodies[0].mass, gravity[1],\n"
    "                          joints[pin1].q0: [NAME] picks the entry with that name;\n"
    "                          simulation.t_end), a run option (--rtol, --t-end, --formulation;\n"
    "                          true / false for a flag: --reactions), or base.n / base.depth /\n"
    "                          base.branching (a generator's size)\n"
    "  \"samples\": {\"n\": N, \"seed\": S, \"ranges\": {KEY: [LO, HI] | {\"log\": [LO, HI]} |\n"
    "                          {\"int\": [LO, HI]}}}   N random points (splitmix64 of seed,\n"
    "                          sample and key; uniform, log-uniform, whole numbers) at every\n"
    "                          grid point\n"
    "  \"args\": [\"--t-end\", \"0.5\", ..]   options of every run (not -o, --stats, --progress)\n"
    "  \"outputs\": [..]          table columns besides the stats: check.KEY (kanesim check's\n"
    "                          KEY=value: check.bodies, check.dof), COLUMN (its value in the last\n"
    "                          row: pin1.q), min:COLUMN, max:COLUMN, absmax:COLUMN\n"
    "  \"dir\": \"DIR\"             where the cases go (default SPEC.sweep beside the spec)\n"
    "  \"jobs\": N                parallel's jobs (default: the cores);  \"timeout\": S  seconds a\n"
    "                          run may take (then SIGTERM: a failed case)\n"
    "  \"slurm\": {\"partition\", \"time\", \"mem\", \"account\", \"qos\": WORD, \"cpus_per_task\": N,\n"
    "            \"options\": [\"--constraint=x\", ..]}   #SBATCH lines of --slurm's script\n"
    "  \"description\": \"...\"     free text\n"
    "Options:\n"
    "  --jobs N          run N cases at a time (default: the spec's jobs, else the cores)\n"
    "  --resume          keep the results of an earlier sweep of the same spec and run only\n"
    "                    the cases not finished (parallel --resume, through DIR/joblog; with\n"
    "                    --slurm: an array of the cases without a result.json)\n"
    "  --retry-failed    --resume, and the cases that failed run again too (parallel\n"
    "                    --resume-failed; with --slurm: the cases without an ok result)\n"
    "  --slurm           write DIR/sweep.sbatch (one array task a case) instead of running;\n"
    "                    submit it with sbatch (DIR on a file system the nodes share)\n"
    "  --submit          with --slurm: also run sbatch on it (prints the job id)\n"
    "  --collect         write the table DIR/summary.csv (-o FILE elsewhere, '-' stdout): one\n"
    "                    row a case: case, status (ok, failed, missing), error, the varied\n"
    "                    keys, elapsed_s, max_rss_mb (peak resident memory of the run),\n"
    "                    step_s (stat.wall_s / stat.steps), warnings, every stat.NAME of\n"
    "                    run --stats, the outputs\n"
    "  -o, --output FILE with --collect: the table's file; FILE.h5 / FILE.hdf5: HDF5, the\n"
    "                    numeric columns in /data (rows x columns, float64, empty: NaN), the\n"
    "                    others in /text (strings), each with attribute columns (the names)\n"
    "  --dir DIR         the cases' directory instead of the spec's dir\n"
    "  --list            print the cases' values (CSV) without writing or running anything\n"
    "  --run-case CASEDIR  run one written case (what parallel and the SLURM tasks call)\n"
    "  -h, --help        this text;  -V, --version  the version\n"
    "Exit status 0; 1 after an error (one 'error:' line), and when a case failed (sweep,\n"
    "--collect: the table has its row, with the error).\n"
    "Examples: bench/sweeps/chain_scaling.json (a scaling study), bench/sweeps/four_bar_study.json\n";

enum { OPT_JOBS = 256, OPT_RESUME, OPT_RETRY, OPT_SLURM, OPT_SUBMIT, OPT_COLLECT, OPT_DIR, OPT_LIST, OPT_RUN_CASE };

static const struct option sweep_long[] = {
    {"jobs", required_argument, NULL, OPT_JOBS},   {"resume", no_argument, NULL, OPT_RESUME},
    {"retry-failed", no_argument, NULL, OPT_RETRY},
    {"slurm", no_argument, NULL, OPT_SLURM},       {"submit", no_argument, NULL, OPT_SUBMIT},
    {"collect", no_argument, NULL, OPT_COLLECT},   {"output", required_argument, NULL, 'o'},
    {"dir", required_argument, NULL, OPT_DIR},     {"list", no_argument, NULL, OPT_LIST},
    {"run-case", required_argument, NULL, OPT_RUN_CASE},
    {"help", no_argument, NULL, 'h'},              {"version", no_argument, NULL, 'V'},
    {NULL, 0, NULL, 0}};

/* The options of one sweep command line. */
typedef struct {
  const char *spec, *output, *dir, *run_case;
  long jobs;
  int resume; /* 0 a fresh sweep, 1 --resume, 2 --retry-failed */
  int slurm, submit, collect, list;
} sweep_args;

/* Parse the command line: 0, 1 after an error line, 2 after the help or version. */
static int parse_args(int argc, char **argv, sweep_args *a) {
  const ks_optspec spec = {"sweep", sweep_long, "ho:V", 0};
  memset(a, 0, sizeof *a);
  if (ks_opt_prescan(&spec, argc, argv)) return 1;
  int started = 0, c;
  while ((c = ks_opt_next(&spec, argc, argv, &started)) != -1) {
    switch (c) {
    case 1:
      if (a->spec) return ks_cli_error("sweep: more than one spec given ('%s', '%s')", a->spec, optarg);
      a->spec = optarg;
      break;
    case OPT_JOBS: if (ks_opt_count("sweep", "--jobs", optarg, 1, 4096, &a->jobs)) return 1; break;
    case OPT_RESUME:
    case OPT_RETRY:
      if (a->resume && a->resume != (c == OPT_RESUME ? 1 : 2))
        return ks_cli_error("sweep: --resume and --retry-failed: give one");
      a->resume = c == OPT_RESUME ? 1 : 2;
      break;
    case OPT_SLURM: a->slurm = 1; break;
    case OPT_SUBMIT: a->submit = 1; break;
    case OPT_COLLECT: a->collect = 1; break;
    case OPT_LIST: a->list = 1; break;
    case 'o': a->output = optarg; break;
    case OPT_DIR: a->dir = optarg; break;
    case OPT_RUN_CASE: a->run_case = optarg; break;
    case 'h': fputs(sweep_usage, stdout); return 2;
    case 'V': ks_cli_print_version(); return 2;
    default: return 1;
    }
  }
  for (int i = optind; i < argc; i++) {
    if (a->spec) return ks_cli_error("sweep: more than one spec given ('%s', '%s')", a->spec, argv[i]);
    a->spec = argv[i];
  }
  if (a->run_case) {
    if (a->spec || a->collect || a->slurm || a->list)
      return ks_cli_error("sweep: --run-case CASEDIR takes no spec and no other mode");
    return 0;
  }
  if (!a->spec) return ks_cli_error("sweep: no spec given (usage: kanesim sweep SPEC.json; see 'kanesim sweep --help')");
  if (a->collect + a->slurm + a->list > 1) return ks_cli_error("sweep: --collect, --slurm and --list are separate steps; give one");
  if (a->output && !a->collect) return ks_cli_error("sweep: -o FILE is the table of --collect");
  if (a->submit && !a->slurm) return ks_cli_error("sweep: --submit goes with --slurm");
  if (a->jobs && (a->slurm || a->collect || a->list)) return ks_cli_error("sweep: --jobs is for a local run (no --slurm, --collect, --list)");
  if (a->resume && (a->collect || a->list))
    return ks_cli_error("sweep: --resume and --retry-failed are for running (not --collect, --list)");
  return 0;
}

/* --list: the cases' values as CSV on stdout. */
static int list_cases(const sw_spec *sp) {
  printf("case");
  for (int j = 0; j < sp->nkey; j++) printf(",%s", sp->keys[j].path);
  printf("\n");
  for (long k = 0; k < sp->ncase; k++) {
    printf("%ld", k);
    for (int j = 0; j < sp->nkey; j++) {
      json_t *v = sw_case_value(sp, k, j);
      char *t = v ? sw_value_text(v) : NULL;
      json_decref(v);
      if (!t) return ks_cli_error("sweep: out of memory");
      printf(strpbrk(t, ",\"") ? ",\"%s\"" : ",%s", t);
      free(t);
    }
    printf("\n");
  }
  return 0;
}

/* kanesim sweep SPEC [options] */
int ks_cmd_sweep(int argc, char **argv) {
  sweep_args a;
  int pa = parse_args(argc, argv, &a);
  if (pa) return pa == 2 ? 0 : 1;
  if (a.run_case) return sw_case_run(a.run_case) ? 1 : 0;
  sw_spec sp;
  int rc = sw_spec_load(a.spec, a.dir, &sp);
  if (!rc) {
    if (a.list) rc = list_cases(&sp);
    else if (a.collect) rc = sw_collect(&sp, a.output);
    else if (a.slurm) rc = sw_cases_write(&sp, !a.resume) || sw_launch_slurm(&sp, a.resume, a.submit);
    else rc = sw_cases_write(&sp, !a.resume) || sw_launch_parallel(&sp, a.jobs, a.resume);
  }
  sw_spec_free(&sp);
  return rc ? 1 : 0;
}
