/* libFuzzer harness over the whole path a scene file takes: the text is
 * loaded (ks_scene_load_string), compiled (ks_model_compile), and simulated
 * for a few short advances on each formulation: joint coordinates, maximal
 * coordinates (planar mode where the scene allows it) and maximal 3-D
 * (no_planar). Bounded so one input stays in milliseconds: at most
 * FUZZ_MAX_STEPS integrator steps per run, FUZZ_NOUT advances of FUZZ_DT.
 *
 * Nothing is rejected silently: every failure must come back as a negative
 * status, the out pointer NULL and a one-line error text (CONTRACT.md: one
 * `error:` line), every scene warning must be one line; anything else
 * aborts with the reason, which libFuzzer (or the replay driver,
 * fuzz_replay.c) reports as a crash. Every path frees what it made, so
 * LeakSanitizer sees a leak as a leak.
 *
 * Built as the fuzzer with clang (-DKANESIM_FUZZ=ON, tests/fuzz.cmake) and,
 * in every build, into fuzz_replay, which feeds tests/fuzz/corpus/ to the
 * same entry point as an ordinary ctest. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "kanesim/sim.h"

#define FUZZ_DT 1e-3        /* output interval of the advances (s) */
#define FUZZ_NOUT 3         /* advances per run */
#define FUZZ_MAX_STEPS 40   /* integrator steps per run, over all advances */
#define FUZZ_MAX_COLUMNS 100000 /* more output columns than 4 kB of scene can make */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* 1: one line on stdout per stage and outcome (fuzz_replay sets it; the fuzzer keeps quiet). */
extern int ks_fuzz_verbose;
int ks_fuzz_verbose;

/* Report a broken invariant and abort (the fuzzer's crash). */
static void broken(const char *stage, const char *what, const ks_error *err) {
  fprintf(stderr, "fuzz_scene: %s: %s (code %d, text \"%s\")\n", stage, what, err ? err->code : 0,
          err ? err->text : "");
  abort();
}

/* A failed call must say why: negative status, recorded in err, one non-empty line. */
static void check_failure(const char *stage, int rc, const ks_error *err) {
  if (rc >= 0) broken(stage, "failure with a non-negative status", err);
  if (err->code != rc) broken(stage, "status differs from err.code", err);
  if (!err->text[0]) broken(stage, "failure without an error text", err);
  if (strchr(err->text, '\n')) broken(stage, "error text of more than one line", err);
}

/* One short run of model m on formulation f; *planar set to the run's planar flag.
 * Returns 1 if the simulation was created, 0 if ks_sim_create refused it. */
static int run(const ks_model *m, int f, int no_planar, int *planar) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.formulation = f;
  o.no_planar = no_planar;
  o.reactions = 1;
  o.threads = 1;
  o.max_steps = FUZZ_MAX_STEPS;
  o.t_stop = FUZZ_NOUT * FUZZ_DT;
  ks_sim *s = NULL;
  ks_error err = {0};
  *planar = 0;
  int rc = ks_sim_create(m, &o, &s, &err);
  if (rc) {
    check_failure("ks_sim_create", rc, &err);
    if (s) broken("ks_sim_create", "failure left a simulation", &err);
    if (ks_fuzz_verbose)
      printf("  %s%s: create refused: %s\n", ks_formulation_name(f), no_planar ? " no_planar" : "", err.text);
    return 0;
  }
  if (!s) broken("ks_sim_create", "success without a simulation", &err);
  int ncol = ks_sim_ncolumns(s), nadvance = 0;
  if (ncol < 1 || ncol > FUZZ_MAX_COLUMNS) broken("ks_sim_ncolumns", "column count out of range", NULL);
  for (int i = 0; i < ncol; i++)
    if (!ks_sim_column_name(s, i)) broken("ks_sim_column_name", "NULL column name", NULL);
  double *row = malloc(sizeof *row * (size_t)ncol);
  if (!row) abort();
  for (int k = 0; k <= FUZZ_NOUT; k++) {
    double t = k * FUZZ_DT;
    if (k > 0) {
      rc = ks_sim_advance(s, t, &err);
      if (rc) {
        check_failure("ks_sim_advance", rc, &err);
        break;
      }
      if (fabs(ks_sim_time(s) - t) > 1e-12) broken("ks_sim_advance", "success away from tout", &err);
      nadvance++;
    }
    rc = ks_sim_output_row(s, row, &err);
    if (rc) {
      check_failure("ks_sim_output_row", rc, &err);
      break;
    }
  }
  double kinetic, potential;
  ks_sim_energy(s, &kinetic, &potential);
  ks_sim_stats st;
  ks_sim_get_stats(s, &st);
  if (st.formulation != KS_FORMULATION_MAXIMAL && st.formulation != KS_FORMULATION_JOINT &&
      st.formulation != KS_FORMULATION_REDUCED)
    broken("ks_sim_get_stats", "formulation in use is neither maximal, joint nor reduced", NULL);
  *planar = st.planar;
  if (ks_fuzz_verbose)
    printf("  %s%s%s: %d of %d advances, %ld steps, t = %.9g%s%s\n", ks_formulation_name(st.formulation),
           no_planar ? " no_planar" : "", st.planar ? " planar" : "", nadvance, FUZZ_NOUT, st.steps,
           ks_sim_time(s), rc ? ": " : "", rc ? err.text : "");
  free(row);
  ks_sim_free(&s);
  if (s) broken("ks_sim_free", "pointer not reset", NULL);
  return 1;
}

/* libFuzzer's entry point: one scene text, any bytes. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = malloc(size + 1);
  if (!text) abort();
  memcpy(text, data, size);
  text[size] = '\0'; /* an embedded NUL ends the text, as in a C string */
  ks_scene *scene = NULL;
  ks_error err = {0};
  int rc = ks_scene_load_string(text, "<fuzz>", &scene, &err);
  free(text); /* the scene owns copies of what it keeps */
  if (rc) {
    check_failure("ks_scene_load_string", rc, &err);
    if (scene) broken("ks_scene_load_string", "failure left a scene", &err);
    if (ks_fuzz_verbose) printf("  load refused: %s\n", err.text);
    return 0;
  }
  if (!scene) broken("ks_scene_load_string", "success without a scene", &err);
  for (int i = 0; i < scene->nwarning; i++) /* scene.h: one line each */
    if (!scene->warnings[i] || strchr(scene->warnings[i], '\n'))
      broken("ks_scene_load_string", "a warning that is not one line", NULL);
  ks_model *m = NULL;
  rc = ks_model_compile(scene, &m, &err);
  if (rc) {
    check_failure("ks_model_compile", rc, &err);
    if (m) broken("ks_model_compile", "failure left a model", &err);
    if (ks_fuzz_verbose) printf("  compile refused: %s\n", err.text);
  } else {
    if (!m) broken("ks_model_compile", "success without a model", &err);
    char why[256];
    (void)ks_formulation_choose(m, why, (int)sizeof why);
    int planar = 0;
    (void)run(m, KS_FORMULATION_JOINT, 0, &planar);
    if (m->nclosure_row > 0) (void)run(m, KS_FORMULATION_REDUCED, 0, &planar);
    int created = run(m, KS_FORMULATION_MAXIMAL, 0, &planar);
    /* A maximal run created but not planar was already the 3-D path. */
    if (!created || planar) (void)run(m, KS_FORMULATION_MAXIMAL, 1, &planar);
    ks_model_free(&m);
  }
  ks_scene_free(&scene);
  if (scene) broken("ks_scene_free", "pointer not reset", NULL);
  return 0;
}
