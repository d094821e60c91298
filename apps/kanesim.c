/* kanesim: the command-line tool. Dispatches to the subcommands. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cli_opts.h"
#include "commands.h"

static const char usage[] =
    "usage: kanesim COMMAND [options]\n"
    "\n"
    "Dynamics of constrained multibody systems (Kane's equations with undetermined\n"
    "multipliers, pseudo-uptriangular decomposition, SUNDIALS IDA + KLU).\n"
    "\n"
    "commands:\n"
    "  run [SCENE] [options]        simulate; without SCENE the embedded rhombic linkage\n"
    "                               (SCENE: a JSON scene, a URDF .urdf or an MJCF .xml model,\n"
    "                               '-' for JSON on stdin, or gen:chain:n=N etc. built in memory)\n"
    "      --t-end T                end time (default: the scene's, else 1.0)\n"
    "      --rtol R --atol A        integrator tolerances (defaults 1e-6, 1e-8)\n"
    "      --dt-out D               output interval (default: the scene's, else 0.01)\n"
    "      -o, --output FILE        write the rows there: HDF5 for FILE.h5, CSV otherwise ('-' =\n"
    "                               stdout); without -o a short table\n"
    "      --reactions              add the joint-load columns\n"
    "      --poses, --energy        add each body's orientation quaternion; T and V last\n"
    "      --threads N              OpenMP threads (default 1; 2 splits the maximal path's Newton\n"
    "                               matrix over two cores from 20000 unknowns on; needs free cores)\n"
    "      --formulation F          joint | maximal | reduced | auto (default auto)\n"
    "      --integrator I           bdf | erk | auto (default auto: bdf; erk runs on the joint path)\n"
    "      --no-planar              the maximal path in 3-D even for a planar scene (planar=1 in check)\n"
    "      --ordering O             KLU ordering of the maximal path: auto (COLAMD) | metis | amd |\n"
    "                               colamd | natural\n"
    "      --stats                  integrator statistics on stderr (stat.NAME=VALUE)\n"
    "      --max-rows N             at most the first N rows; --force: an output above 1 GB\n"
    "      --progress[=S]           a progress line on stderr every S s, also between rows (default\n"
    "                               on while stderr is a terminal); --no-progress, --quiet: none\n"
    "  check SCENE                  validate and print the scene's structure (key=value)\n"
    "  gen chain --n N              print the scene of a planar chain of N rods\n"
    "  gen tree --depth D --branching B\n"
    "                               a planar full tree of rods (D levels, B children a rod)\n"
    "  gen ladder --n N             two planar rails of N rods joined by N rungs (N loops)\n"
    "  gen fourbars --n N           a row of N four-bars sharing cranks, standing as squares\n"
    "  gen rope --n N               a 3-D chain of N rods on spherical joints\n"
    "  gen ropeladder --n N         a 3-D rope ladder: two ropes joined by N rungs (N loops)\n"
    "                               (layouts: kanesim gen --help)\n"
    "  convert MODEL -o SCENE.json  a URDF (.urdf) or MJCF (.xml) model as a JSON scene\n"
    "  view RUN MODEL -o VIEW.html  one self-contained page playing a run (CSV or HDF5) of MODEL\n"
    "  putd --matrix \"a,b;c,d\" [--variant seed|stable] [--pivot none|norm|ordered]\n"
    "                               pseudo-uptriangular decomposition of a constraint matrix\n"
    "  sweep SPEC.json [--slurm] [--resume]\n"
    "                               many runs of one scene (a grid, random samples) through GNU\n"
    "                               parallel or a SLURM job array; sweep SPEC.json --collect:\n"
    "                               one table of their stats and outputs\n"
    "  help [COMMAND], -h, --help   this text, or COMMAND's options (also kanesim COMMAND --help)\n"
    "  version, -V, --version       the version\n"
    "Every option also as --opt=value. The scene format: apps/scenes/FORMAT.md (installed in\n"
    "share/doc/kanesim/).\n";

/* Print "error: " + the message to stderr; returns the exit status 1. */
int ks_cli_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("error: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  return 1;
}

/* Print "error: FILE: write failed: <strerror(errnum)>"; returns the exit status 1. */
int ks_cli_write_failed(const char *file, int errnum) {
  return ks_cli_error("%s: write failed: %s", file, strerror(errnum ? errnum : EIO));
}

/* Write out what stdio still holds for stdout and close it: a write error
 * there, now or earlier, is an error of the command. Returns 0 or 1. */
static int close_stdout(void) {
  if (fflush(stdout) != 0 || ferror(stdout)) return ks_cli_write_failed("stdout", errno);
  if (fclose(stdout) != 0 && errno != EBADF) return ks_cli_write_failed("stdout", errno); /* EBADF: closed, unused */
  return 0;
}

/* The commands, for dispatch and suggestions. */
typedef struct {
  const char *name;
  int (*run)(int argc, char **argv);
} command;

static const command commands[] = {
    {"run", ks_cmd_run},   {"check", ks_cmd_check},     {"putd", ks_cmd_putd},
    {"gen", ks_cmd_gen},   {"convert", ks_cmd_convert}, {"view", ks_cmd_view},
    {"sweep", ks_cmd_sweep},
};
#define NCOMMAND ((int)(sizeof commands / sizeof commands[0]))

/* The command called name, NULL if none. */
static const command *find_command(const char *name) {
  for (int i = 0; i < NCOMMAND; i++)
    if (!strcmp(commands[i].name, name)) return &commands[i];
  return NULL;
}

/* One error line for an unknown command (with a suggestion when one is close). */
static int unknown_command(const char *name) {
  const char *names[NCOMMAND + 2];
  for (int i = 0; i < NCOMMAND; i++) names[i] = commands[i].name;
  names[NCOMMAND] = "help";
  names[NCOMMAND + 1] = "version";
  const char *s = name[0] == '-' ? NULL : ks_opt_suggest(name, names, NCOMMAND + 2);
  if (s) return ks_cli_error("unknown command '%s' (did you mean '%s'?)", name, s);
  return ks_cli_error("unknown command '%s' (try 'kanesim --help')", name);
}

/* Run the command named by argv[1]. */
static int dispatch(int argc, char **argv) {
  if (argc < 2) {
    fputs(usage, stderr);
    return ks_cli_error("no command given (try 'kanesim --help')");
  }
  const char *cmd = argv[1];
  if (!strcmp(cmd, "help") && argc > 2) { /* help COMMAND: COMMAND --help */
    const command *c = find_command(argv[2]);
    if (!c) return unknown_command(argv[2]);
    if (argc > 3) return ks_cli_error("help: one COMMAND only (usage: kanesim help COMMAND)");
    static char help_opt[] = "--help";
    char *args[] = {argv[2], help_opt, NULL};
    return c->run(2, args);
  }
  if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
    if (argc > 2) return ks_cli_error("%s takes no arguments (kanesim help COMMAND: the options of COMMAND)", cmd);
    fputs(usage, stdout);
    return 0;
  }
  if (!strcmp(cmd, "--version") || !strcmp(cmd, "-V") || !strcmp(cmd, "version")) {
    if (argc > 2) return ks_cli_error("%s takes no arguments", cmd);
    ks_cli_print_version();
    return 0;
  }
  const command *c = find_command(cmd);
  if (c) return c->run(argc - 1, argv + 1);
  return unknown_command(cmd);
}

int main(int argc, char **argv) {
  int status = dispatch(argc, argv);
  /* a command that failed has said why in its one error line */
  return status ? status : close_stdout();
}
