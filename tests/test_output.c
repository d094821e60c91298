/* Output columns of sim/output.c through the public API: ks_sim_column_index
 * (issue 17) is the inverse of ks_sim_column_name on every column of the
 * rhombic linkage with and without joint loads and of a rope of spherical
 * joints (columns q1.. u1.. a1..), and -1 for a name that is no column: a
 * prefix, a name with a space or another case, a joint that does not exist,
 * a load column without reactions, "" and NULL. The row, pose and load
 * accessors against the row (check_accessors).
 *
 *   test_output SCENE_DIR */
#include <math.h>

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

/* The accessors against the row (rhombic linkage with reactions, at t = 0.3):
 * ks_sim_joint_load equals the joint's Fx..Mz columns bit for bit,
 * ks_sim_body_pose the body's x, y, z columns and a unit quaternion that
 * turns the body's x axis where the body's two pins say (pin k at -h, pin k+1
 * at +h along it); ks_sim_output_row_n refuses a short buffer and fills an
 * exact one; loads without reactions and joint indices out of range are
 * KS_ERR_ARGUMENT. */
static void check_accessors(const char *dir) {
  char *path = tu_strf("%s/rhombic_linkage.json", dir);
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.reactions = 1;
  tu_run r;
  if (tu_open(&r, path, 1, &o)) {
    free(path);
    return;
  }
  ks_error err = {0};
  CHECK(!ks_sim_advance(r.sim, 0.3, &err), "advance: %s", err.text);
  int n = ks_sim_ncolumns(r.sim);
  double *row = calloc((size_t)n + 1, sizeof(double));
  CHECK(ks_sim_output_row_n(r.sim, row, n - 1, &err) == KS_ERR_ARGUMENT && row[0] == 0, "short buffer accepted");
  CHECK(!ks_sim_output_row_n(r.sim, row, n, &err) && row[0] == 0.3, "row: %s", err.text);
  const ks_scene *sc = r.scene;
  static const char *lc[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
  for (int j = 0; j < sc->njoint; j++) {
    double F[3], M[3];
    CHECK(!ks_sim_joint_load(r.sim, j, F, M, &err), "load %d: %s", j, err.text);
    for (int k = 0; k < 6; k++) {
      char name[300];
      snprintf(name, sizeof name, "%s.%s", sc->joints[j].name, lc[k]);
      double v = k < 3 ? F[k] : M[k - 3], c = row[ks_sim_column_index(r.sim, name)];
      CHECK(v == c, "%s: accessor %.17g, column %.17g", name, v, c);
    }
  }
  for (int b = 0; b < sc->nbody; b++) {
    double x[3], q[4];
    ks_sim_body_pose(r.sim, b, x, q);
    static const char *ax[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; k++) {
      char name[300];
      snprintf(name, sizeof name, "%s.%s", sc->bodies[b].name, ax[k]);
      CHECK(x[k] == row[ks_sim_column_index(r.sim, name)], "%s: pose %.17g, column differs", name, x[k]);
    }
    double nq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    /* the body x axis in world: first column of R(q) */
    double ex[3] = {1 - 2 * (q[2] * q[2] + q[3] * q[3]), 2 * (q[1] * q[2] + q[0] * q[3]), 2 * (q[1] * q[3] - q[0] * q[2])};
    double off[3] = {0.5 * 0.5, 0, 0}, tip[3];
    ks_sim_body_point(r.sim, b, off, tip);
    double e = 0;
    for (int k = 0; k < 3; k++) e = fmax(e, fabs(tip[k] - (x[k] + 0.25 * ex[k])));
    CHECK(fabs(nq - 1) < 1e-12 && e < 1e-12, "%s: |q| - 1 = %g, the x axis from q off by %g", sc->bodies[b].name, nq - 1, e);
  }
  double F[3], M[3];
  CHECK(ks_sim_joint_load(r.sim, -1, F, M, &err) == KS_ERR_ARGUMENT &&
            ks_sim_joint_load(r.sim, sc->njoint, F, M, &err) == KS_ERR_ARGUMENT,
        "joint index out of range accepted");
  tu_close(&r);
  o.reactions = 0;
  if (!tu_open(&r, path, 1, &o)) {
    int rc = ks_sim_joint_load(r.sim, 0, F, M, &err);
    CHECK(rc == KS_ERR_ARGUMENT && strstr(err.text, "reactions"), "load without reactions: %d '%s'", rc, err.text);
    tu_close(&r);
  }
  free(row);
  free(path);
}

/* --poses and --energy (options poses, energy): BODY.qw .. BODY.qz right
 * after each BODY.z, T and V last (after the loads); their values are
 * ks_sim_body_pose's quaternion and ks_sim_energy's energies at that state,
 * every other column is the row without them bit for bit, and T + V of the
 * frictionless rhombic linkage stays within 1e-6 of its start over 1 s
 * (rtol 1e-8: the integration's energy error is ~1e-8 of T). */
static void check_extras(const char *dir) {
  char *path = tu_strf("%s/rhombic_linkage.json", dir);
  ks_sim_options o;
  ks_sim_options_default(&o);
  o.rtol = 1e-8, o.atol = 1e-10, o.reactions = 1, o.t_stop = 1.0;
  tu_run plain, r;
  if (tu_open(&plain, path, 1, &o)) {
    free(path);
    return;
  }
  o.poses = o.energy = 1;
  if (tu_open(&r, path, 1, &o)) {
    tu_close(&plain);
    free(path);
    return;
  }
  const ks_scene *sc = r.scene;
  int n = ks_sim_ncolumns(r.sim), np = ks_sim_ncolumns(plain.sim);
  CHECK(n == np + 4 * sc->nbody + 2, "%d columns with poses and energy, %d without", n, np);
  CHECK(!strcmp(ks_sim_column_name(r.sim, n - 2), "T") && !strcmp(ks_sim_column_name(r.sim, n - 1), "V"),
        "last columns '%s', '%s'", ks_sim_column_name(r.sim, n - 2), ks_sim_column_name(r.sim, n - 1));
  for (int b = 0; b < sc->nbody; b++) {
    char z[300], qw[300];
    snprintf(z, sizeof z, "%s.z", sc->bodies[b].name);
    snprintf(qw, sizeof qw, "%s.qw", sc->bodies[b].name);
    CHECK(ks_sim_column_index(r.sim, qw) == ks_sim_column_index(r.sim, z) + 1, "%s not right after %s", qw, z);
  }
  double *row = calloc((size_t)n, sizeof(double)), *prow = calloc((size_t)np, sizeof(double)), E0 = 0, drift = 0;
  ks_error err = {0};
  for (int k = 0; k <= 10; k++) {
    double t = 0.1 * k;
    if (k > 0 && (ks_sim_advance(r.sim, t, &err) || ks_sim_advance(plain.sim, t, &err))) {
      CHECK(0, "advance: %s", err.text);
      break;
    }
    if (ks_sim_output_row(r.sim, row, &err) || ks_sim_output_row(plain.sim, prow, &err)) {
      CHECK(0, "row: %s", err.text);
      break;
    }
    int same = 1;
    for (int c = 0; c < np; c++) same &= prow[c] == row[ks_sim_column_index(r.sim, ks_sim_column_name(plain.sim, c))];
    CHECK(same, "t = %g: a column differs from the row without poses and energy", t);
    double T, V;
    ks_sim_energy(r.sim, &T, &V);
    CHECK(row[n - 2] == T && row[n - 1] == V, "t = %g: T, V columns %.17g %.17g, ks_sim_energy %.17g %.17g", t,
          row[n - 2], row[n - 1], T, V);
    if (k == 0) E0 = T + V;
    drift = fmax(drift, fabs(T + V - E0));
    for (int b = 0; b < sc->nbody; b++) {
      double x[3], q[4];
      char qw[300];
      ks_sim_body_pose(r.sim, b, x, q);
      snprintf(qw, sizeof qw, "%s.qw", sc->bodies[b].name);
      int i = ks_sim_column_index(r.sim, qw);
      CHECK(i > 0 && row[i] == q[0] && row[i + 1] == q[1] && row[i + 2] == q[2] && row[i + 3] == q[3],
            "t = %g: %s's quaternion columns differ from its pose", t, sc->bodies[b].name);
    }
  }
  printf("rhombic: |T + V - E0| <= %.3g J over 1 s\n", drift);
  CHECK(drift < 1e-6, "energy drift %.3g J", drift);
  free(row);
  free(prow);
  tu_close(&r);
  tu_close(&plain);
  free(path);
}

/* The output times (ks_output_count, ks_output_time) against known answers. */
static void check_output_times(void) {
  struct { double t_end, dt; long rows; double t_last_but_one; } c[] = {
      {1, 0.01, 101, 0.99}, {1, 0.3, 5, 0.8999999999999999}, {0.3, 0.1, 4, 0.2}, {0, 0.1, 1, 0}, {2.5, 1, 4, 2}};
  for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
    long n = -1;
    ks_error err = {0};
    CHECK(ks_output_count(c[i].t_end, c[i].dt, &n, &err) == 0 && n == c[i].rows, "t_end %g dt %g: %ld rows (%s)",
          c[i].t_end, c[i].dt, n, err.text);
    if (n != c[i].rows) continue;
    CHECK(ks_output_time(n - 1, n, c[i].t_end, c[i].dt) == c[i].t_end, "t_end %g dt %g: last row", c[i].t_end, c[i].dt);
    if (n > 1)
      CHECK(ks_output_time(n - 2, n, c[i].t_end, c[i].dt) == c[i].t_last_but_one, "t_end %g dt %g: row %ld at %.17g",
            c[i].t_end, c[i].dt, n - 2, ks_output_time(n - 2, n, c[i].t_end, c[i].dt));
  }
  long n = 7;
  ks_error err = {0};
  CHECK(ks_output_count(1, 0, &n, &err) == KS_ERR_ARGUMENT && n == 7, "dt 0 accepted");
  CHECK(ks_output_count(1e300, 1e-300, &n, &err) == KS_ERR_ARGUMENT && strstr(err.text, "output rows"),
        "10^600 rows accepted: %s", err.text);
}

int main(int argc, char **argv) {
  check_output_times();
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
  check_accessors(argv[1]);
  check_extras(argv[1]);
  return tu_result(argv[0]);
}
