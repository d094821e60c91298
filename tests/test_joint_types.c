/* The joint type tables (lib/src/scene/joint_types.c) against the mechanics
 * of each joint and against the compiled model. Checked:
 *   table: a joint of d degrees of freedom between two rigid bodies imposes
 *     6 − d rows and has d rates (distance: 1 row, no coordinates; free: 0
 *     rows), one more coordinate than rates where a quaternion is kept
 *     (spherical, free); names round-trip, unknown names and invalid types
 *     are refused;
 *   model: one joint of each type between the ground and a rigid body,
 *     compiled: its rows (joint_rows.c) number ks_joint_type_ncon, its
 *     coordinates and rates ks_joint_type_nq / nu, and the body's mobility
 *     (assembly's rank decision) is 6 − ncon.
 *
 *   test_joint_types table|model */
#include <stdio.h>
#include <string.h>

#include "testutil.h"

/* Degrees of freedom of each type's relative motion (textbook kinematic pairs). */
static const struct { const char *name; int dof, quat; } pairs[KS_JOINT_NTYPES] = {
    [KS_JOINT_REVOLUTE] = {"revolute", 1, 0},     [KS_JOINT_PRISMATIC] = {"prismatic", 1, 0},
    [KS_JOINT_SPHERICAL] = {"spherical", 3, 1},   [KS_JOINT_UNIVERSAL] = {"universal", 2, 0},
    [KS_JOINT_CYLINDRICAL] = {"cylindrical", 2, 0}, [KS_JOINT_PLANAR] = {"planar", 3, 0},
    [KS_JOINT_FIXED] = {"fixed", 0, 0},           [KS_JOINT_FREE] = {"free", 6, 1},
    [KS_JOINT_DISTANCE] = {"distance", 5, 0}};

static void test_table(void) {
  for (int t = 0; t < KS_JOINT_NTYPES; t++) {
    const ks_joint_type jt = (ks_joint_type)t;
    const int dof = pairs[t].dof, coords = t == KS_JOINT_DISTANCE ? 0 : dof; /* a distance joint has no coordinates */
    CHECK(ks_joint_type_ncon(jt) == 6 - dof, "%s: ncon %d, want %d", pairs[t].name, ks_joint_type_ncon(jt), 6 - dof);
    CHECK(ks_joint_type_nu(jt) == coords, "%s: nu %d, want %d", pairs[t].name, ks_joint_type_nu(jt), coords);
    CHECK(ks_joint_type_nq(jt) == coords + pairs[t].quat, "%s: nq %d, want %d", pairs[t].name, ks_joint_type_nq(jt),
          coords + pairs[t].quat);
    CHECK(!strcmp(ks_joint_type_name(jt), pairs[t].name), "type %d: name '%s', want '%s'", t, ks_joint_type_name(jt),
          pairs[t].name);
    ks_joint_type back = KS_JOINT_NTYPES;
    CHECK(ks_joint_type_from_name(pairs[t].name, &back) == KS_OK && back == jt, "%s: from_name gives %d", pairs[t].name,
          (int)back);
  }
  const char *bad[] = {"", "Revolute", "hinge", "revolute ", "unknown"};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    ks_joint_type t = KS_JOINT_FIXED;
    CHECK(ks_joint_type_from_name(bad[i], &t) == KS_ERR_ARGUMENT && t == KS_JOINT_FIXED, "'%s' accepted", bad[i]);
  }
  ks_joint_type t = KS_JOINT_FIXED;
  CHECK(ks_joint_type_from_name(NULL, &t) == KS_ERR_ARGUMENT, "NULL name accepted");
  const int invalid[] = {-1, KS_JOINT_NTYPES, 1000};
  for (size_t i = 0; i < sizeof invalid / sizeof invalid[0]; i++) {
    ks_joint_type jt = (ks_joint_type)invalid[i];
    CHECK(ks_joint_type_nq(jt) == 0 && ks_joint_type_nu(jt) == 0 && ks_joint_type_ncon(jt) == 0 &&
              !strcmp(ks_joint_type_name(jt), "unknown"),
          "invalid type %d not refused", invalid[i]);
  }
  printf("table: %d types against their kinematic pairs\n", KS_JOINT_NTYPES);
}

static void test_model(void) {
  for (int t = 0; t < KS_JOINT_NTYPES; t++) {
    const char *extra = t == KS_JOINT_DISTANCE ? ", \"length\": 0.5" : "";
    char *text = tu_strf(
        "{\"name\": \"one %s joint\", \"gravity\": [0, -9.81, 0],"
        " \"bodies\": [{\"name\": \"B\", \"mass\": 1.5, \"inertia\": [0.1, 0.2, 0.3], \"position\": [1.0, 0, 0]}],"
        " \"joints\": [{\"name\": \"j\", \"type\": \"%s\", \"parent\": \"ground\", \"child\": \"B\","
        " \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}%s}],"
        " \"forces\": [], \"simulation\": {\"t_end\": 1, \"dt_out\": 0.1}}",
        pairs[t].name, pairs[t].name, extra);
    ks_scene *sc;
    ks_model *m;
    if (!tu_model_open(text, 0, &sc, &m)) {
      const ks_joint_type jt = (ks_joint_type)t;
      printf("model %-12s rows %d, nq %d, nu %d, dof %d\n", pairs[t].name, m->joint_nrow[0], m->joint_nq[0],
             m->joint_nu[0], m->ndof);
      CHECK(m->joint_nrow[0] == ks_joint_type_ncon(jt) && m->nrow == ks_joint_type_ncon(jt), "%s: %d rows, table %d",
            pairs[t].name, m->joint_nrow[0], ks_joint_type_ncon(jt));
      CHECK(m->joint_nq[0] == ks_joint_type_nq(jt) && m->joint_nu[0] == ks_joint_type_nu(jt), "%s: nq %d nu %d, table %d %d",
            pairs[t].name, m->joint_nq[0], m->joint_nu[0], ks_joint_type_nq(jt), ks_joint_type_nu(jt));
      CHECK(m->ndof == 6 - ks_joint_type_ncon(jt), "%s: mobility %d, want %d", pairs[t].name, m->ndof,
            6 - ks_joint_type_ncon(jt));
      ks_model_free(&m);
      ks_scene_free(&sc);
    }
    free(text);
  }
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: test_joint_types table|model\n");
    return 2;
  }
  if (!strcmp(argv[1], "table")) test_table();
  else if (!strcmp(argv[1], "model")) test_model();
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("joint_types");
}
