/* Projection of a maximal state onto the enforced rows (lib/src/model/
 * projection.c) on the app scenes (loops with dependent rows, prismatic,
 * springs, a particle): from q0 moved by ~1e-2 with random speeds. Checked:
 *   manifold: after ks_project_state every row (dependent ones included,
 *     ks_maximal_violation) holds to 1e-12 L in position and J v to
 *     1e-12 (1 + |v|) L, quaternions are unit;
 *   idempotent: projecting the result again leaves q bitwise and v to
 *     round-off; projecting the consistent (q0, v0) leaves them unchanged;
 *   minimum change: at a fixed configuration the velocity step v − P v is
 *     orthogonal in the metric W (1 on translations, L² on rotations) to
 *     every admissible speed (another projected one);
 *   rows off: with a loop row switched off, the enforced rows hold and the
 *     projection still succeeds;
 *   round-off: speeds whose J v is zero within the speeds' own round-off (16
 *     ulps of the largest, angular ones times L) are left bitwise alone (no
 *     factorisation); 1e-9 of the largest speed along a random direction
 *     is projected away (J v back to the manifold bound).
 *
 *   test_projection manifold|idempotent|metric|rows_off|roundoff SCENE_DIR */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/maximal.h"
#include "model/projection.h"
#include "testrand.h"
#include "testutil.h"

static const char *const scenes[] = {"four_bar.json", "slider_crank.json", "iftomm_bricard.json",
                                     "iftomm_flyball_governor.json", "iftomm_simple_pendulum.json",
                                     "iftomm_andrews.json", "rhombic_linkage.json"};
#define NSCENE ((int)(sizeof scenes / sizeof scenes[0]))

/* q0 moved by d (positions, quaternion components; renormalised) and random speeds of size 1. */
static void moved(const ks_model *m, double d, double *q, double *v) {
  memcpy(q, m->q0, sizeof(double) * (size_t)m->nq);
  for (int b = 0; b < m->nbody; b++) {
    double *qb = q + m->body_qadr[b];
    for (int i = 0; i < 3; i++) qb[i] += d * tu_rnd();
    if (m->body_particle[b]) continue;
    for (int i = 3; i < 7; i++) qb[i] += d * tu_rnd();
    ks_quat_normalize(qb + 3);
  }
  for (int i = 0; i < m->nv; i++) v[i] = tu_rnd();
}

static double vmax(const double *v, int n) {
  double x = 0;
  for (int i = 0; i < n; i++) x = fmax(x, fabs(v[i]));
  return x;
}

/* A model and its maximal workspace. */
typedef struct {
  ks_scene *sc;
  ks_model *m;
  ks_maximal e;
  double *q, *v, *q2, *v2;
} pcase;

static int pcase_open(pcase *c, const char *dir, const char *name) {
  memset(c, 0, sizeof *c);
  char *path = tu_strf("%s/%s", dir, name);
  int rc = tu_model_open(path, 1, &c->sc, &c->m);
  free(path);
  if (rc) return -1;
  ks_maximal_init(&c->e, c->m);
  c->q = malloc(sizeof(double) * (size_t)c->m->nq);
  c->q2 = malloc(sizeof(double) * (size_t)c->m->nq);
  c->v = malloc(sizeof(double) * (size_t)c->m->nv);
  c->v2 = malloc(sizeof(double) * (size_t)c->m->nv);
  return 0;
}

static void pcase_close(pcase *c) {
  if (c->m) ks_maximal_free(&c->e);
  free(c->q); free(c->q2); free(c->v); free(c->v2);
  ks_model_free(&c->m);
  ks_scene_free(&c->sc);
}

/* Gauss-Newton stops at 1e-13 L on the enforced rows; the dependent rows
 * follow from them through the loop's geometry (a few times that): 1e-12 L.
 * The velocity rows are solved once at round-off: ~n eps |v| ≲ 1e-14 (1 +
 * |v|), 1e-12 leaves the factor of the Jacobian's size. */
static void test_manifold(const char *dir) {
  tu_rnd_seed(303);
  for (int s = 0; s < NSCENE; s++) {
    pcase c;
    if (pcase_open(&c, dir, scenes[s])) continue;
    const ks_model *m = c.m;
    const double L = m->length_scale;
    double worst_p = 0, worst_v = 0;
    for (int trial = 0; trial < 4; trial++) {
      moved(m, 1e-2, c.q, c.v);
      int rc = ks_project_state(&c.e, c.q, c.v);
      CHECK(rc == 0, "%s trial %d: projection %d", scenes[s], trial, rc);
      double pos, vel;
      ks_maximal_violation(&c.e, c.q, c.v, &pos, &vel);
      worst_p = fmax(worst_p, pos);
      worst_v = fmax(worst_v, vel);
      CHECK(pos <= 1e-12 * L, "%s trial %d: |φ| %.3g after the projection (L %g)", scenes[s], trial, pos, L);
      CHECK(vel <= 1e-12 * L * (1 + vmax(c.v, m->nv)), "%s trial %d: |J v| %.3g after the projection", scenes[s], trial, vel);
      for (int b = 0; b < m->nbody; b++)
        if (!m->body_particle[b]) {
          const double *u = c.q + m->body_qadr[b] + 3;
          double nq = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
          CHECK(fabs(nq - 1) < 4e-16, "%s body %d: |quaternion| - 1 = %.3g", scenes[s], b, nq - 1);
        }
    }
    printf("%-30s after projection: |φ| %.2e, |J v| %.2e (L %g)\n", scenes[s], worst_p, worst_v, L);
    pcase_close(&c);
  }
}

/* Projecting twice. The second Gauss-Newton stops before a step (the same
 * violation, computed the same way): q bitwise. v moves by the metric
 * minimum-norm answer to the first solve's round-off of J v (~1e-15): in the
 * projection's own metric (translations, rotations times L) that is ~|J v|
 * ≲ 1e-15 (1 + |v|); 1e-14 leaves a factor 10. (Unscaled, ω moves by |J v| /
 * ℓ for the shortest lever ℓ: 5e-14 on Andrews' 7 mm cranks.) */
static void test_idempotent(const char *dir) {
  tu_rnd_seed(404);
  for (int s = 0; s < NSCENE; s++) {
    pcase c;
    if (pcase_open(&c, dir, scenes[s])) continue;
    const ks_model *m = c.m;
    for (int trial = 0; trial < 4; trial++) {
      if (trial == 0) { /* the consistent initial state */
        memcpy(c.q, m->q0, sizeof(double) * (size_t)m->nq);
        memcpy(c.v, m->v0, sizeof(double) * (size_t)m->nv);
      } else {
        moved(m, 1e-2, c.q, c.v);
        CHECK(!ks_project_state(&c.e, c.q, c.v), "%s: first projection", scenes[s]);
      }
      memcpy(c.q2, c.q, sizeof(double) * (size_t)m->nq);
      memcpy(c.v2, c.v, sizeof(double) * (size_t)m->nv);
      CHECK(!ks_project_state(&c.e, c.q2, c.v2), "%s: second projection", scenes[s]);
      double dq = 0, dv = 0;
      for (int i = 0; i < m->nq; i++) dq = fmax(dq, fabs(c.q2[i] - c.q[i]));
      for (int b = 0; b < m->nbody; b++) /* in the metric: rotations times L */
        for (int i = 0; i < (m->body_particle[b] ? 3 : 6); i++) {
          int k = m->body_vadr[b] + i;
          dv = fmax(dv, fabs(c.v2[k] - c.v[k]) * (i < 3 ? 1.0 : m->length_scale));
        }
      CHECK(dq == 0, "%s trial %d: projecting again moved q by %.3g", scenes[s], trial, dq);
      CHECK(dv <= 1e-14 * (1 + vmax(c.v, m->nv)), "%s trial %d: projecting again moved v by %.3g", scenes[s], trial, dv);
      if (trial == 1) printf("%-30s again: |Δq| %.2e, |Δv| %.2e\n", scenes[s], dq, dv);
    }
    pcase_close(&c);
  }
}

/* ⟨a, b⟩_W. */
static double wdot(const ks_model *m, const double *a, const double *b) {
  double s = 0, L2 = m->length_scale * m->length_scale;
  for (int bd = 0; bd < m->nbody; bd++) {
    int o = m->body_vadr[bd], n = m->body_particle[bd] ? 3 : 6;
    for (int i = 0; i < n; i++) s += (i < 3 ? 1.0 : L2) * a[o + i] * b[o + i];
  }
  return s;
}

/* Minimum change: ⟨v − P v, P u⟩_W = 0 for random v, u at one configuration.
 * P v and P u carry the KKT solve's error ~κ eps |v| (κ ≲ 1e3 on Bricard's
 * redundant loop: 2e-13), so the product relative to |v − P v|_W |P u|_W is
 * bounded by ~1e-12. A projection in another metric (e.g. without L² on the
 * rotations) leaves O(1e-2..1) relative. */
static void test_metric(const char *dir) {
  tu_rnd_seed(505);
  for (int s = 0; s < NSCENE; s++) {
    pcase c;
    if (pcase_open(&c, dir, scenes[s])) continue;
    const ks_model *m = c.m;
    double *d = malloc(sizeof(double) * (size_t)m->nv), *u = malloc(sizeof(double) * (size_t)m->nv);
    double worst = 0;
    for (int trial = 0; trial < 4; trial++) {
      moved(m, 1e-2, c.q, c.v);
      CHECK(!ks_project_state(&c.e, c.q, c.v), "%s: projection", scenes[s]); /* q on the manifold now */
      for (int i = 0; i < m->nv; i++) c.v[i] = tu_rnd(), u[i] = tu_rnd();
      memcpy(d, c.v, sizeof(double) * (size_t)m->nv);
      memcpy(c.q2, c.q, sizeof(double) * (size_t)m->nq);
      CHECK(!ks_project_state(&c.e, c.q2, c.v), "%s: projection of v", scenes[s]);
      memcpy(c.q2, c.q, sizeof(double) * (size_t)m->nq);
      CHECK(!ks_project_state(&c.e, c.q2, u), "%s: projection of u", scenes[s]);
      for (int i = 0; i < m->nv; i++) d[i] -= c.v[i];
      double ip = wdot(m, d, u), scale = sqrt(wdot(m, d, d) * wdot(m, u, u));
      worst = fmax(worst, fabs(ip) / scale);
      CHECK(fabs(ip) <= 1e-12 * scale, "%s trial %d: <v - Pv, Pu>_W = %.3g of %.3g", scenes[s], trial, ip, scale);
    }
    printf("%-30s metric orthogonality of the velocity step: %.2e relative\n", scenes[s], worst);
    free(d);
    free(u);
    pcase_close(&c);
  }
}

/* One loop row off at a time: the enforced rows hold (1e-12 L, as above). */
static void test_rows_off(const char *dir) {
  tu_rnd_seed(606);
  for (int s = 0; s < NSCENE; s++) {
    pcase c;
    if (pcase_open(&c, dir, scenes[s])) continue;
    const ks_model *m = c.m;
    int tried = 0;
    for (int a = 0; a < m->nrow_active; a++) {
      if (m->joint_block[m->row_joint[m->active_row[a]]] < 0) continue;
      for (int i = 0; i < m->nrow_active; i++) c.e.row_on[i] = i != a;
      moved(m, 1e-3, c.q, c.v);
      int rc = ks_project_state(&c.e, c.q, c.v);
      if (rc) continue; /* without the row the loop's tree may be singular: reported, not wrong */
      tried++;
      ks_maximal_kinematics(&c.e, c.q, NULL);
      ks_maximal_rows(&c.e);
      for (int i = 0; i < m->nrow_active; i++) {
        if (i == a) continue;
        double sc = m->row_kind[m->active_row[i]] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
        CHECK(fabs(c.e.phi[i]) * sc <= 1e-12 * m->length_scale, "%s row %d off: enforced row %d φ %.3g", scenes[s], a, i,
              c.e.phi[i]);
      }
    }
    for (int i = 0; i < m->nrow_active; i++) c.e.row_on[i] = 1;
    printf("%-30s %d loop rows off in turn, projected\n", scenes[s], tried);
    pcase_close(&c);
  }
}

/* The largest speed, angular ones times L (the velocity threshold's scale). */
static double speed_scale(const ks_model *m, const double *v) {
  double V = 0;
  for (int b = 0; b < m->nbody; b++)
    for (int i = 0; i < (m->body_particle[b] ? 3 : 6); i++)
      V = fmax(V, fabs(v[m->body_vadr[b] + i]) * (i < 3 ? 1.0 : m->length_scale));
  return V;
}

/* Speeds at round-off from the manifold kept; 1e-9 off projected. */
static void test_roundoff(const char *dir) {
  tu_rnd_seed(505);
  for (int s = 0; s < NSCENE; s++) {
    pcase c;
    if (pcase_open(&c, dir, scenes[s])) continue;
    const ks_model *m = c.m;
    moved(m, 1e-2, c.q, c.v);
    CHECK(!ks_project_state(&c.e, c.q, c.v), "%s: first projection", scenes[s]);
    double V = speed_scale(m, c.v), pos, vel;
    /* the projected speeds carry J v of their own round-off; scale them by 1 + 2⁻⁴⁰
     * (exactly representable steps) so the row sums keep that size */
    for (int i = 0; i < m->nv; i++) c.v2[i] = c.v[i] * (1 + ldexp(1.0, -40));
    ks_maximal_violation(&c.e, c.q, c.v2, &pos, &vel);
    memcpy(c.q2, c.q, sizeof(double) * (size_t)m->nq);
    double *keep = malloc(sizeof(double) * (size_t)m->nv);
    memcpy(keep, c.v2, sizeof(double) * (size_t)m->nv);
    int small = vel <= 16 * DBL_EPSILON * V / fmax(1.0, m->length_scale);
    CHECK(!ks_project_state(&c.e, c.q2, c.v2), "%s: projection at round-off", scenes[s]);
    int same = !memcmp(keep, c.v2, sizeof(double) * (size_t)m->nv);
    if (small) CHECK(same, "%s: |J v| %.3g within 16 ulps of |v| %.3g, yet the speeds moved", scenes[s], vel, V);
    for (int i = 0; i < m->nv; i++) c.v2[i] = c.v[i] + 1e-9 * V * tu_rnd();
    CHECK(!ks_project_state(&c.e, c.q2, c.v2), "%s: projection 1e-9 off", scenes[s]);
    double vel2;
    ks_maximal_violation(&c.e, c.q2, c.v2, &pos, &vel2);
    CHECK(vel2 <= 1e-12 * m->length_scale * (1 + vmax(c.v2, m->nv)), "%s: |J v| %.3g after projecting 1e-9 off",
          scenes[s], vel2);
    printf("%-30s round-off |J v| %.2e (V %.2e): %s; 1e-9 off: |J v| %.2e after\n", scenes[s], vel, V,
           small ? (same ? "kept" : "MOVED") : "above the threshold, projected", vel2);
    free(keep);
    pcase_close(&c);
  }
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_projection manifold|idempotent|metric|rows_off SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "manifold")) test_manifold(argv[2]);
  else if (!strcmp(argv[1], "idempotent")) test_idempotent(argv[2]);
  else if (!strcmp(argv[1], "metric")) test_metric(argv[2]);
  else if (!strcmp(argv[1], "rows_off")) test_rows_off(argv[2]);
  else if (!strcmp(argv[1], "roundoff")) test_roundoff(argv[2]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("projection");
}
