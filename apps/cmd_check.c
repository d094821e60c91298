/* kanesim check: validate a scene and print its structure. */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "kanesim/model.h"
#include "kanesim/sim.h"
#include "scene_cli.h"

/* Print the model's structure as key=value lines. */
static void print_structure(const ks_model *m) {
  printf("bodies=%d\n", m->nbody);
  printf("joints=%d\n", m->njoint);
  printf("coordinates=%d\n", m->nv);
  printf("constraints=%d\n", m->nrow);
  printf("redundant=%d\n", m->nrow - m->nrow_active);
  printf("dof=%d\n", m->ndof);
  printf("loop_blocks=%d\n", m->nblock);
  int closures = 0;
  for (int j = 0; j < m->njoint; j++) closures += !m->joint_in_tree[j];
  printf("loop_closures=%d\n", closures);
  char why[256];
  int f = ks_formulation_choose(m, why, sizeof why);
  printf("formulation=%s\n", ks_formulation_name(f));
  printf("formulation_reason=%s\n", why);
  /* the integrator `run --integrator auto` picks at the default tolerances (issue 16) */
  char iwhy[512];
  int integ = ks_integrator_choose(m, NULL, iwhy, sizeof iwhy);
  printf("integrator=%s\n", ks_integrator_name(integ));
  printf("integrator_reason=%s\n", iwhy);
  /* planar mode: three coordinates per body on the maximal path (issue #4) */
  char pwhy[256];
  int planar = ks_model_planar(m, pwhy, sizeof pwhy);
  printf("planar=%d\n", planar);
  if (!planar) printf("planar_reason=%s\n", pwhy);
  for (int r = 0; r < m->nrow; r++)
    if (m->row_active[r] < 0)
      printf("redundant_row=%s.%s\n", m->scene->joints[m->row_joint[r]].name,
             ks_comp_name(m->row_comp[r]));
}

/* kanesim check SCENE.json */
int ks_cmd_check(int argc, char **argv) {
  if (argc != 2 || argv[1][0] == '-')
    return ks_cli_error("check: usage: kanesim check SCENE.json");
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  if (ks_cli_load(argv[1], &scene, &model)) return 1;
  print_structure(model);
  ks_model_free(&model);
  ks_scene_free(&scene);
  return 0;
}
