/* kanesim check: validate a scene and print its structure. */
#include <stdio.h>
#include <string.h>

#include "cli_opts.h"
#include "commands.h"
#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"
#include "scene_cli.h"

static const char check_usage[] =
    "usage: kanesim check SCENE [--strict]\n"
    "Validate SCENE (a .json file, '-' for JSON on standard input, or a generated scene\n"
    "gen:NAME:KEY=V.. as kanesim run takes it) and print its structure, one key=value a\n"
    "line: bodies, joints, coordinates, constraints, redundant, dof, loop_blocks,\n"
    "loop_closures, formulation (the one run's auto picks) and its reason, integrator\n"
    "and its reason, planar, when the assembly moved the given q0 / u0 assembly_q,\n"
    "assembly_q_unit, assembly_q_at (the largest coordinate change, its unit and column)\n"
    "and the same for assembly_u, then one redundant_row=JOINT.C line per dependent row.\n"
    "  --strict        an unknown key in the scene is an error, not a warning\n"
    "  -h, --help      this text;  -V, --version  the version\n";

static const struct option check_long[] = {
    {"help", no_argument, NULL, 'h'}, {"version", no_argument, NULL, 'V'},
    {"strict", no_argument, NULL, 'S'}, {NULL, 0, NULL, 0}};

/* kanesim check SCENE */
int ks_cmd_check(int argc, char **argv) {
  const ks_optspec spec = {"check", check_long, "hV", 0};
  if (ks_opt_prescan(&spec, argc, argv)) return 1;
  const char *path = NULL;
  int started = 0, c, nscene = 0, strict = 0;
  while ((c = ks_opt_next(&spec, argc, argv, &started)) != -1) {
    if (c == 'h') {
      fputs(check_usage, stdout);
      return 0;
    }
    if (c == 'V') {
      ks_cli_print_version();
      return 0;
    }
    if (c == 'S') {
      strict = 1;
      continue;
    }
    if (c != 1) return 1;
    path = optarg;
    nscene++;
  }
  for (int i = optind; i < argc; i++) path = argv[i], nscene++;
  if (nscene != 1) return ks_cli_error("check: usage: kanesim check SCENE.json");
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  if (ks_cli_load(path, strict ? KS_SCENE_STRICT : 0, &scene, &model)) return 1;
  /* a write error sets stdout's error flag: main() reports it in one line */
  (void)ks_model_report(model, stdout);
  ks_model_free(&model);
  ks_scene_free(&scene);
  return 0;
}
