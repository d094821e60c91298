/* Joint loads of flat planar scenes from the in-plane multipliers
 * (lib/src/engine/planar/planar_loads.c). Checked:
 *   balance: at consistent states (q0, random speeds projected onto the
 *     rows), the loads from the planar λ (planar_kkt.c's multipliers with the
 *     engine's sign, λ = −y) satisfy every body's Newton–Euler equations with
 *     the 3-D path's accelerations (ks_maximal_accelerations) and applied
 *     forces (ks_maximal_forces): m a − f = Σ_child F_j − Σ_parent F_j and
 *     I α + ω × I ω − M = Σ ±(M_j + (p_Cj − x_b) × F_j), all six components
 *     (the out-of-plane ones zero);
 *   flat: ks_planar_loads_in_plane is 1 on all_rows.json and the planar app
 *     scenes and 0 on all_rows.json with the hinge's frames lifted off the
 *     plane of the mass centres (the scene stays planar, its rows mix in-
 *     and out-of-plane terms).
 *
 *   test_planar_loads balance|flat TEST_SCENE_DIR APP_SCENE_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/planar/planar_kkt.h"
#include "engine/planar/planar_loads.h"
#include "engine/planar/planar_rows.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "model/planar.h"
#include "testrand.h"
#include "testutil.h"

static const char *const app_scenes[] = {"four_bar.json", "slider_crank.json", "rhombic_linkage.json",
                                         "iftomm_andrews.json", "double_pendulum.json"};
#define NSCENE (1 + (int)(sizeof app_scenes / sizeof app_scenes[0]))

/* Open scene i (0: tests/scenes/planar/all_rows.json, every row kind). */
static int scene_open(tu_planar *s, int i, const char *tdir, const char *adir) {
  char *path = i == 0 ? tu_strf("%s/planar/all_rows.json", tdir) : tu_strf("%s/%s", adir, app_scenes[i - 1]);
  int rc = tu_planar_open(s, path);
  free(path);
  return rc;
}

/* Newton–Euler balance. The loads and the 3-D terms are O(1..600) (Andrews'
 * spring); two independent well-conditioned solves (planar and 3-D KKT)
 * agree to ~κ eps: 1e-11 (1 + the body's largest term) is ~1e-13 relative
 * to the largest term, above that and far below a wrong sign or a missing
 * lever arm (O(0.1) of a load). */
static void test_balance(const char *tdir, const char *adir) {
  tu_rnd_seed(515);
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    if (scene_open(&s, i, tdir, adir)) {
      tu_planar_close(&s);
      continue;
    }
    const ks_model *m = s.m;
    const ks_pmodel *p = &s.p;
    const int np = p->np, na = p->nrow;
    CHECK(ks_planar_loads_in_plane(p) == 1, "%s: not flat", s.name);
    int *act = malloc(sizeof(int) * (size_t)(na + 1));
    for (int a = 0; a < na; a++) act[a] = a;
    size_t nb = (size_t)m->nbody + 1;
    double *q = malloc(sizeof(double) * (size_t)np), *v = malloc(sizeof(double) * (size_t)np);
    double *lam = malloc(sizeof(double) * (size_t)(na + 1)), *load = malloc(sizeof(double) * 6 * (size_t)m->njoint);
    double *qm = malloc(sizeof(double) * (size_t)m->nq), *vm = malloc(sizeof(double) * (size_t)m->nv);
    double *vd = malloc(sizeof(double) * (size_t)m->nv), *lam3 = malloc(sizeof(double) * (size_t)(m->nrow_active + 1));
    double *xpos = malloc(sizeof(double) * 3 * nb), *xmat = malloc(sizeof(double) * 9 * nb);
    double *bal = malloc(sizeof(double) * 6 * nb), *big = malloc(sizeof(double) * nb);
    ks_planar_kkt k;
    ks_maximal e;
    ks_maximal_init(&e, m);
    if (ks_planar_kkt_init(&k, p, act, na)) {
      CHECK(0, "%s: kkt init", s.name);
      tu_planar_close(&s);
      continue;
    }
    double worst = 0;
    for (int trial = 0; trial < 3; trial++) {
      double *v0 = malloc(sizeof(double) * (size_t)np);
      ks_pmodel_from_maximal(p, m->q0, m->v0, q, v0);
      free(v0);
      for (int c = 0; c < np; c++) { /* speeds projected onto J v = 0 (none at trial 0: at rest) */
        v[c] = trial ? 2 * tu_rnd() : 0;
        k.rhs[c] = p->mdiag[c] * v[c];
      }
      for (int a = 0; a < na; a++) k.rhs[np + a] = 0;
      ks_planar_kkt_solve(&k, p, act, na, q, NULL);
      memcpy(v, k.rhs, sizeof(double) * (size_t)np);
      ks_pmodel_forces(p, q, v, k.rhs); /* [f; −γ] */
      for (int a = 0; a < na; a++) {
        double phi, g[6], H[36], gam = 0;
        const ks_prow *r = p->rows + a;
        ks_prow_eval(r, q, &phi, g, H);
        for (int z = 0; z < 6; z++)
          for (int zz = 0; zz < 6; zz++)
            if (r->loc[z] >= 0 && r->loc[zz] >= 0) gam += v[r->loc[z]] * H[6 * z + zz] * v[r->loc[zz]];
        k.rhs[np + a] = -gam;
      }
      CHECK(!ks_planar_kkt_solve(&k, p, act, na, q, NULL), "%s: acceleration solve", s.name);
      for (int a = 0; a < na; a++) lam[a] = -k.rhs[np + a]; /* the engine's λ: M a = f + Jᵀ λ */
      ks_pmodel_to_maximal(p, q, v, qm, vm);
      ks_body_poses(m, qm, xpos, xmat);
      ks_planar_joint_loads(p, act, na, q, lam, xpos, xmat, load);
      /* the 3-D side: accelerations and applied forces (after them: kinematics at qm, vm) */
      CHECK(!ks_maximal_accelerations(&e, 0.0, qm, vm, vd, lam3), "%s: 3-D accelerations", s.name);
      ks_maximal_kinematics(&e, qm, vm);
      ks_maximal_forces(&e, 0.0, qm, vm);
      for (int b = 0; b < m->nbody; b++) { /* left side: m a − f, I α + ω × I ω − M (world) */
        double *B = bal + 6 * b;
        const int o = m->body_vadr[b];
        big[b] = 0;
        for (int c = 0; c < 3; c++) {
          B[c] = m->body_mass[b] * vd[o + c] - e.force[o + c];
          big[b] = fmax(big[b], fmax(fabs(m->body_mass[b] * vd[o + c]), fabs(e.force[o + c])));
          B[3 + c] = 0;
        }
        if (m->body_particle[b]) continue;
        const double *I = m->body_inertia + 9 * b, *w = vm + o + 3;
        double Ia[3], Iw[3], wIw[3], Mb[3];
        ks_mat3_mulvec(Ia, I, vd + o + 3);
        ks_mat3_mulvec(Iw, I, w);
        ks_vec3_cross(wIw, w, Iw);
        for (int c = 0; c < 3; c++) {
          Mb[c] = Ia[c] + wIw[c] - e.force[o + 3 + c];
          big[b] = fmax(big[b], fmax(fabs(Ia[c]), fabs(e.force[o + 3 + c])));
        }
        ks_mat3_mulvec(B + 3, xmat + 9 * b, Mb);
      }
      for (int j = 0; j < m->njoint; j++) { /* right side, moved to the left */
        const double *F = load + 6 * j, *M = load + 6 * j + 3;
        double pC[3], FC[9];
        ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
        for (int side = 0; side < 2; side++) {
          int b = side ? m->joint_child[j] : m->joint_parent[j];
          if (b < 0) continue;
          double sg = side ? 1.0 : -1.0, arm[3], t[3];
          ks_vec3_sub(arm, pC, xpos + 3 * b);
          ks_vec3_cross(t, arm, F);
          for (int c = 0; c < 3; c++) {
            bal[6 * b + c] -= sg * F[c];
            if (!m->body_particle[b]) bal[6 * b + 3 + c] -= sg * (M[c] + t[c]);
            big[b] = fmax(big[b], fmax(fabs(F[c]), fabs(M[c])));
          }
        }
      }
      for (int b = 0; b < m->nbody; b++)
        for (int c = 0; c < 6; c++) {
          worst = fmax(worst, fabs(bal[6 * b + c]) / (1 + big[b]));
          CHECK(fabs(bal[6 * b + c]) < 1e-11 * (1 + big[b]), "%s trial %d body %d: Newton–Euler %s %c residual %.3g (terms up to %.3g)",
                s.name, trial, b, c < 3 ? "force" : "moment", "xyz"[c % 3], bal[6 * b + c], big[b]);
        }
    }
    printf("%-24s %d joints: Newton–Euler residual %.2e relative\n", s.name, m->njoint, worst);
    ks_planar_kkt_free(&k);
    ks_maximal_free(&e);
    free(act); free(q); free(v); free(lam); free(load); free(qm); free(vm); free(vd); free(lam3);
    free(xpos); free(xmat); free(bal); free(big);
    tu_planar_close(&s);
  }
}

/* Flatness: 1 on the flat scenes, 0 with the hinge frames lifted along n. */
static void test_flat(const char *tdir, const char *adir) {
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    if (!scene_open(&s, i, tdir, adir)) CHECK(ks_planar_loads_in_plane(&s.p) == 1, "%s: not flat", s.name);
    tu_planar_close(&s);
  }
  char *path = tu_strf("%s/planar/all_rows.json", tdir), *text = tu_slurp(path);
  const char *from[2] = {"\"parent_frame\": {\"position\": [0.1, 0.2, 0]}", "\"child_frame\": {\"position\": [-0.5, 0.05, 0]}"};
  const char *to[2] = {"\"parent_frame\": {\"position\": [0.1, 0.2, 0.05]}", "\"child_frame\": {\"position\": [-0.5, 0.05, 0.05]}"};
  for (int c = 0; text && c < 2; c++) {
    char *at = strstr(text, from[c]);
    CHECK(at != NULL, "all_rows.json: hinge frame text '%s' not found", from[c]);
    if (!at) break;
    char *t2 = tu_strf("%.*s%s%s", (int)(at - text), text, to[c], at + strlen(from[c]));
    free(text);
    text = t2;
  }
  ks_scene *sc;
  ks_model *m;
  if (text && !tu_model_open(text, 0, &sc, &m)) {
    ks_plane pl;
    int planar = ks_planar_detect(m, &pl, NULL, 0);
    CHECK(planar, "lifted hinge: the scene should stay planar");
    ks_pmodel p;
    if (planar && !ks_pmodel_init(&p, m, &pl)) {
      CHECK(ks_planar_loads_in_plane(&p) == 0, "lifted hinge: flat, want not flat");
      ks_pmodel_free(&p);
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  free(text);
  free(path);
}

int main(int argc, char **argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: test_planar_loads balance|flat TEST_SCENE_DIR APP_SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "balance")) test_balance(argv[2], argv[3]);
  else if (!strcmp(argv[1], "flat")) test_flat(argv[2], argv[3]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("planar_loads");
}
