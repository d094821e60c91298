/* `kanesim gen GENERATOR [options]`: print a generated scene on stdout. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* `gen chain --n N`. */
static int gen_chain(int argc, char **argv) {
  const char *ntext = NULL;
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "--n") || !strcmp(argv[i], "-n")) {
      if (i + 1 >= argc) return ks_cli_error("gen: --n needs a value (the number of rods, 1..1000000)");
      ntext = argv[++i];
    } else if (!strncmp(argv[i], "--n=", 4)) {
      ntext = argv[i] + 4;
    } else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      fputs(gen_usage, stdout);
      return 0;
    } else {
      return ks_cli_error("gen: unknown option '%s' for 'chain' (usage: kanesim gen chain --n N)", argv[i]);
    }
  }
  if (!ntext) return ks_cli_error("gen: chain needs --n N (the number of rods, 1..1000000)");
  long n;
  if (parse_count(ntext, &n))
    return ks_cli_error("gen: --n must be a whole number from 1 to 1000000, got '%s'", ntext);
  return ks_gen_chain_write(stdout, n) ? ks_cli_write_failed("stdout", errno) : 0;
}

/* One option of a generator: its name ("--n"), what it counts (for messages)
 * and the text given (NULL: absent). */
typedef struct {
  const char *name;
  const char *what;
  const char *text;
} gen_option;

/* Parse `gen NAME --opt V ...` (argv[1] is NAME) into opts and their values
 * (each 1..10^6) into vals. Returns 0, 1 after an `error:` line, or 2 after
 * printing the usage (--help). */
static int gen_parse(int argc, char **argv, const char *usage_line, gen_option *opts, int nopt, long *vals) {
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      fputs(gen_usage, stdout);
      return 2;
    }
    /* --name V, --name=V, or -name V (as chain's -n); opts[o].name is "--name" */
    const char *a = argv[i][0] != '-' ? "" : argv[i] + (argv[i][1] == '-' ? 2 : 1);
    int o = 0;
    size_t len = 0;
    for (; o < nopt; o++) {
      len = strlen(opts[o].name + 2);
      if (*a && !strncmp(a, opts[o].name + 2, len) && (a[len] == '\0' || a[len] == '=')) break;
    }
    if (o == nopt) return ks_cli_error("gen: unknown option '%s' for '%s' (usage: %s)", argv[i], argv[1], usage_line);
    if (a[len] == '=') {
      opts[o].text = a + len + 1;
    } else {
      if (i + 1 >= argc) return ks_cli_error("gen: %s needs a value (%s, 1..1000000)", opts[o].name, opts[o].what);
      opts[o].text = argv[++i];
    }
  }
  for (int o = 0; o < nopt; o++) {
    if (!opts[o].text)
      return ks_cli_error("gen: %s needs %s (%s, 1..1000000)", argv[1], opts[o].name, opts[o].what);
    if (parse_count(opts[o].text, &vals[o]))
      return ks_cli_error("gen: %s must be a whole number from 1 to 1000000, got '%s'", opts[o].name, opts[o].text);
  }
  return 0;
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
  int rc = gen_parse(argc, argv, "kanesim gen tree --depth D --branching B", opts, 2, v);
  if (rc) return rc == 2 ? 0 : 1;
  long n;
  if (ks_gen_tree_size(v[0], v[1], &n))
    return ks_cli_error("gen: tree --depth %ld --branching %ld has more than %ld rods", v[0], v[1], KS_GEN_MAX);
  rc = ks_gen_tree_write(stdout, v[0], v[1]);
  return rc ? gen_failed("tree", rc) : 0;
}

/* `gen ladder|fourbars|rope|ropeladder --n N`. */
static int gen_sized(int argc, char **argv, int (*write)(FILE *, long)) {
  char usage_line[64];
  snprintf(usage_line, sizeof usage_line, "kanesim gen %s --n N", argv[1]);
  gen_option opt = {"--n", !strcmp(argv[1], "rope") ? "the number of rods" :
                           !strcmp(argv[1], "ladder") || !strcmp(argv[1], "ropeladder") ? "the number of rungs" :
                           "the number of four-bars", NULL};
  long n = 0;
  int rc = gen_parse(argc, argv, usage_line, &opt, 1, &n);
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
  if (!strcmp(argv[1], "chain")) return gen_chain(argc, argv);
  if (!strcmp(argv[1], "tree")) return gen_tree(argc, argv);
  if (!strcmp(argv[1], "ladder")) return gen_sized(argc, argv, ks_gen_ladder_write);
  if (!strcmp(argv[1], "fourbars")) return gen_sized(argc, argv, ks_gen_fourbars_write);
  if (!strcmp(argv[1], "rope")) return gen_sized(argc, argv, ks_gen_rope_write);
  if (!strcmp(argv[1], "ropeladder")) return gen_sized(argc, argv, ks_gen_ropeladder_write);
  return ks_cli_error("gen: unknown generator '%s' (available: " GEN_NAMES ")", argv[1]);
}
