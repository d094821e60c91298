/* Loop blocks beside tree branches (issue 13, defect 1): the planar rank
 * monitor's row lists (planar_rank.c) when some joints are in no loop block,
 * and runs of such scenes on the planar, 3-D maximal and joint paths against
 * their independent parts run alone.
 *
 * The scenes join four-bars (apps/scenes/four_bar.json, each its own loop
 * block) and simple pendulums hung from the ground, in several orders: a
 * pendulum before the loop, after it, between two loops, on both sides. The
 * parts share nothing but the ground, so each part's motion must be the one
 * it has alone.
 *
 *   test_planar_rank layout|run */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include "testutil.h"
#include "model/planar.h"
#include "engine/planar/planar_rank.h"
#include "engine/planar/planar_rows.h"

/* The parts of a scene, in joint order: 'F' a four-bar, 'P' a pendulum. */
typedef struct {
  const char *name;
  const char *parts;
} shape;

static const shape shapes[] = {
    {"loop then pendulum", "FP"},           {"pendulum then loop", "PF"},
    {"loop between pendulums", "PFP"},      {"pendulum between loops", "FPF"},
    {"two loops after two pendulums", "PPFF"},
};

/* Append part c (index k, at x offset 3k) to the bodies and joints texts. */
static void put_part(FILE *bodies, FILE *joints, char c, int k, int *first) {
  double x = 3.0 * k;
  const char *sep = *first ? "" : ",\n";
  *first = 0;
  if (c == 'P') {
    fprintf(bodies, "%s{\"name\": \"bob%d\", \"mass\": 1, \"inertia\": [1e-4, 0.0833, 0.0833]}", sep, k);
    fprintf(joints,
            "%s{\"name\": \"hang%d\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"bob%d\","
            " \"parent_frame\": {\"position\": [%g, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]},"
            " \"q0\": 0.3, \"u0\": 0}",
            sep, k, k, x);
    return;
  }
  fprintf(bodies,
          "%s{\"name\": \"crank%d\", \"mass\": 0.4, \"inertia\": [6.4e-06, 0.005333333333333335, 0.005333333333333335]},\n"
          "{\"name\": \"coupler%d\", \"mass\": 1.0, \"inertia\": [0.0001, 0.08333333333333333, 0.08333333333333333]},\n"
          "{\"name\": \"rocker%d\", \"mass\": 0.8, \"inertia\": [5.12e-05, 0.04266666666666668, 0.04266666666666668]}",
          sep, k, k, k);
  fprintf(joints,
          "%s{\"name\": \"crank_pin%d\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"crank%d\","
          " \"parent_frame\": {\"position\": [%g, 0, 0]}, \"child_frame\": {\"position\": [-0.2, 0, 0]},"
          " \"q0\": 1.0471975511965976, \"u0\": 0},\n"
          "{\"name\": \"coupler_pin%d\", \"type\": \"revolute\", \"parent\": \"crank%d\", \"child\": \"coupler%d\","
          " \"parent_frame\": {\"position\": [0.2, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]},"
          " \"q0\": -0.58261799688322524, \"u0\": 0},\n"
          "{\"name\": \"rocker_pin%d\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rocker%d\","
          " \"parent_frame\": {\"position\": [%g, 0, 0]}, \"child_frame\": {\"position\": [-0.4, 0, 0]},"
          " \"q0\": 1.4530116432395255, \"u0\": 0},\n"
          "{\"name\": \"loop_pin%d\", \"type\": \"revolute\", \"parent\": \"coupler%d\", \"child\": \"rocker%d\","
          " \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [0.4, 0, 0]},"
          " \"q0\": 0.98843208892615309, \"u0\": 0}",
          sep, k, k, x, k, k, k, k, k, x + 1.0, k, k, k);
}

/* Scene text of the parts (only >= 0: that part alone); malloc'd. Each part
 * keeps its index k, hence its names and its place. */
static char *scene_text(const char *parts, int only) {
  char *b = NULL, *j = NULL, *s = NULL;
  size_t nb = 0, nj = 0, ns = 0;
  FILE *fb = open_memstream(&b, &nb), *fj = open_memstream(&j, &nj);
  int fb1 = 1, fj1 = 1;
  for (int k = 0; parts[k]; k++)
    if (only < 0 || only == k) {
      int first = fb1;
      put_part(fb, fj, parts[k], k, &first);
      fb1 = fj1 = first;
    }
  fclose(fb);
  fclose(fj);
  FILE *fs = open_memstream(&s, &ns);
  fprintf(fs, "{\"gravity\": [0, -9.81, 0],\n\"bodies\": [\n%s],\n\"joints\": [\n%s]}\n", b, j);
  fclose(fs);
  free(b);
  free(j);
  return s;
}

/* The planar rank lists of every shape: blocks in order, each block's rows
 * listed once with their own block, tree rows first, no row outside a block. */
static void test_layout(void) {
  for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
    char *text = scene_text(shapes[i].parts, -1);
    ks_scene *sc = NULL;
    ks_model *m = NULL;
    ks_error err = {0};
    if (ks_scene_load_string(text, shapes[i].name, &sc, &err) || ks_model_compile(sc, &m, &err)) {
      CHECK(0, "%s: %s", shapes[i].name, err.text);
      free(text);
      ks_scene_free(&sc);
      continue;
    }
    int nloop = 0;
    for (int k = 0; shapes[i].parts[k]; k++) nloop += shapes[i].parts[k] == 'F';
    CHECK(m->nblock == nloop, "%s: %d loop blocks, expected %d", shapes[i].name, m->nblock, nloop);
    ks_plane pl;
    CHECK(ks_planar_detect(m, &pl, NULL, 0) == 1, "%s: not planar", shapes[i].name);
    ks_pmodel p;
    ks_planar_rank pr;
    CHECK(ks_pmodel_init(&p, m, &pl) == 0, "%s: pmodel", shapes[i].name);
    /* every row listed (as the engine's first decision does), in reverse
     * order so that list indices differ from row indices */
    int *list = malloc(sizeof(int) * ((size_t)p.nrow + 1)), *seen = calloc((size_t)p.nrow + 1, sizeof(int));
    for (int r = 0; r < p.nrow; r++) list[r] = p.nrow - 1 - r;
    CHECK(ks_planar_rank_init(&pr, &p, list, p.nrow, 30) == 0, "%s: rank init", shapes[i].name);
    int in_blocks = 0;
    for (int r = 0; r < p.nrow; r++) in_blocks += m->joint_block[p.rows[r].joint] >= 0;
    CHECK(pr.adr[0] == 0 && pr.adr[m->nblock] == in_blocks, "%s: blocks hold rows [%d, %d), expected [0, %d)",
          shapes[i].name, pr.adr[0], pr.adr[m->nblock], in_blocks);
    for (int k = 0; k < m->nblock; k++) {
      CHECK(pr.adr[k] <= pr.adr[k + 1], "%s: block %d: adr decreasing", shapes[i].name, k);
      CHECK(pr.gram[k].n == pr.adr[k + 1] - pr.adr[k], "%s: block %d: Gram of %d rows for %d listed", shapes[i].name,
            k, pr.gram[k].n, pr.adr[k + 1] - pr.adr[k]);
      int closure_seen = 0;
      for (int a = pr.adr[k]; a < pr.adr[k + 1] && a >= 0 && pr.adr[k + 1] <= p.nrow; a++) {
        int li = pr.rows[a];
        if (li < 0 || li >= p.nrow) {
          CHECK(0, "%s: block %d lists %d, outside the %d rows", shapes[i].name, k, li, p.nrow);
          continue;
        }
        int j = p.rows[list[li]].joint;
        seen[li]++;
        CHECK(m->joint_block[j] == k, "%s: block %d lists a row of joint %d (block %d)", shapes[i].name, k, j,
              m->joint_block[j]);
        if (!m->joint_in_tree[j]) closure_seen = 1;
        CHECK(!(closure_seen && m->joint_in_tree[j]), "%s: block %d: a tree row after a closure row", shapes[i].name,
              k);
      }
    }
    for (int li = 0; li < p.nrow; li++) {
      int want = m->joint_block[p.rows[list[li]].joint] >= 0;
      CHECK(seen[li] == want, "%s: row %d listed %d times, expected %d", shapes[i].name, li, seen[li], want);
    }
    ks_planar_rank_free(&pr);
    ks_pmodel_free(&p);
    free(list);
    free(seen);
    ks_model_free(&m);
    ks_scene_free(&sc);
    free(text);
  }
}

/* The angle columns of part k of a scene ("<joint>.q" of its joints). */
static int part_columns(char c, int k, char names[4][32]) {
  if (c == 'P') {
    snprintf(names[0], 32, "hang%d.q", k);
    return 1;
  }
  snprintf(names[0], 32, "crank_pin%d.q", k);
  snprintf(names[1], 32, "coupler_pin%d.q", k);
  snprintf(names[2], 32, "rocker_pin%d.q", k);
  return 3;
}

/* Every shape on three paths (planar maximal, 3-D maximal, joint), 0.5 s at
 * rtol 1e-9, atol 1e-11: each part's joint angles against the same part run
 * alone on the same path, every 0.05 s. The runs differ only in their step
 * sequences (the error test sees all parts), so their difference is
 * integration error: measured up to 2.1e-8 rad (3-D); TOL = 1e-6 rad is 50x that,
 * and a loop row lost or a branch coupled in by a wrong block list moves the
 * four-bar or the pendulum by O(0.1) rad within 0.5 s. */
static void test_run(void) {
  const double TOL = 1e-6, T = 0.5;
  const char *path_name[3] = {"planar", "3-D maximal", "joint"};
  for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
    const char *parts = shapes[i].parts;
    for (int path = 0; path < 3; path++) {
      ks_sim_options o = tu_options(1e-9, 1e-11);
      o.t_stop = T;
      o.no_planar = path == 1;
      o.formulation = path == 2 ? KS_FORMULATION_JOINT : KS_FORMULATION_MAXIMAL;
      char *text = scene_text(parts, -1);
      tu_run all;
      int rc = tu_open(&all, text, 0, &o);
      free(text);
      if (rc) continue;
      ks_sim_stats st;
      ks_sim_get_stats(all.sim, &st);
      CHECK(st.planar == (path == 0), "%s, %s: planar=%d", shapes[i].name, path_name[path], st.planar);
      int nparts = (int)strlen(parts);
      tu_run alone[8];
      for (int k = 0; k < nparts; k++) {
        char *t = scene_text(parts, k);
        tu_open(&alone[k], t, 0, &o);
        free(t);
      }
      double worst = 0;
      char worst_col[32] = "";
      for (int step = 0; step <= 10; step++) {
        double t = T * step / 10;
        if (step > 0 && tu_advance(&all, t)) break;
        for (int k = 0; k < nparts; k++) {
          if (!alone[k].sim || (step > 0 && tu_advance(&alone[k], t))) continue;
          char names[4][32];
          int nc = part_columns(parts[k], k, names);
          for (int c = 0; c < nc; c++) {
            double d = fabs(tu_get(&all, names[c]) - tu_get(&alone[k], names[c]));
            if (d > worst) { worst = d; snprintf(worst_col, sizeof worst_col, "%.31s", names[c]); }
          }
        }
      }
      printf("%-30s %-12s worst |diff| %.3g rad (%s)\n", shapes[i].name, path_name[path], worst, worst_col);
      CHECK(worst < TOL, "%s, %s: %s differs from the part alone by %.3g rad", shapes[i].name, path_name[path],
            worst_col, worst);
      for (int k = 0; k < nparts; k++) tu_close(&alone[k]);
      tu_close(&all);
    }
  }
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: test_planar_rank layout|run\n");
    return 2;
  }
  if (!strcmp(argv[1], "layout")) test_layout();
  else if (!strcmp(argv[1], "run")) test_run();
  else {
    fprintf(stderr, "unknown case '%s'\n", argv[1]);
    return 2;
  }
  return tu_result(argv[0]);
}
