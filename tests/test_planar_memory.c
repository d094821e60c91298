/* Planar-mode output rows without the 3-D acceleration system (output.c,
 * planar_loads.c): accelerations and joint loads from the planar engine's own
 * acceleration-level solve against the 3-D path (--no-planar) at the same
 * state, and the 3-D system never built for a flat scene.
 *
 * The state: 0.3 s into a planar run, projected onto the constraints (3-D
 * projection, positions to round-off, J v = 0), and made the model's initial
 * state. On the constraints both systems are the same equations, so every
 * column agrees to round-off (measured 1.6e-15..2.5e-13 relative, Andrews'
 * squeezer 1.2e-12: links of 7..40 mm, loads ~1e3 N; TOL 1e-12, 1e-11 for it). Off them
 * (an integrated state: |J v| ~ 1e-9 m/s) they differ at that level: the 3-D
 * rows measure along parent-frame axes, the planar ones along world axes, and
 * their J̇v terms differ by ~ω |J v|.
 *
 *   test_planar_memory rows|fallback SCENE_DIR */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include "testutil.h"
#include "engine/planar/planar_engine.h"
#include "model/projection.h"
#include "testsim.h"

/* Agreement of the two paths' rows on the constraints (see the top). */
#define TOL 1e-12

/* Scene text of a generator (malloc'd). */
static char *gen_text(const char *kind, long n) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return NULL;
  int rc = !strcmp(kind, "chain") ? ks_gen_chain_write(f, n)
           : !strcmp(kind, "fourbars") ? ks_gen_fourbars_write(f, n)
                                       : ks_gen_ladder_write(f, n);
  fclose(f);
  if (rc) { free(buf); return NULL; }
  return buf;
}

/* Load and compile a scene: a file under dir, else a generator's of size n,
 * else (gen NULL) the JSON text. */
static int load(const char *dir, const char *file, const char *gen, long n, const char *text, ks_scene **sc,
                ks_model **m) {
  ks_error err = {0};
  int rc;
  if (file) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    rc = ks_scene_load_file(path, sc, &err);
  } else if (gen) {
    char *g = gen_text(gen, n);
    rc = g ? ks_scene_load_string(g, gen, sc, &err) : KS_ERR_MEMORY;
    free(g);
  } else {
    rc = ks_scene_load_string(text, "<mixed>", sc, &err);
  }
  if (!rc) rc = ks_model_compile(*sc, m, &err);
  if (rc) {
    fprintf(stderr, "load %s: %s\n", file ? file : gen ? gen : "<mixed>", err.text);
    tu_failures++;
  }
  return rc;
}

/* Every joint type of planar mode with a force on it: a revolute arm, a plate
 * welded to it, a sleeve on a prismatic joint along it pushed by a joint
 * force, a particle on a distance link from the plate, a spring to the ground. */
static const char *MIXED =
    "{\"name\": \"mixed planar\", \"gravity\": [0, -9.81, 0],"
    " \"bodies\": [{\"name\": \"arm\", \"mass\": 1.0, \"inertia\": [0.0001, 0.0833, 0.0833]},"
    "  {\"name\": \"plate\", \"mass\": 0.5, \"inertia\": [0.01, 0.02, 0.03]},"
    "  {\"name\": \"sleeve\", \"mass\": 0.3, \"inertia\": [0.001, 0.002, 0.002]},"
    "  {\"name\": \"bob\", \"mass\": 0.2, \"inertia\": [0, 0, 0]}],"
    " \"joints\": ["
    "  {\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"arm\","
    "   \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"q0\": 0.8, \"u0\": 1.5},"
    "  {\"name\": \"weld\", \"type\": \"fixed\", \"parent\": \"arm\", \"child\": \"plate\","
    "   \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [-0.1, 0.05, 0]}},"
    "  {\"name\": \"slide\", \"type\": \"prismatic\", \"parent\": \"arm\", \"child\": \"sleeve\","
    "   \"parent_frame\": {\"position\": [0, 0, 0], \"rotation\": [0.7071067811865476, 0, 0.7071067811865476, 0]},"
    "   \"child_frame\": {\"position\": [0, 0, 0], \"rotation\": [0.7071067811865476, 0, 0.7071067811865476, 0]},"
    "   \"q0\": 0.1, \"u0\": 0.2},"
    "  {\"name\": \"link\", \"type\": \"distance\", \"parent\": \"plate\", \"child\": \"bob\","
    "   \"parent_frame\": {\"position\": [0.2, 0.1, 0]}, \"child_frame\": {\"position\": [0, 0, 0]}, \"length\": 0.6}],"
    " \"forces\": [{\"type\": \"joint_torque\", \"joint\": \"slide\", \"value\": 2.0},"
    "  {\"type\": \"spring\", \"body1\": \"bob\", \"point1\": [0, 0, 0], \"body2\": \"ground\", \"point2\": [1, -1, 0],"
    "   \"stiffness\": 50, \"damping\": 0.5, \"rest_length\": 0.5}],"
    " \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}";

/* A simulation of m (reactions on) and its row at t = 0; NULL after a failure. */
static ks_sim *open_sim(const ks_model *m, int no_planar, double *row) {
  ks_sim_options o = tu_options(1e-8, 1e-10);
  o.no_planar = no_planar;
  ks_error err = {0};
  ks_sim *s = NULL;
  if (ks_sim_create(m, &o, &s, &err) || ks_sim_output_row(s, row, &err)) {
    fprintf(stderr, "open_sim: %s\n", err.text);
    tu_failures++;
    ks_sim_free(&s);
  }
  return s;
}

/* Make the state of a planar run at time t, projected onto the constraints,
 * the model's initial state. Returns 0 or -1. */
static int start_on_constraints(ks_model *m, double t) {
  ks_sim_options o = tu_options(1e-8, 1e-10);
  o.reactions = 0;
  ks_error err = {0};
  ks_sim *s = NULL;
  int rc = ks_sim_create(m, &o, &s, &err) || ks_sim_advance(s, t, &err);
  if (!rc) {
    memcpy(m->q0, ks_sim_q(s), sizeof(double) * (size_t)m->nq);
    memcpy(m->v0, ks_sim_v(s), sizeof(double) * (size_t)m->nv);
    rc = ks_project_state(&s->eng, m->q0, m->v0);
  }
  if (rc) {
    fprintf(stderr, "start_on_constraints: %s (%d)\n", err.text, rc);
    tu_failures++;
  }
  ks_sim_free(&s);
  return rc ? -1 : 0;
}

/* Model m run in planar mode and on the 3-D path, each with its output row. */
typedef struct {
  ks_sim *planar, *full;
  double *a, *b; /* their rows */
} pair;

/* Open both runs of m (open_sim); the row's column count, or 0 on failure. */
static int open_pair(ks_model *m, pair *pr) {
  ks_sim *tmp = NULL;
  ks_error err = {0};
  ks_sim_options o = tu_options(1e-8, 1e-10);
  int nc = ks_sim_create(m, &o, &tmp, &err) ? 0 : ks_sim_ncolumns(tmp);
  ks_sim_free(&tmp);
  pr->a = calloc((size_t)nc + 1, sizeof(double));
  pr->b = calloc((size_t)nc + 1, sizeof(double));
  pr->planar = nc && pr->a && pr->b ? open_sim(m, 0, pr->a) : NULL;
  pr->full = pr->planar ? open_sim(m, 1, pr->b) : NULL;
  return pr->planar && pr->full ? nc : 0;
}

/* Free both runs and rows. */
static void close_pair(pair *pr) {
  ks_sim_free(&pr->planar);
  ks_sim_free(&pr->full);
  free(pr->a);
  free(pr->b);
}

/* Largest difference of rows a and b over the columns (relative to 1 + the
 * column's magnitude); *worst the column. */
static double row_diff(const double *a, const double *b, int nc, int *worst) {
  double w = 0;
  *worst = 0;
  for (int c = 1; c < nc; c++) {
    double d = fabs(a[c] - b[c]) / (1 + fmax(fabs(a[c]), fabs(b[c])));
    if (d > w) { w = d; *worst = c; }
  }
  return w;
}

/* Every planar scene and generator: the planar-mode row (accelerations and
 * loads from the planar system) against the 3-D path's at the same state on
 * the constraints; the flat ones never build the 3-D system. */
static void test_rows(const char *dir) {
  static const struct { const char *file, *gen; long n; } sc[] = {
      {"double_pendulum.json", NULL, 0}, {"four_bar.json", NULL, 0},   {"rhombic_linkage.json", NULL, 0},
      {"slider_crank.json", NULL, 0},    {"iftomm_andrews.json", NULL, 0}, {NULL, "chain", 5},
      {NULL, "fourbars", 4},             {NULL, "ladder", 3},              {NULL, NULL, 0}};
  for (size_t i = 0; i < sizeof sc / sizeof sc[0]; i++) {
    const char *nm = sc[i].file ? sc[i].file : sc[i].gen ? sc[i].gen : "mixed";
    ks_scene *scene = NULL;
    ks_model *m = NULL;
    if (load(dir, sc[i].file, sc[i].gen, sc[i].n, MIXED, &scene, &m)) continue;
    /* Andrews' squeezer moves fast (0.03 s a turn) */
    if (!start_on_constraints(m, strstr(nm, "andrews") ? 0.01 : 0.3)) {
      pair pr;
      int nc = open_pair(m, &pr);
      ks_sim *pa = pr.planar, *pb = pr.full;
      double *a = pr.a, *b = pr.b;
      if (nc) {
        int wc;
        double d = row_diff(a, b, nc, &wc);
        int flat = ks_planar_engine_loads_in_plane(tu_planar_engine(pa));
        printf("%-22s planar row vs 3-D on the constraints: worst %s, %.3g relative; flat %d, 3-D system %s\n",
               nm, ks_sim_column_name(pa, wc), d, flat, pa->eng.kkt.sym ? "built" : "never built");
        CHECK(tu_planar_engine(pa) && !tu_planar_engine(pb), "%s: planar %d / %d", nm, tu_planar_engine(pa) != NULL, tu_planar_engine(pb) != NULL);
        double tol = strstr(nm, "andrews") ? 10 * TOL : TOL;
        CHECK(d <= tol, "%s: column %s differs by %.3g relative", nm, ks_sim_column_name(pa, wc), d);
        CHECK(flat && !pa->eng.kkt.sym, "%s: flat %d, 3-D system built %d", nm, flat, pa->eng.kkt.sym != NULL);
      }
      close_pair(&pr);
    }
    ks_model_free(&m);
    ks_scene_free(&scene);
  }
}

/* A planar scene that is not flat (the second rod hangs 0.1 m below its pin
 * along the normal: the pins carry moments about in-plane axes): the loads
 * come from the 3-D system, as before, and agree with the 3-D path. */
static void test_fallback(const char *dir) {
  static const char *text =
      "{\"name\": \"offset double pendulum\", \"gravity\": [0, -9.81, 0],"
      " \"bodies\": [{\"name\": \"rod1\", \"mass\": 1.0, \"inertia\": [0.0001, 0.0833, 0.0833]},"
      "  {\"name\": \"rod2\", \"mass\": 1.0, \"inertia\": [0.0001, 0.0833, 0.0833]}],"
      " \"joints\": [{\"name\": \"pin1\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod1\","
      "   \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"q0\": 1.0, \"u0\": 2.0},"
      "  {\"name\": \"pin2\", \"type\": \"revolute\", \"parent\": \"rod1\", \"child\": \"rod2\","
      "   \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0.1]}, \"q0\": 0.5, \"u0\": -1.0}],"
      " \"forces\": [], \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}";
  ks_error err = {0};
  ks_scene *scene = NULL;
  ks_model *m = NULL;
  if (ks_scene_load_string(text, "<offset pendulum>", &scene, &err) || ks_model_compile(scene, &m, &err)) {
    fprintf(stderr, "fallback: %s\n", err.text);
    tu_failures++;
    ks_scene_free(&scene);
    return;
  }
  pair pr;
  int nc = open_pair(m, &pr);
  ks_sim *pa = pr.planar;
  double *a = pr.a, *b = pr.b;
  if (nc) {
    int wc;
    double d = row_diff(a, b, nc, &wc), mx = fabs(a[ks_sim_ncolumns(pa) - 6 + 3]);
    printf("offset pendulum: flat %d, 3-D system %s, pin2.Mx %.3g, worst %s %.3g relative\n",
           ks_planar_engine_loads_in_plane(tu_planar_engine(pa)), pa->eng.kkt.sym ? "built" : "never built", mx,
           ks_sim_column_name(pa, wc), d);
    CHECK(tu_planar_engine(pa) && !ks_planar_engine_loads_in_plane(tu_planar_engine(pa)), "not in planar mode, or taken as flat");
    CHECK(pa->eng.kkt.sym != NULL, "the 3-D system was not used");
    CHECK(mx > 1e-3, "pin2.Mx %.3g: the offset gives no out-of-plane moment", mx);
    CHECK(d <= TOL, "column %s differs by %.3g relative", ks_sim_column_name(pa, wc), d);
  }
  close_pair(&pr);
  ks_model_free(&m);
  ks_scene_free(&scene);
  (void)dir;
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_planar_memory rows|fallback SCENE_DIR\n");
    return 2;
  }
  const char *c = argv[1], *dir = argv[2];
  if (!strcmp(c, "rows")) test_rows(dir);
  else if (!strcmp(c, "fallback")) test_fallback(dir);
  else { fprintf(stderr, "unknown case %s\n", c); return 2; }
  return tu_result(c);
}
