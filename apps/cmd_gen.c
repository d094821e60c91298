/* `kanesim gen GENERATOR [options]`: print a generated scene on stdout. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_opts.h"
#include "commands.h"
#include "kanesim/scene.h"

/* The generators, for messages. */
#define GEN_NAMES "chain, tree, ladder, fourbars, rope, ropeladder"

static const char gen_usage[] =
    "usage: kanesim gen chain --n N\n"
    "       kanesim gen tree --depth D --branching B\n"
    "       kanesim gen ladder --n N\n"
    "       kanesim gen fourbars --n N\n"
    "       kanesim gen rope --n N\n"
    "       kanesim gen ropeladder --n N\n"
    "Prints a scene (JSON) on stdout. Every rod: 1 kg, 1 m along its body x, inertia\n"
    "[1e-4, 1/12, 1/12]; gravity 9.81 in -y; the initial state closes every loop.\n"
    "  chain     N uniform rods (1 kg, 1 m) pinned end to end about z, the first to\n"
    "            ground at the origin, horizontal along +x at rest; 1 <= N <= 1000000\n"
    "  tree      full planar tree of D levels, B children a rod (1 + B + .. + B^(D-1)\n"
    "            <= 1000000 rods), revolute about z, at rest: rod1 pinned to ground at\n"
    "            the origin along +x, children pinned at their parent's tip at relative\n"
    "            angles (i - (B-1)/2) (pi/2)/B^l, i = 0..B-1, for a parent on level l\n"
    "            (root l = 1): rods of a level all point different ways, all within\n"
    "            45 degrees of +x; rod1..rodN, pin1..pinN breadth-first\n"
    "  ladder    two rails along +x, lower1..lowerN at y = 0 and upper1..upperN at\n"
    "            y = 1 (z = 0), pinned end to end and to ground at (0,0,0) and (0,1,0)\n"
    "            (lpinK, upinK), joined by N vertical rungs rung1..rungN at x = 1..N\n"
    "            (footK to the lower rail, headK to the upper), all revolute about z,\n"
    "            at rest: N closed loops, a cantilever that shears under gravity\n"
    "  fourbars  N four-bars sharing cranks: crank0..crankN pinned to ground at\n"
    "            x = 0..N (ground0..groundN) pointing up, coupler1..couplerN joining\n"
    "            their tips (couplerK: leftK to crank K-1, rightK to crank K), a row of\n"
    "            unit squares; every crank turns at -1 rad/s (tips at +1 m/s along x),\n"
    "            the couplers translate; it falls through the singular all-horizontal\n"
    "            configuration\n"
    "  rope      N rods rod1..rodN on spherical joints ball1..ballN, end to end along\n"
    "            +x from the origin, q0 identity, at rest but for the last rod, flicked\n"
    "            sideways: ballN u0 = [0, 0.5, 0] (its tip starts at 0.5 m/s along -z)\n"
    "  ropeladder  a twisted rope ladder hanging from a wall at x = 0: ropes\n"
    "            left1..leftN and right1..rightN of rods on spherical joints (lballK,\n"
    "            rballK; anchors at (0, 0, -0.5) and (0, 0, 0.5)), joined by rungs\n"
    "            rung1..rungN with a spherical joint at each end (lendK, rendK); rung K\n"
    "            is turned 0.2 K rad about x (a helicoid, not flat), at rest: N loops,\n"
    "            6N dof, it falls in 3-D; N <= 333333\n"
    "  1 <= N, D, B <= 1000000\n";

/* Parse a rod count "N" (a whole decimal number 1..10^6) into *n; 0 or -1. */
static int parse_count(const char *text, long *n) {
  char *end;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (errno || end == text || *end || text[0] == ' ' || v < 1 || v > 1000000L) return -1;
  *n = v;
  return 0;
}

/* One option of a generator: its name ("--n"), what it counts (for messages)
 * and the text given (NULL: absent). */
typedef struct {
  const char *name;
  const char *what;
  const char *text;
} gen_option;

/* Parse `gen NAME --opt V ...` (argv[1] is NAME) into opts and their values
 * (each 1..10^6) into vals: getopt_long_only, so --name V, --name=V, -name V
 * and -name=V (as chain's -n) all work. Returns 0, 1 after an `error:` line,
 * or 2 after printing the usage (--help). */
static int gen_parse(int argc, char **argv, gen_option *opts, int nopt, long *vals) {
  struct option longopts[4];
  int nl = 0;
  for (int o = 0; o < nopt && o < 2; o++) longopts[nl++] = (struct option){opts[o].name + 2, required_argument, NULL, 256 + o};
  longopts[nl++] = (struct option){"help", no_argument, NULL, 'h'};
  longopts[nl] = (struct option){NULL, 0, NULL, 0};
  const ks_optspec spec = {"gen", longopts, "h", 1};
  /* argv[1] (NAME) stands as getopt's program name */
  if (ks_opt_prescan(&spec, argc - 1, argv + 1)) return 1;
  int started = 0, c;
  while ((c = ks_opt_next(&spec, argc - 1, argv + 1, &started)) != -1) {
    if (c == 'h') {
      fputs(gen_usage, stdout);
      return 2;
    }
    if (c == 1) return ks_cli_error("gen: unexpected argument '%s' for '%s'", optarg, argv[1]);
    if (c < 256 || c >= 256 + nopt) return 1;
    opts[c - 256].text = optarg;
  }
  if (optind < argc - 1) return ks_cli_error("gen: unexpected argument '%s' for '%s'", argv[1 + optind], argv[1]);
  for (int o = 0; o < nopt; o++) {
    if (!opts[o].text)
      return ks_cli_error("gen: %s needs %s N (%s, 1..1000000)", argv[1], opts[o].name, opts[o].what);
    if (parse_count(opts[o].text, &vals[o]))
      return ks_cli_error("gen: %s must be a whole number from 1 to 1000000, got '%s'", opts[o].name, opts[o].text);
  }
  return 0;
}

/* `gen chain --n N`. */
static int gen_chain(int argc, char **argv) {
  gen_option opt = {"--n", "the number of rods", NULL};
  long n = 0;
  int rc = gen_parse(argc, argv, &opt, 1, &n);
  if (rc) return rc == 2 ? 0 : 1;
  return ks_gen_chain_write(stdout, n) ? ks_cli_write_failed("stdout", errno) : 0;
}

/* The message of a generator's failure status; returns the exit status 1. */
static int gen_failed(const char *name, int rc) {
  if (rc == KS_ERR_MEMORY) return ks_cli_error("gen: %s: out of memory", name);
  if (rc == KS_ERR_IO) return ks_cli_write_failed("stdout", errno);
  return ks_cli_error("gen: %s: invalid size", name);
}

/* `gen tree --depth D --branching B`. */
static int gen_tree(int argc, char **argv) {
  gen_option opts[2] = {{"--depth", "the number of levels of rods", NULL},
                        {"--branching", "the number of children of a rod", NULL}};
  long v[2] = {0, 0};
  int rc = gen_parse(argc, argv, opts, 2, v);
  if (rc) return rc == 2 ? 0 : 1;
  long n;
  if (ks_gen_tree_size(v[0], v[1], &n))
    return ks_cli_error("gen: tree --depth %ld --branching %ld has more than %ld rods", v[0], v[1], KS_GEN_MAX);
  rc = ks_gen_tree_write(stdout, v[0], v[1]);
  return rc ? gen_failed("tree", rc) : 0;
}

/* `gen ladder|fourbars|rope|ropeladder --n N`. */
static int gen_sized(int argc, char **argv, int (*write)(FILE *, long)) {
  gen_option opt = {"--n", !strcmp(argv[1], "rope") ? "the number of rods" :
                           !strcmp(argv[1], "ladder") || !strcmp(argv[1], "ropeladder") ? "the number of rungs" :
                           "the number of four-bars", NULL};
  long n = 0;
  int rc = gen_parse(argc, argv, &opt, 1, &n);
  if (rc) return rc == 2 ? 0 : 1;
  if (write == ks_gen_ropeladder_write && n > KS_GEN_MAX / 3)
    return ks_cli_error("gen: ropeladder --n %ld: at most %ld rungs (3 bodies each, %ld bodies in all)", n,
                        KS_GEN_MAX / 3, KS_GEN_MAX);
  rc = write(stdout, n);
  return rc ? gen_failed(argv[1], rc) : 0;
}

/* `kanesim gen ...` (argv[0] is "gen"). */
int ks_cmd_gen(int argc, char **argv) {
  if (argc < 2) return ks_cli_error("gen: no generator given (available: " GEN_NAMES ")");
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
    fputs(gen_usage, stdout);
    return 0;
  }
  if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
    ks_cli_print_version();
    return 0;
  }
  if (!strcmp(argv[1], "chain")) return gen_chain(argc, argv);
  if (!strcmp(argv[1], "tree")) return gen_tree(argc, argv);
  if (!strcmp(argv[1], "ladder")) return gen_sized(argc, argv, ks_gen_ladder_write);
  if (!strcmp(argv[1], "fourbars")) return gen_sized(argc, argv, ks_gen_fourbars_write);
  if (!strcmp(argv[1], "rope")) return gen_sized(argc, argv, ks_gen_rope_write);
  if (!strcmp(argv[1], "ropeladder")) return gen_sized(argc, argv, ks_gen_ropeladder_write);
  static const char *const names[] = {"chain", "tree", "ladder", "fourbars", "rope", "ropeladder"};
  const char *s = ks_opt_suggest(argv[1], names, 6);
  if (s) return ks_cli_error("gen: unknown generator '%s' (did you mean '%s'?)", argv[1], s);
  return ks_cli_error("gen: unknown generator '%s' (available: " GEN_NAMES ")", argv[1]);
}
