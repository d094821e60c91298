/* A program built against an installed kanesim (tests/install.cmake): load a
 * scene file, simulate it with joint loads to T_END with output rows every DT
 * (as `kanesim run SCENE --t-end T_END --dt-out DT --reactions -o FILE`), and
 * print the named columns of the last row as NAME=VALUE (%.17g, as the CSV).
 *   consumer_c SCENE T_END DT COLUMN... */
#include <kanesim/model.h>
#include <kanesim/scene.h>
#include <kanesim/sim.h>
#include <kanesim/version.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv) {
  if (argc < 5) {
    fprintf(stderr, "usage: %s SCENE T_END DT COLUMN...\n", argv[0]);
    return 2;
  }
  if (strcmp(ks_version(), KANESIM_VERSION_STRING) != 0) {
    fprintf(stderr, "library %s, headers %s\n", ks_version(), KANESIM_VERSION_STRING);
    return 1;
  }
  double t_end = atof(argv[2]), dt = atof(argv[3]);
  ks_error err = {0};
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  ks_sim *sim = NULL;
  double *row = NULL;
  int status = 1;
  if (ks_scene_load_file(argv[1], &scene, &err) || ks_model_compile(scene, &model, &err)) goto done;
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.reactions = 1;
  o.t_stop = t_end;
  if (ks_sim_create(model, &o, &sim, &err)) goto done;
  int ncol = ks_sim_ncolumns(sim);
  row = malloc(sizeof(double) * (size_t)ncol);
  if (!row) goto done;
  for (long k = 0;; k++) { /* the CLI's output times: k dt below t_end, then t_end */
    double t = k * dt < t_end * (1 - 1e-12) ? k * dt : t_end;
    if (k > 0 && ks_sim_advance(sim, t, &err)) goto done;
    if (ks_sim_output_row(sim, row, &err)) goto done;
    if (t == t_end) break;
  }
  for (int a = 4; a < argc; a++) {
    int i = 0;
    while (i < ncol && strcmp(ks_sim_column_name(sim, i), argv[a]) != 0) i++;
    if (i == ncol) {
      fprintf(stderr, "no column '%s'\n", argv[a]);
      goto done;
    }
    printf("%s=%.17g\n", argv[a], row[i]);
  }
  status = 0;
done:
  if (status && err.text[0]) fprintf(stderr, "error: %s\n", err.text);
  free(row);
  ks_sim_free(&sim);
  ks_model_free(&model);
  ks_scene_free(&scene);
  return status;
}
