/* The structural facts a compile records (model/structure.c) and the
 * formulation choice made from them (sim/formulation.c), against known
 * answers of generated scenes:
 *   - loop-closure rows: a planar four-bar's revolute closure keeps 2 rows
 *     (its 3 out-of-plane ones are dependent), a spherical closure 3;
 *   - the plane: a chain of revolutes about z lies in a plane of normal ±z,
 *     with in-plane axes e1 x e2 = n; a spherical joint breaks it, named;
 *   - the joint path: declined above KS_JOINT_MAX_DENSE closure-Jacobian
 *     entries (ropeladder 430 / 431 rungs straddle it);
 *   - auto: the reduced formulation for closures on a narrow spanning tree,
 *     planar and 3-D alike and past the dense joint path's cap (fourbars 13 /
 *     5000, ropeladder 14 / 431), with the reasons. */
#include <math.h>

#include "testutil.h"

#include "kanesim/sim.h"
#include "model/structure.h"

typedef struct {
  const char *kind;
  long n;
  int closure_rows, planar, joint_path, formulation;
  const char *why; /* a phrase of the formulation reason */
} case_t;

/* The compile's record and the choice of one generated scene. */
static void check_case(const case_t *c) {
  char *text = tu_gen_text(c->kind, c->n, 0);
  ks_scene *sc;
  ks_model *m;
  if (!text || tu_model_open(text, 0, &sc, &m)) {
    free(text);
    CHECK(0, "%s %ld: not generated or compiled", c->kind, c->n);
    return;
  }
  int rows = 0;
  for (int r = 0; r < m->nrow; r++) rows += ks_model_closure_row(m, r);
  CHECK(m->nclosure_row == c->closure_rows && rows == c->closure_rows, "%s %ld: %d closure rows recorded, %d counted, expected %d",
        c->kind, c->n, m->nclosure_row, rows, c->closure_rows);
  CHECK(m->planar == c->planar, "%s %ld: planar %d, expected %d (%s)", c->kind, c->n, m->planar, c->planar,
        m->planar_why);
  char why[256];
  CHECK(ks_model_planar(m, why, sizeof why) == c->planar, "%s %ld: ks_model_planar disagrees", c->kind, c->n);
  if (c->planar) {
    const double *n = m->plane, *e1 = m->plane + 3, *e2 = m->plane + 6;
    double x[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double err = 0;
    for (int k = 0; k < 3; k++) err = fmax(err, fabs(x[k] - n[k]));
    /* every generator turns its revolutes about world z */
    CHECK(fabs(fabs(n[2]) - 1) < 1e-15 && err < 1e-15, "%s %ld: plane normal [%g %g %g], e1 x e2 off by %g", c->kind,
          c->n, n[0], n[1], n[2], err);
  } else {
    CHECK(strstr(m->planar_why, "is spherical") != NULL, "%s %ld: planar_why '%s'", c->kind, c->n, m->planar_why);
  }
  CHECK(m->joint_path == c->joint_path, "%s %ld: joint_path %d, expected %d (%s)", c->kind, c->n, m->joint_path,
        c->joint_path, m->joint_path_why);
  if (!c->joint_path)
    CHECK(strstr(m->joint_path_why, "closure Jacobian is too large") != NULL, "%s %ld: joint_path_why '%s'", c->kind,
          c->n, m->joint_path_why);
  int f = ks_formulation_choose(m, why, sizeof why);
  CHECK(f == c->formulation && strstr(why, c->why) != NULL, "%s %ld: auto chose %s (%s), expected %s (...%s...)",
        c->kind, c->n, ks_formulation_name(f), why, ks_formulation_name(c->formulation), c->why);
  printf("%s %ld: closure rows %d, planar %d, joint path %d, auto %s: %s\n", c->kind, c->n, m->nclosure_row, m->planar,
         m->joint_path, ks_formulation_name(f), why);
  ks_model_free(&m);
  ks_scene_free(&sc);
  free(text);
}

int main(void) {
  const int J = KS_FORMULATION_JOINT, M = KS_FORMULATION_MAXIMAL, R = KS_FORMULATION_REDUCED;
  const case_t cases[] = {
      {"chain", 5, 0, 1, 1, J, "no loop closures"},
      {"rope", 3, 0, 0, 1, J, "no loop closures"},
      {"fourbars", 1, 2, 1, 1, R, "2 loop-closure rows eliminated where they close (at most 2 open"},
      {"fourbars", 12, 24, 1, 1, R, "24 loop-closure rows eliminated where they close (at most 4 open"},
      {"fourbars", 13, 26, 1, 1, R, "26 loop-closure rows eliminated where they close (at most 4 open"},
      {"fourbars", 5000, 10000, 1, 0, R, "10000 loop-closure rows eliminated where they close (at most 4 open"},
      {"ladder", 5, 10, 1, 1, R, "10 loop-closure rows eliminated where they close (at most 4 open"},
      {"ladder", 600, 1200, 1, 0, R, "1200 loop-closure rows eliminated where they close (at most 4 open"},
      {"ropeladder", 13, 39, 0, 1, R, "39 loop-closure rows eliminated where they close (at most 6 open"},
      {"ropeladder", 14, 42, 0, 1, R, "42 loop-closure rows eliminated where they close (at most 6 open"},
      {"ropeladder", 430, 1290, 0, 1, R, "1290 loop-closure rows eliminated where they close (at most 6 open"},
      {"ropeladder", 431, 1293, 0, 0, R, "1293 loop-closure rows eliminated where they close (at most 6 open"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) check_case(&cases[i]);
  CHECK(!strcmp(ks_formulation_name(KS_FORMULATION_AUTO), "auto") && !strcmp(ks_formulation_name(J), "joint") &&
            !strcmp(ks_formulation_name(M), "maximal") && !strcmp(ks_formulation_name(R), "reduced"),
        "formulation names");
  return tu_result("structure");
}
