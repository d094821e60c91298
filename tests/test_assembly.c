/* The consistent initial state (lib/src/model/assembly.c), as ks_model_compile
 * leaves it, on every app scene and the generators. Checked:
 *   closure: q0, v0 satisfy every joint row, dependent ones included
 *     (ks_maximal_violation), quaternions unit;
 *   tree: without loop closures the joints read back their scene q0 / u0
 *     (ks_joint_state) to round-off, and no adjustment is reported;
 *   adjust: four_bar.json with its crank's q0 moved by 0.05 rad is assembled
 *     onto the closure, reports an adjustment of that order at a joint of
 *     the loop, and the given (consistent) four_bar.json reports none above
 *     round-off;
 *   ranks: the mobilities and redundancies of the known mechanisms (planar
 *     four-bar, slider-crank, rhombic linkage in 3-D: 3 redundant rows, 1
 *     dof; Bricard's 6R: 1 redundant, 1 dof, not Grübler's 0; Andrews'
 *     squeezer 1 dof; double pendulum 2 dof), and ks_rank_decide at q0
 *     repeating the compile's decision.
 *
 *   test_assembly closure|tree|adjust|ranks SCENE_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/assembly.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "testutil.h"

static const char *const app_scenes[] = {"double_pendulum.json", "four_bar.json", "iftomm_andrews.json",
                                         "iftomm_bricard.json", "iftomm_flyball_governor.json",
                                         "iftomm_simple_pendulum.json", "rhombic_linkage.json", "slider_crank.json"};
static const struct { const char *kind; long a, b; } gens[] = {
    {"chain", 6, 0}, {"tree", 3, 2}, {"ladder", 3, 0}, {"fourbars", 3, 0}, {"rope", 4, 0}};
#define NAPP ((int)(sizeof app_scenes / sizeof app_scenes[0]))
#define NGEN ((int)(sizeof gens / sizeof gens[0]))

/* Open app scene i (< NAPP) or generator i − NAPP; name for messages. */
static int open_any(int i, const char *dir, ks_scene **sc, ks_model **m, char *name, size_t nn) {
  if (i < NAPP) {
    snprintf(name, nn, "%s", app_scenes[i]);
    char *path = tu_strf("%s/%s", dir, app_scenes[i]);
    int rc = tu_model_open(path, 1, sc, m);
    free(path);
    return rc;
  }
  const int g = i - NAPP;
  snprintf(name, nn, "gen %s %ld", gens[g].kind, gens[g].a);
  char *text = tu_gen_text(gens[g].kind, gens[g].a, gens[g].b);
  if (!text) {
    CHECK(0, "%s: generator text", name);
    return -1;
  }
  int rc = tu_model_open(text, 0, sc, m);
  free(text);
  return rc;
}

/* The closure rows at q0, v0. Assembly's Gauss-Newton stops at 1e-13 L on the
 * active rows; the dependent ones follow through the loop's geometry (a few
 * times that) and the velocity rows are solved once at round-off (~n eps |v|):
 * 1e-12 L and 1e-12 L (1 + |v0|). */
static void test_closure(const char *dir) {
  for (int i = 0; i <= NAPP + NGEN; i++) {
    ks_scene *sc;
    ks_model *m;
    char name[64];
    if (i == NAPP + NGEN) { /* four_bar.json with the crank turning at 2 rad/s: v0 projected onto the loop */
      snprintf(name, sizeof name, "four_bar.json, crank u0 2");
      char *path = tu_strf("%s/four_bar.json", dir), *text = tu_slurp(path), *t2 = NULL;
      const char *from = "\"q0\": 1.0471975511965976, \"u0\": 0";
      char *at = text ? strstr(text, from) : NULL;
      CHECK(at != NULL, "four_bar.json: crank q0, u0 not found");
      if (at) t2 = tu_strf("%.*s\"q0\": 1.0471975511965976, \"u0\": 2%s", (int)(at - text), text, at + strlen(from));
      int rc = t2 ? tu_model_open(t2, 0, &sc, &m) : -1;
      free(path); free(text); free(t2);
      if (rc) continue;
    } else if (open_any(i, dir, &sc, &m, name, sizeof name)) {
      continue;
    }
    ks_maximal e;
    ks_maximal_init(&e, m);
    double pos, vel, vmax = 0, L = m->length_scale;
    for (int k = 0; k < m->nv; k++) vmax = fmax(vmax, fabs(m->v0[k]));
    ks_maximal_violation(&e, m->q0, m->v0, &pos, &vel);
    printf("%-30s nrow %3d active %3d: |φ(q0)| %.2e, |J v0| %.2e (L %g, |v0| %g)\n", name, m->nrow, m->nrow_active, pos,
           vel, L, vmax);
    CHECK(pos <= 1e-12 * L, "%s: |φ(q0)| %.3g", name, pos);
    CHECK(vel <= 1e-12 * L * (1 + vmax), "%s: |J v0| %.3g", name, vel);
    for (int b = 0; b < m->nbody; b++)
      if (!m->body_particle[b]) {
        const double *u = m->q0 + m->body_qadr[b] + 3;
        double nq = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
        CHECK(fabs(nq - 1) < 4e-16, "%s body %d: |quaternion| - 1 = %.3g", name, b, nq - 1);
      }
    ks_maximal_free(&e);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
}

/* Tree scenes: the scene's q0 / u0 come back. Forward kinematics then
 * ks_joint_state is a round trip through products of O(1) rotations: ~10
 * ulps of the O(1) coordinates; 1e-13 (1 + |q|). A wrong placement is O(1). */
static void test_tree(const char *dir) {
  int checked = 0;
  for (int i = 0; i < NAPP + NGEN; i++) {
    ks_scene *sc;
    ks_model *m;
    char name[64];
    if (open_any(i, dir, &sc, &m, name, sizeof name)) continue;
    int closures = 0;
    for (int j = 0; j < m->njoint; j++) closures += !m->joint_in_tree[j];
    if (!closures) {
      checked++;
      CHECK(m->max_adjustment == 0 && m->adjust_joint == -1, "%s: adjustment %g at joint %d reported on a tree", name,
            m->max_adjustment, m->adjust_joint);
      double worst = 0;
      for (int j = 0; j < m->njoint; j++) {
        const ks_scene_joint *sj = &sc->joints[j];
        double qj[7], uj[6];
        ks_joint_state(m, j, m->q0, m->v0, sj->q0, qj, uj);
        for (int k = 0; k < sj->nq; k++) {
          worst = fmax(worst, fabs(qj[k] - sj->q0[k]));
          CHECK(fabs(qj[k] - sj->q0[k]) < 1e-13 * (1 + fabs(sj->q0[k])), "%s joint %d: q[%d] %.17g, scene %.17g", name,
                j, k, qj[k], sj->q0[k]);
        }
        for (int k = 0; k < sj->nu; k++) {
          worst = fmax(worst, fabs(uj[k] - sj->u0[k]));
          CHECK(fabs(uj[k] - sj->u0[k]) < 1e-13 * (1 + fabs(sj->u0[k])), "%s joint %d: u[%d] %.17g, scene %.17g", name,
                j, k, uj[k], sj->u0[k]);
        }
      }
      printf("%-30s tree: joint coordinates and rates read back to %.2e\n", name, worst);
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  CHECK(checked >= 4, "only %d tree scenes checked", checked);
}

/* A moved crank: assembled, adjustment reported; the consistent file: none. */
static void test_adjust(const char *dir) {
  char *path = tu_strf("%s/four_bar.json", dir), *text = tu_slurp(path);
  ks_scene *sc;
  ks_model *m;
  CHECK(text != NULL, "cannot read %s", path);
  /* the given q0 closes the loop to ~1e-16 (17 digits): assembly's change is round-off over the
   * shortest lever (0.4 m), far below 1e-12 */
  if (text && !tu_model_open(text, 0, &sc, &m)) {
    printf("four_bar.json: max adjustment %.3g at joint %d\n", m->max_adjustment, m->adjust_joint);
    CHECK(m->max_adjustment < 1e-12, "four_bar.json: adjustment %.3g of a consistent q0", m->max_adjustment);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  const char *from = "\"q0\": 1.0471975511965976";
  char *at = text ? strstr(text, from) : NULL;
  CHECK(at != NULL, "four_bar.json: crank q0 not found");
  if (at) {
    char *moved = tu_strf("%.*s\"q0\": %.17g%s", (int)(at - text), text, 1.0471975511965976 + 0.05, at + strlen(from));
    if (!tu_model_open(moved, 0, &sc, &m)) {
      ks_maximal e;
      ks_maximal_init(&e, m);
      double pos, vel;
      ks_maximal_violation(&e, m->q0, m->v0, &pos, &vel);
      printf("four_bar.json, crank + 0.05: |φ(q0)| %.2e, max adjustment %.3g at joint %d\n", pos, m->max_adjustment,
             m->adjust_joint);
      CHECK(pos <= 1e-12 * m->length_scale, "moved crank: |φ(q0)| %.3g", pos);
      /* the loop's relative angles sum to a constant: the scene's angles miss it by 0.05, so the four
       * joints' changes cancel 0.05 and the largest is >= 0.05 / 4; the lever ratios of the 0.4..1 m
       * links keep each within a few times the misfit (< 0.25). Not reported: 0. */
      CHECK(m->max_adjustment >= 0.0125 && m->max_adjustment < 0.25, "moved crank: adjustment %.3g", m->max_adjustment);
      CHECK(m->adjust_joint >= 0 && m->adjust_joint < m->njoint, "moved crank: adjust_joint %d", m->adjust_joint);
      ks_maximal_free(&e);
      ks_model_free(&m);
      ks_scene_free(&sc);
    }
    free(moved);
  }
  free(text);
  free(path);
}

/* Mobility and redundancy of known mechanisms; ks_rank_decide at q0 again. */
static void test_ranks(const char *dir) {
  static const struct { const char *file; int dof, redundant; } known[] = {
      {"four_bar.json", 1, 3},     {"slider_crank.json", 1, 3},   {"rhombic_linkage.json", 1, 3},
      {"iftomm_bricard.json", 1, 1}, {"iftomm_andrews.json", 1, -1}, {"double_pendulum.json", 2, 0},
      {"iftomm_simple_pendulum.json", 1, 0}};
  for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) {
    char *path = tu_strf("%s/%s", dir, known[i].file);
    ks_scene *sc;
    ks_model *m;
    if (!tu_model_open(path, 1, &sc, &m)) {
      int red = m->nrow - m->nrow_active;
      printf("%-30s dof %d (want %d), redundant %d (want %d)\n", known[i].file, m->ndof, known[i].dof, red,
             known[i].redundant);
      CHECK(m->ndof == known[i].dof, "%s: dof %d, want %d", known[i].file, m->ndof, known[i].dof);
      if (known[i].redundant >= 0)
        CHECK(red == known[i].redundant, "%s: redundant %d, want %d", known[i].file, red, known[i].redundant);
      int *before = malloc(sizeof(int) * (size_t)(m->nrow + 1)), nb = m->nrow_active;
      memcpy(before, m->row_active, sizeof(int) * (size_t)m->nrow);
      ks_error err = {0};
      CHECK(ks_rank_decide(m, m->q0, &err) == 0, "%s: ks_rank_decide: %s", known[i].file, err.text);
      CHECK(m->nrow_active == nb && !memcmp(before, m->row_active, sizeof(int) * (size_t)m->nrow),
            "%s: ks_rank_decide at q0 differs from the compile's decision", known[i].file);
      free(before);
      ks_model_free(&m);
      ks_scene_free(&sc);
    }
    free(path);
  }
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_assembly closure|tree|adjust|ranks SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "closure")) test_closure(argv[2]);
  else if (!strcmp(argv[1], "tree")) test_tree(argv[2]);
  else if (!strcmp(argv[1], "adjust")) test_adjust(argv[2]);
  else if (!strcmp(argv[1], "ranks")) test_ranks(argv[2]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("assembly");
}
