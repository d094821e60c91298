/* Output columns of sim/output.c through the public API: ks_sim_column_index
 * (issue 17) is the inverse of ks_sim_column_name on every column of the
 * rhombic linkage with and without joint loads and of a rope of spherical
 * joints (columns q1.. u1.. a1..), and -1 for a name that is no column: a
 * prefix, a name with a space or another case, a joint that does not exist,
 * a load column without reactions, "" and NULL.
 *
 *   test_output SCENE_DIR */
#include "testutil.h"

/* Every column's name gives back its index; the names no column has give -1. */
static void check_columns(const char *what, const ks_sim *s) {
  int n = ks_sim_ncolumns(s);
  CHECK(n > 1, "%s: %d columns", what, n);
  for (int i = 0; i < n; i++) {
    const char *name = ks_sim_column_name(s, i);
    CHECK(ks_sim_column_index(s, name) == i, "%s: column %d '%s' found at %d", what, i, name,
          ks_sim_column_index(s, name));
  }
  CHECK(ks_sim_column_index(s, "t") == 0, "%s: t at %d", what, ks_sim_column_index(s, "t"));
  static const char *absent[] = {"", "T", "t ", " t", "pin", "pin1", "pin1.", "pin1.q ", "PIN1.q", "pin9.q", "pin1.q1",
                                 "rod1", "rod1.X", "ball1.q", "ball1.q0", "ball1.q8"};
  for (size_t k = 0; k < sizeof absent / sizeof absent[0]; k++)
    CHECK(ks_sim_column_index(s, absent[k]) == -1, "%s: '%s' found at %d", what, absent[k],
          ks_sim_column_index(s, absent[k]));
  CHECK(ks_sim_column_index(s, NULL) == -1, "%s: NULL found", what);
}

/* A simulation of text (a path when is_path) with or without reactions, checked. */
static void check_scene(const char *what, const char *text, int is_path, int reactions, const char *present,
                        const char *missing) {
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.reactions = reactions;
  tu_run r;
  if (tu_open(&r, text, is_path, &o)) return;
  check_columns(what, r.sim);
  if (present) {
    int i = ks_sim_column_index(r.sim, present);
    CHECK(i > 0 && !strcmp(ks_sim_column_name(r.sim, i), present), "%s: '%s' at %d", what, present, i);
  }
  if (missing) CHECK(ks_sim_column_index(r.sim, missing) == -1, "%s: '%s' found", what, missing);
  tu_close(&r);
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: test_output SCENE_DIR\n");
    return 2;
  }
  char *rhombic = tu_strf("%s/rhombic_linkage.json", argv[1]);
  check_scene("rhombic", rhombic, 1, 0, "pin4.u", "pin4.Fy");
  check_scene("rhombic reactions", rhombic, 1, 1, "pin4.Fy", "pin5.Fy");
  char *rope = tu_gen_text("rope", 3, 0);
  if (rope) {
    check_scene("rope", rope, 0, 1, "ball3.a3", "ball3.q");
    check_scene("rope no reactions", rope, 0, 0, "ball1.q4", "ball1.Mz");
  }
  free(rope);
  free(rhombic);
  return tu_result(argv[0]);
}
