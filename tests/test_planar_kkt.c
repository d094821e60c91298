/* The planar acceleration-level / projection system (lib/src/engine/planar/
 * planar_kkt.c), [W Jᵀ; J 0] over the planar coordinates with every in-plane
 * row active, on tests/scenes/planar/all_rows.json and the planar app scenes.
 * Checked:
 *   solve: random right-hand sides solved to a backward error at round-off
 *     against the matrix written out densely from mdiag and ks_prow_eval, at
 *     q0 and at moved configurations (the same analysis, new values); each
 *     loop-block row switched off in turn gives y_a = b_a and round-off
 *     residuals of the reduced matrix;
 *   accel: the velocity projection ([W Jᵀ; J 0] [x; y] = [W v; 0]) lands on
 *     J x = 0 and, mapped to maximal speeds, on every 3-D row (dependent
 *     ones included: ks_maximal_violation); the accelerations of [f; −γ]
 *     (γ = vᵀ H v from the rows' Hessians) equal the 3-D maximal path's
 *     (ks_maximal_accelerations, model/kkt.c) at the same state.
 *
 *   test_planar_kkt solve|accel TEST_SCENE_DIR APP_SCENE_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/planar/planar_kkt.h"
#include "engine/planar/planar_rows.h"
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

/* Dense K (n x n, row-major, n = np + na) at q; rows with on[a] == 0 (on may be NULL): J = 0, 1 on the diagonal. */
static void dense_kkt(const ks_pmodel *p, const int *act, int na, const double *q, const int *on, double *K) {
  const int np = p->np, n = np + na;
  memset(K, 0, sizeof(double) * (size_t)n * (size_t)n);
  for (int i = 0; i < np; i++) K[i * n + i] = p->mdiag[i];
  for (int a = 0; a < na; a++) {
    if (on && !on[a]) {
      K[(np + a) * n + np + a] = 1;
      continue;
    }
    const ks_prow *r = p->rows + act[a];
    double phi, g[6];
    ks_prow_eval(r, q, &phi, g, NULL);
    for (int z = 0; z < 6; z++) {
      if (r->loc[z] < 0) continue;
      K[(np + a) * n + r->loc[z]] += g[z];
      K[r->loc[z] * n + np + a] += g[z];
    }
  }
}

/* KLU's LU with threshold partial pivoting is backward stable: ‖K z − b‖ ≲ c
 * n eps ‖K‖ ‖z‖, n <= 41 here (9e-15 for c = 1); 1e-13 leaves a factor ~10
 * for pivot growth. A wrong sign of one gradient gives O(1e-2) or more. */
#define BACKWARD_TOL 1e-13

/* Planar q0 of the scene (speeds discarded). */
static void planar_q0(const tu_planar *s, double *q) {
  double *v = malloc(sizeof(double) * (size_t)s->p.np);
  ks_pmodel_from_maximal(&s->p, s->m->q0, s->m->v0, q, v);
  free(v);
}

static void test_solve(const char *tdir, const char *adir) {
  tu_rnd_seed(606);
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    if (scene_open(&s, i, tdir, adir)) {
      tu_planar_close(&s);
      continue;
    }
    const ks_pmodel *p = &s.p;
    const int np = p->np, na = p->nrow, n = np + na;
    int *act = malloc(sizeof(int) * (size_t)(na + 1)), *on = malloc(sizeof(int) * (size_t)(na + 1));
    for (int a = 0; a < na; a++) act[a] = a;
    double *q = malloc(sizeof(double) * (size_t)np), *K = malloc(sizeof(double) * (size_t)(n * n));
    double *b = malloc(sizeof(double) * (size_t)n);
    ks_planar_kkt k;
    int rc = ks_planar_kkt_init(&k, p, act, na);
    CHECK(rc == 0 && k.n == n, "%s: init %d, n %d (want %d)", s.name, rc, k.n, n);
    double worst = 0;
    int offs = 0;
    for (int trial = 0; trial < 3 && !rc; trial++) {
      planar_q0(&s, q);
      if (trial) /* moved: the rows need not hold, the matrix stays regular near q0 */
        for (int c = 0; c < np; c++) q[c] += 0.1 * tu_rnd();
      for (int off = -1; off < na; off++) {
        if (off >= 0 && (trial || s.m->joint_block[p->rows[off].joint] < 0)) continue; /* only loop rows can be off */
        for (int a = 0; a < na; a++) on[a] = a != off;
        for (int c = 0; c < n; c++) b[c] = k.rhs[c] = tu_rnd();
        int sr = ks_planar_kkt_solve(&k, p, act, na, q, off < 0 ? NULL : on);
        if (off >= 0 && sr) continue; /* the reduced system may be singular (a tree needing the row): reported, fine */
        CHECK(sr == 0, "%s trial %d: solve %d", s.name, trial, sr);
        dense_kkt(p, act, na, q, off < 0 ? NULL : on, K);
        double be = tu_backward_error(K, k.rhs, b, n);
        worst = fmax(worst, be);
        CHECK(be < BACKWARD_TOL, "%s trial %d row %d off: backward error %.3g", s.name, trial, off, be);
        if (off >= 0) {
          offs++;
          CHECK(k.rhs[np + off] == b[np + off], "%s: row %d off: y %.17g, want b %.17g", s.name, off, k.rhs[np + off],
                b[np + off]);
        }
      }
    }
    printf("%-24s n %3d: backward error %.2e (%d loop rows off in turn)\n", s.name, n, worst, offs);
    ks_planar_kkt_free(&k);
    free(act); free(on); free(q); free(K); free(b);
    tu_planar_close(&s);
  }
}

/* Projection and accelerations against the 3-D path. The 3-D and planar
 * systems are different sparse solves of the same equations on O(1..100)
 * numbers: their answers agree to ~κ eps ‖a‖ (κ of the KKT matrices
 * <= ~1e3 here: 2e-13); 1e-12 (1 + ‖a‖) leaves room for that and is far
 * below a missing γ term (O(|v|² |s|) ~ 0.1). The projected speeds satisfy
 * J v = 0 to the solve's round-off, ~n eps |v|: 1e-13 (1 + |v|). */
static void test_accel(const char *tdir, const char *adir) {
  tu_rnd_seed(1234);
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    if (scene_open(&s, i, tdir, adir)) {
      tu_planar_close(&s);
      continue;
    }
    const ks_model *m = s.m;
    const ks_pmodel *p = &s.p;
    const int np = p->np, na = p->nrow;
    int *act = malloc(sizeof(int) * (size_t)(na + 1));
    for (int a = 0; a < na; a++) act[a] = a;
    double *q = malloc(sizeof(double) * (size_t)np), *v = malloc(sizeof(double) * (size_t)np);
    double *f = malloc(sizeof(double) * (size_t)np), *acc = malloc(sizeof(double) * (size_t)np);
    double *qm = malloc(sizeof(double) * (size_t)m->nq), *vm = malloc(sizeof(double) * (size_t)m->nv);
    double *vd3 = malloc(sizeof(double) * (size_t)m->nv), *vdp = malloc(sizeof(double) * (size_t)m->nv);
    double *lam3 = malloc(sizeof(double) * (size_t)(m->nrow_active + 1));
    ks_planar_kkt k;
    ks_maximal e;
    ks_maximal_init(&e, m);
    if (ks_planar_kkt_init(&k, p, act, na)) {
      CHECK(0, "%s: init", s.name);
      tu_planar_close(&s);
      continue;
    }
    double worst_a = 0, worst_jv = 0, worst_3v = 0;
    for (int trial = 0; trial < 3; trial++) {
      planar_q0(&s, q);
      /* project random speeds: x = v − W⁻¹ Jᵀ y with J x = 0 */
      for (int c = 0; c < np; c++) {
        v[c] = 2 * tu_rnd();
        k.rhs[c] = p->mdiag[c] * v[c];
      }
      for (int a = 0; a < na; a++) k.rhs[np + a] = 0;
      CHECK(!ks_planar_kkt_solve(&k, p, act, na, q, NULL), "%s: projection solve", s.name);
      memcpy(v, k.rhs, sizeof(double) * (size_t)np);
      double vmax = 0;
      for (int c = 0; c < np; c++) vmax = fmax(vmax, fabs(v[c]));
      for (int a = 0; a < na; a++) {
        double phi, g[6], H[36], jv = 0, gam = 0;
        const ks_prow *r = p->rows + a;
        ks_prow_eval(r, q, &phi, g, H);
        for (int z = 0; z < 6; z++) {
          if (r->loc[z] < 0) continue;
          jv += g[z] * v[r->loc[z]];
          for (int zz = 0; zz < 6; zz++)
            if (r->loc[zz] >= 0) gam += v[r->loc[z]] * H[6 * z + zz] * v[r->loc[zz]];
        }
        worst_jv = fmax(worst_jv, fabs(jv));
        CHECK(fabs(jv) < 1e-13 * (1 + vmax), "%s row %d: J v %.3g after the projection", s.name, a, jv);
        k.rhs[np + a] = -gam;
      }
      ks_pmodel_forces(p, q, v, f);
      memcpy(k.rhs, f, sizeof(double) * (size_t)np);
      CHECK(!ks_planar_kkt_solve(&k, p, act, na, q, NULL), "%s: acceleration solve", s.name);
      memcpy(acc, k.rhs, sizeof(double) * (size_t)np);
      /* the 3-D path at the same state */
      ks_pmodel_to_maximal(p, q, v, qm, vm);
      double pos, vel;
      ks_maximal_violation(&e, qm, vm, &pos, &vel);
      worst_3v = fmax(worst_3v, vel);
      CHECK(vel < 1e-13 * (1 + vmax), "%s: 3-D rows' J v %.3g at the projected speeds", s.name, vel);
      int rc = ks_maximal_accelerations(&e, 0.0, qm, vm, vd3, lam3);
      CHECK(rc == 0, "%s: 3-D accelerations %d", s.name, rc);
      ks_pmodel_accel_to_maximal(p, acc, vdp);
      double amax = 0, d = 0;
      for (int c = 0; c < m->nv; c++) {
        amax = fmax(amax, fabs(vd3[c]));
        d = fmax(d, fabs(vd3[c] - vdp[c]));
      }
      worst_a = fmax(worst_a, d / (1 + amax));
      CHECK(d < 1e-12 * (1 + amax), "%s trial %d: planar and 3-D accelerations differ by %.3g (max %.3g)", s.name, trial,
            d, amax);
    }
    printf("%-24s projection: planar |J v| %.2e, 3-D |J v| %.2e; accelerations vs 3-D %.2e relative\n", s.name,
           worst_jv, worst_3v, worst_a);
    ks_planar_kkt_free(&k);
    ks_maximal_free(&e);
    free(act); free(q); free(v); free(f); free(acc); free(qm); free(vm); free(vd3); free(vdp); free(lam3);
    tu_planar_close(&s);
  }
}

int main(int argc, char **argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: test_planar_kkt solve|accel TEST_SCENE_DIR APP_SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "solve")) test_solve(argv[2], argv[3]);
  else if (!strcmp(argv[1], "accel")) test_accel(argv[2], argv[3]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("planar_kkt");
}
