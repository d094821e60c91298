/* kanesim: the command-line tool. Dispatches to the subcommands. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "commands.h"

static const char usage[] =
    "usage: kanesim COMMAND [options]\n"
    "\n"
    "Dynamics of constrained multibody systems (Kane's equations with undetermined\n"
    "multipliers, pseudo-uptriangular decomposition, SUNDIALS IDA + KLU).\n"
    "\n"
    "commands:\n"
    "  run [SCENE.json] [options]   simulate; without SCENE the embedded rhombic linkage\n"
    "                               (SCENE: a JSON scene, a URDF .urdf or an MJCF .xml model)\n"
    "      --t-end T                end time (default: the scene's, else 1.0)\n"
    "      --rtol R --atol A        integrator tolerances (defaults 1e-6, 1e-8)\n"
    "      --dt-out D               output interval (default: the scene's, else 0.01)\n"
    "      -o, --output FILE        write the CSV there ('-' = stdout); without -o a short table\n"
    "      --reactions              add the joint-load columns\n"
    "      --threads N              OpenMP threads (default 1; 2 splits the maximal path's Newton\n"
    "                               matrix over two cores from 20000 unknowns on; needs free cores)\n"
    "      --formulation F          joint | maximal | auto (default auto)\n"
    "      --integrator I           bdf | erk | auto (default auto: erk on the joint path when not stiff)\n"
    "      --no-planar              the maximal path in 3-D even for a planar scene (planar=1 in check)\n"
    "      --ordering O             KLU ordering of the maximal path: auto (COLAMD) | metis | amd |\n"
    "                               colamd | natural\n"
    "      --stats                  integrator statistics on stderr (stat.NAME=VALUE)\n"
    "      --quiet                  no progress line (shown only while stderr is a terminal)\n"
    "  check SCENE.json             validate and print the scene's structure (key=value)\n"
    "  gen chain --n N              print the scene of a planar chain of N rods\n"
    "  gen tree --depth D --branching B\n"
    "                               a planar full tree of rods (D levels, B children a rod)\n"
    "  gen ladder --n N             two planar rails of N rods joined by N rungs (N loops)\n"
    "  gen fourbars --n N           a row of N four-bars sharing cranks, standing as squares\n"
    "  gen rope --n N               a 3-D chain of N rods on spherical joints\n"
    "                               (layouts: kanesim gen --help)\n"
    "  convert MODEL -o SCENE.json  a URDF (.urdf) or MJCF (.xml) model as a JSON scene\n"
    "  putd --matrix \"a,b;c,d\" [--variant seed|stable] [--pivot none|norm|ordered]\n"
    "                               pseudo-uptriangular decomposition of a constraint matrix\n"
    "  --help                       this text\n"
    "  --version                    the version\n";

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

/* Run the command named by argv[1]. */
static int dispatch(int argc, char **argv) {
  if (argc < 2) {
    fputs(usage, stderr);
    return ks_cli_error("no command given (try 'kanesim --help')");
  }
  const char *cmd = argv[1];
  if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
    fputs(usage, stdout);
    return 0;
  }
  if (!strcmp(cmd, "--version")) {
    printf("kanesim %s\n", KANESIM_VERSION);
    return 0;
  }
  if (!strcmp(cmd, "run")) return ks_cmd_run(argc - 1, argv + 1);
  if (!strcmp(cmd, "check")) return ks_cmd_check(argc - 1, argv + 1);
  if (!strcmp(cmd, "putd")) return ks_cmd_putd(argc - 1, argv + 1);
  if (!strcmp(cmd, "gen")) return ks_cmd_gen(argc - 1, argv + 1);
  if (!strcmp(cmd, "convert")) return ks_cmd_convert(argc - 1, argv + 1);
  return ks_cli_error("unknown command '%s' (try 'kanesim --help')", cmd);
}

int main(int argc, char **argv) {
  int status = dispatch(argc, argv);
  /* a command that failed has said why in its one error line */
  return status ? status : close_stdout();
}
