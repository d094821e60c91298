/* The planar model (lib/src/engine/planar/planar_rows.c): coordinates, in-plane
 * rows and applied forces of a planar scene, against finite differences and
 * against the 3-D model of the same flat scene. Scenes: tests/scenes/planar/
 * all_rows.json (every row kind: fixed-axis, turning-axis, angle, distance;
 * a particle; joint torques on a revolute and a prismatic; a damped spring)
 * and the app scenes that are planar. Checked at random planar states:
 *   derivs: each row's gradient against central differences of its value,
 *     its Hessian against central differences of the gradient, and the
 *     structural masks (a gradient or Hessian entry outside the mask is 0);
 *   maximal: each row's value and rate from the 3-D joint frames and frame
 *     point velocities (kinematics.c) of the maximal state the planar one
 *     maps to: d · e, d · (n × z_P), the relative rotation about n, and
 *     (|d|² − L²) / (2 L_plane); the map back (from_maximal ∘ to_maximal =
 *     identity), the out-of-plane offset, and the accelerations' map;
 *   forces: each planar generalised force f_i equals the 3-D generalised
 *     force (ks_maximal_forces) times the maximal speeds of the planar unit
 *     speed e_i (the same virtual power), springs' damping included.
 *
 *   test_planar_rows derivs|maximal|forces TEST_SCENE_DIR APP_SCENE_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/planar/planar_rows.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "model/planar.h"
#include "testrand.h"
#include "testutil.h"

static const char *const app_scenes[] = {"four_bar.json", "slider_crank.json", "rhombic_linkage.json",
                                         "iftomm_andrews.json", "double_pendulum.json"};
#define NSCENE (1 + (int)(sizeof app_scenes / sizeof app_scenes[0]))

/* Open scene i (0: the test scene with every row kind). */
static int pscene_open(tu_planar *s, int i, const char *tdir, const char *adir) {
  char *path = i == 0 ? tu_strf("%s/planar/all_rows.json", tdir) : tu_strf("%s/%s", adir, app_scenes[i - 1]);
  int rc = tu_planar_open(s, path);
  free(path);
  return rc;
}

/* A random planar state near the initial one: positions ± 0.2, angles ± 1, speeds ± 2. */
static void random_state(const tu_planar *s, double *q, double *v) {
  double *v0 = calloc((size_t)s->p.np + 1, sizeof(double));
  ks_pmodel_from_maximal(&s->p, s->m->q0, s->m->v0, q, v0);
  for (int i = 0; i < s->p.np; i++) {
    q[i] += 0.2 * tu_rnd();
    v[i] = 2 * tu_rnd();
  }
  for (int b = 0; b < s->m->nbody; b++)
    if (!s->m->body_particle[b]) q[s->p.padr[b] + 2] += 0.8 * tu_rnd();
  free(v0);
}

static const char *kind_name(int k) {
  static const char *n[] = {"trans", "perp", "angle", "dist"};
  return n[k];
}

/* Gradients and Hessians against central differences; the masks. Step h =
 * 1e-5 on O(1) coordinates: the rows are trigonometric in the angles with
 * O(1) offsets, truncation ~h²/6 |φ'''| ~ 2e-11, round-off ~eps |φ| / h ~
 * 2e-11; 1e-8 is far above both and far below a wrong term (O(1e-2) at the
 * smallest offsets here). */
static void test_derivs(const char *tdir, const char *adir) {
  tu_rnd_seed(2024);
  int kinds[4] = {0, 0, 0, 0};
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    if (pscene_open(&s, i, tdir, adir)) {
      tu_planar_close(&s);
      continue;
    }
    const ks_pmodel *p = &s.p;
    double *q = malloc(sizeof(double) * (size_t)p->np), *v = malloc(sizeof(double) * (size_t)p->np);
    double worst_g = 0, worst_h = 0;
    for (int trial = 0; trial < 5; trial++) {
      random_state(&s, q, v);
      for (int k = 0; k < p->nrow; k++) {
        const ks_prow *r = p->rows + k;
        double phi, g[6], H[36], gp[6], gm[6], Hx[36], pp, pm;
        kinds[r->kind]++;
        ks_prow_eval(r, q, &phi, g, H);
        double phi2, g2[6];
        ks_prow_eval(r, q, &phi2, g2, NULL);
        CHECK(phi2 == phi && !memcmp(g, g2, sizeof g), "%s row %d: value/gradient depend on H", s.name, k);
        for (int z = 0; z < 6; z++) {
          if (r->loc[z] < 0) continue;
          const double h = 1e-5, q0 = q[r->loc[z]];
          q[r->loc[z]] = q0 + h;
          ks_prow_eval(r, q, &pp, gp, Hx);
          q[r->loc[z]] = q0 - h;
          ks_prow_eval(r, q, &pm, gm, Hx);
          q[r->loc[z]] = q0;
          double dg = fabs((pp - pm) / (2 * h) - g[z]);
          worst_g = fmax(worst_g, dg);
          CHECK(dg < 1e-8, "%s row %d (%s) z %d: gradient %.12g, differences %.12g", s.name, k, kind_name(r->kind), z,
                g[z], (pp - pm) / (2 * h));
          if (!ks_prow_grad_mask(r, z)) CHECK(g[z] == 0, "%s row %d z %d: gradient %g outside the mask", s.name, k, z, g[z]);
          for (int zz = 0; zz < 6; zz++) { /* column z of H: ∂g[zz] / ∂q[loc z] */
            if (r->loc[zz] < 0) continue;
            double dh = fabs((gp[zz] - gm[zz]) / (2 * h) - H[6 * zz + z]);
            worst_h = fmax(worst_h, dh);
            CHECK(dh < 1e-8, "%s row %d (%s) H(%d,%d): %.12g, differences %.12g", s.name, k, kind_name(r->kind), zz, z,
                  H[6 * zz + z], (gp[zz] - gm[zz]) / (2 * h));
            if (!ks_prow_hess_mask(r->kind, zz, z))
              CHECK(H[6 * zz + z] == 0, "%s row %d (%s) H(%d,%d) = %g outside the mask", s.name, k, kind_name(r->kind),
                    zz, z, H[6 * zz + z]);
          }
        }
      }
    }
    printf("%-24s %2d rows: |g - FD| %.2e, |H - FD| %.2e\n", s.name, p->nrow, worst_g, worst_h);
    free(q);
    free(v);
    tu_planar_close(&s);
  }
  printf("row kinds seen: trans %d, perp %d, angle %d, dist %d\n", kinds[0], kinds[1], kinds[2], kinds[3]);
  for (int k = 0; k < 4; k++) CHECK(kinds[k] > 0, "no row of kind %s checked", kind_name(k));
}

/* Rotation angle about n of body b's world rotation relative to its initial one. */
static double body_angle(const double R[9], const double R0[9], const double n[3]) {
  double A[9]; /* R R0ᵀ */
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      A[3 * i + j] = 0;
      for (int c = 0; c < 3; c++) A[3 * i + j] += R[3 * i + c] * R0[3 * j + c];
    }
  double s = 0.5 * (n[0] * (A[7] - A[5]) + n[1] * (A[2] - A[6]) + n[2] * (A[3] - A[1]));
  double c = 0.5 * (A[0] + A[4] + A[8] - 1);
  return atan2(s, c);
}

/* Rows from the 3-D frames; the state maps. Both sides are the same
 * arithmetic on O(1) numbers through different paths (quaternions and 3-D
 * frames against 2-D rotations): 1e-13 is ~500 ulps of the values. */
static void test_maximal(const char *tdir, const char *adir) {
  tu_rnd_seed(99);
  const double tol = 1e-13;
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    if (pscene_open(&s, i, tdir, adir)) {
      tu_planar_close(&s);
      continue;
    }
    const ks_model *m = s.m;
    const ks_pmodel *p = &s.p;
    const double *n = p->pl.n, *e1 = p->pl.e1, *e2 = p->pl.e2;
    size_t nb = (size_t)m->nbody + 1;
    double *q = malloc(sizeof(double) * (size_t)p->np), *v = malloc(sizeof(double) * (size_t)p->np);
    double *q2 = malloc(sizeof(double) * (size_t)p->np), *v2 = malloc(sizeof(double) * (size_t)p->np);
    double *qm = malloc(sizeof(double) * (size_t)m->nq), *vm = malloc(sizeof(double) * (size_t)m->nv);
    double *vd = malloc(sizeof(double) * (size_t)m->nv);
    double *xpos = malloc(sizeof(double) * 3 * nb), *xmat = malloc(sizeof(double) * 9 * nb);
    double *xpos0 = malloc(sizeof(double) * 3 * nb), *xmat0 = malloc(sizeof(double) * 9 * nb);
    ks_body_poses(m, m->q0, xpos0, xmat0);
    double worst = 0;
    for (int trial = 0; trial < 5; trial++) {
      random_state(&s, q, v);
      for (int b = 0; b < m->nbody; b++) /* angles in (-π, π] for the round trip */
        if (!m->body_particle[b]) q[p->padr[b] + 2] = remainder(q[p->padr[b] + 2], 2 * KS_PI);
      ks_pmodel_to_maximal(p, q, v, qm, vm);
      ks_pmodel_from_maximal(p, qm, vm, q2, v2);
      for (int k = 0; k < p->np; k++)
        CHECK(fabs(q2[k] - q[k]) < tol && fabs(v2[k] - v[k]) < tol, "%s: round trip coordinate %d: q %.17g -> %.17g, v %.17g -> %.17g",
              s.name, k, q[k], q2[k], v[k], v2[k]);
      ks_body_poses(m, qm, xpos, xmat);
      for (int b = 0; b < m->nbody; b++) { /* height along n kept; ω along n */
        CHECK(fabs(ks_vec3_dot(xpos + 3 * b, n) - ks_vec3_dot(xpos0 + 3 * b, n)) < tol, "%s body %d: height along n", s.name, b);
        if (m->body_particle[b]) continue;
        double w[3], wn[3];
        ks_mat3_mulvec(w, xmat + 9 * b, vm + m->body_vadr[b] + 3);
        ks_vec3_cross(wn, w, n);
        CHECK(ks_vec3_norm(wn) < tol, "%s body %d: ω not along n", s.name, b);
        CHECK(fabs(ks_vec3_dot(w, n) - v[p->padr[b] + 2]) < tol, "%s body %d: ω·n %.17g, θ̇ %.17g", s.name, b,
              ks_vec3_dot(w, n), v[p->padr[b] + 2]);
      }
      ks_pmodel_accel_to_maximal(p, v, vd); /* linear in the rates: the speeds of v */
      for (int k = 0; k < m->nv; k++) CHECK(fabs(vd[k] - vm[k]) < tol, "%s: accelerations map at speed %d", s.name, k);
      for (int k = 0; k < p->nrow; k++) {
        const ks_prow *r = p->rows + k;
        const int j = r->joint, bp = m->joint_parent[j], bc = m->joint_child[j];
        double phi, g[6], pP[3], FP[9], pC[3], FC[9], d[3], vP[3] = {0, 0, 0}, vC[3] = {0, 0, 0}, dd[3];
        ks_prow_eval(r, q, &phi, g, NULL);
        double rate = 0;
        for (int z = 0; z < 6; z++)
          if (r->loc[z] >= 0) rate += g[z] * v[r->loc[z]];
        ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
        ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
        if (bp >= 0) ks_point_velocity(m, qm, vm, bp, m->joint_ppos + 3 * j, vP);
        if (bc >= 0) ks_point_velocity(m, qm, vm, bc, m->joint_cpos + 3 * j, vC);
        ks_vec3_sub(d, pC, pP);
        ks_vec3_sub(dd, vC, vP);
        double want = 0, want_rate = 0;
        if (r->kind == KS_PROW_TRANS) {
          double ax[3];
          for (int c = 0; c < 3; c++) ax[c] = r->e[0] * e1[c] + r->e[1] * e2[c];
          want = ks_vec3_dot(d, ax);
          want_rate = ks_vec3_dot(dd, ax);
        } else if (r->kind == KS_PROW_PERP) { /* w = n × z_P, turning with the parent at ω_P */
          double z[3] = {FP[2], FP[5], FP[8]}, w[3], wp[3], om[3];
          ks_vec3_cross(w, n, z);
          ks_vec3_scale(w, w, 1 / ks_vec3_norm(w));
          ks_mat3_mulvec(om, xmat + 9 * bp, vm + m->body_vadr[bp] + 3);
          ks_vec3_cross(wp, om, w);
          want = ks_vec3_dot(d, w);
          want_rate = ks_vec3_dot(dd, w) + ks_vec3_dot(d, wp);
        } else if (r->kind == KS_PROW_ANGLE) {
          double tc = 0, tp = 0, wc = 0, wp = 0;
          if (bc >= 0 && !m->body_particle[bc]) {
            tc = body_angle(xmat + 9 * bc, xmat0 + 9 * bc, n);
            wc = v[p->padr[bc] + 2];
          }
          if (bp >= 0 && !m->body_particle[bp]) {
            tp = body_angle(xmat + 9 * bp, xmat0 + 9 * bp, n);
            wp = v[p->padr[bp] + 2];
          }
          want = phi + remainder(tc - tp - phi, 2 * KS_PI); /* the same angle up to turns */
          want_rate = wc - wp;
        } else { /* distance: in-plane length L_p² = L² − (d·n)² */
          double L = m->joint_length[j], dn = ks_vec3_dot(d, n), Lp = sqrt(L * L - dn * dn);
          want = (ks_vec3_dot(d, d) - L * L) / (2 * Lp);
          want_rate = ks_vec3_dot(d, dd) / Lp;
        }
        worst = fmax(worst, fmax(fabs(phi - want), fabs(rate - want_rate)));
        CHECK(fabs(phi - want) < tol, "%s row %d (%s, joint %d): φ %.17g, from 3-D frames %.17g", s.name, k,
              kind_name(r->kind), j, phi, want);
        CHECK(fabs(rate - want_rate) < tol, "%s row %d (%s, joint %d): g·v %.17g, from 3-D velocities %.17g", s.name, k,
              kind_name(r->kind), j, rate, want_rate);
      }
    }
    printf("%-24s %2d rows against the 3-D frames: largest difference %.2e\n", s.name, p->nrow, worst);
    free(q); free(v); free(q2); free(v2); free(qm); free(vm); free(vd);
    free(xpos); free(xmat); free(xpos0); free(xmat0);
    tu_planar_close(&s);
  }
}

/* Planar generalised forces against the 3-D ones by virtual power. The sums
 * are of O(10) terms of O(10) (springs of 40 N/m, gravity): 1e-12 is ~50 ulps
 * of the largest. */
static void test_forces(const char *tdir, const char *adir) {
  tu_rnd_seed(4242);
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    if (pscene_open(&s, i, tdir, adir)) {
      tu_planar_close(&s);
      continue;
    }
    const ks_model *m = s.m;
    const ks_pmodel *p = &s.p;
    ks_maximal e;
    ks_maximal_init(&e, m);
    double *q = malloc(sizeof(double) * (size_t)p->np), *v = malloc(sizeof(double) * (size_t)p->np);
    double *f = malloc(sizeof(double) * (size_t)p->np), *u = calloc((size_t)p->np, sizeof(double));
    double *qm = malloc(sizeof(double) * (size_t)m->nq), *vm = malloc(sizeof(double) * (size_t)m->nv);
    double *um = malloc(sizeof(double) * (size_t)m->nv);
    double worst = 0, big = 0;
    for (int trial = 0; trial < 5; trial++) {
      random_state(&s, q, v);
      ks_pmodel_forces(p, q, v, f);
      ks_pmodel_to_maximal(p, q, v, qm, vm);
      ks_maximal_kinematics(&e, qm, vm);
      ks_maximal_forces(&e, 0.0, qm, vm);
      for (int k = 0; k < p->np; k++) {
        double *qs = malloc(sizeof(double) * (size_t)m->nq);
        u[k] = 1;
        ks_pmodel_to_maximal(p, q, u, qs, um);
        u[k] = 0;
        double power = 0, scale = 0;
        for (int c = 0; c < m->nv; c++) {
          power += e.force[c] * um[c];
          scale = fmax(scale, fabs(e.force[c]));
        }
        big = fmax(big, scale);
        worst = fmax(worst, fabs(power - f[k]));
        CHECK(fabs(power - f[k]) < 1e-12 * (1 + scale), "%s coordinate %d: planar force %.17g, 3-D virtual power %.17g",
              s.name, k, f[k], power);
        free(qs);
      }
    }
    printf("%-24s %d force elements: |f - 3-D| %.2e (forces up to %.3g)\n", s.name, p->nforce, worst, big);
    free(q); free(v); free(f); free(u); free(qm); free(vm); free(um);
    ks_maximal_free(&e);
    tu_planar_close(&s);
  }
}

int main(int argc, char **argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: test_planar_rows derivs|maximal|forces TEST_SCENE_DIR APP_SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "derivs")) test_derivs(argv[2], argv[3]);
  else if (!strcmp(argv[1], "maximal")) test_maximal(argv[2], argv[3]);
  else if (!strcmp(argv[1], "forces")) test_forces(argv[2], argv[3]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("planar_rows");
}
