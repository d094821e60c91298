/* Analytic derivatives of the maximal path against finite differences, on
 * random states, for every joint type: the constraint Jacobian rows J (φ̇ = J u),
 * the bias γ = J̇ u, joint rates (d/dt of the coordinates) and joint
 * accelerations; and the Newton matrix: coloured differences against dense
 * column-by-column differences, with every nonzero inside the fixed pattern.
 *
 *   test_jacobians rows|newton SCENE_DIR */
#include "testutil.h"

#include "model/joint_rows.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "engine/maximal/newton_matrix.h"
#include "base/spatial.h"
#include "testrand.h"

/* State at ε along the curve r + ε v, p ⊗ exp(ε ω / 2) (constant v world, ω body). */
static void curve(const ks_model *m, const double *q, const double *v, double eps, double *qe) {
  memcpy(qe, q, sizeof(double) * (size_t)m->nq);
  for (int b = 0; b < m->nbody; b++) {
    double *r = qe + m->body_qadr[b];
    const double *vb = v + m->body_vadr[b];
    for (int i = 0; i < 3; i++) r[i] += eps * vb[i];
    if (m->body_particle[b]) continue;
    double w = ks_vec3_norm(vb + 3), d[4] = {1, 0, 0, 0}, p[4];
    if (w > 0) {
      double s = sin(0.5 * eps * w) / w;
      d[0] = cos(0.5 * eps * w); d[1] = s * vb[3]; d[2] = s * vb[4]; d[3] = s * vb[5];
    }
    ks_quat_mul(p, r + 3, d);
    memcpy(r + 3, p, sizeof p);
  }
}

/* φ of row r at state q. */
static double row_value(ks_maximal *e, int r, const double *q) {
  double phi, Jp[6], Jc[6];
  ks_maximal_kinematics(e, q, NULL);
  ks_row_eval(e->m, r, e->xpos, e->xmat, &phi, Jp, Jc);
  return phi;
}

/* The scene of one joint of a type between body A (or the ground) and body B. */
static void joint_scene(char *buf, size_t n, const char *type, int ground_parent, int particle,
                        const char *coords) {
  double qa[4], qb[4], fp[4], fc[4];
  tu_rnd_quat(qa); tu_rnd_quat(qb); tu_rnd_quat(fp); tu_rnd_quat(fc);
  const char *inertiaB = particle ? "[0,0,0]" : "[0.3,0.4,0.5,0.01,-0.02,0.03]";
  snprintf(buf, n,
           "{\"bodies\":["
           "{\"name\":\"A\",\"mass\":2,\"inertia\":[0.2,0.3,0.4],\"position\":[%g,%g,%g],\"rotation\":[%.17g,%.17g,%.17g,%.17g],"
           "\"velocity\":[0.3,-0.2,0.5],\"angular_velocity\":[0.7,-0.4,0.9]},"
           "{\"name\":\"B\",\"mass\":1.5,\"inertia\":%s,\"position\":[%g,%g,%g],\"rotation\":[%.17g,%.17g,%.17g,%.17g]}],"
           "\"joints\":[{\"name\":\"j\",\"type\":\"%s\",\"parent\":\"%s\",\"child\":\"B\"%s,"
           "\"parent_frame\":{\"position\":[%g,%g,%g],\"rotation\":[%.17g,%.17g,%.17g,%.17g]},"
           "\"child_frame\":{\"position\":[%g,%g,%g]%s%.17g,%.17g,%.17g,%.17g%s}}]}",
           tu_rnd(), tu_rnd(), tu_rnd(), qa[0], qa[1], qa[2], qa[3], inertiaB, tu_rnd(), tu_rnd(), tu_rnd(), qb[0], qb[1],
           qb[2], qb[3], type, ground_parent ? "ground" : "A", coords, 0.3 * tu_rnd(), 0.3 * tu_rnd(), 0.3 * tu_rnd(),
           fp[0], fp[1], fp[2], fp[3], particle ? 0.0 : 0.4 * tu_rnd(), particle ? 0.0 : 0.4 * tu_rnd(),
           particle ? 0.0 : 0.4 * tu_rnd(), particle ? ",\"rotation\":[" : ",\"rotation\":[", fc[0], fc[1],
           fc[2], fc[3], "]");
  if (particle) { /* a particle takes no frame rotation */
    char *p = strstr(buf, ",\"rotation\":[");
    char *last = NULL;
    while (p) { last = p; p = strstr(p + 1, ",\"rotation\":["); }
    if (last) strcpy(last, "}}]}");
  }
}

/* Random state: poses and speeds of both bodies. */
static void random_state(const ks_model *m, double *q, double *v) {
  for (int b = 0; b < m->nbody; b++) {
    double *r = q + m->body_qadr[b];
    for (int i = 0; i < 3; i++) r[i] = tu_rnd();
    if (!m->body_particle[b]) tu_rnd_quat(r + 3);
    int nv = m->body_particle[b] ? 3 : 6;
    for (int i = 0; i < nv; i++) v[m->body_vadr[b] + i] = 2 * tu_rnd();
  }
}

/* J, γ, rates and accelerations of one joint configuration against differences. */
static void check_joint(const char *type, int ground_parent, int particle, double *worst) {
  char json[4096];
  joint_scene(json, sizeof json, type, ground_parent, particle, "");
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  if (ks_scene_load_string(json, "<jac>", &s, &err) || ks_model_compile(s, &m, &err)) {
    CHECK(0, "%s: %s", type, err.text);
    ks_scene_free(&s);
    return;
  }
  /* all rows count here: make every row active so ks_maximal evaluates them */
  for (int r = 0; r < m->nrow; r++) { m->row_active[r] = r; m->active_row[r] = r; }
  m->nrow_active = m->nrow;
  ks_maximal e;
  if (ks_maximal_init(&e, m)) { CHECK(0, "init"); return; }
  double q[20], v[20], qe[20];
  for (int trial = 0; trial < 20; trial++) {
    random_state(m, q, v);
    const double h = 1e-5, h2 = 1e-4;
    ks_maximal_kinematics(&e, q, v);
    ks_maximal_rows(&e);
    ks_maximal_gamma(&e);
    for (int r = 0; r < m->nrow; r++) {
      /* J u against the central difference of φ along the curve */
      double jv = 0;
      for (int side = 0; side < 2; side++) {
        int b = side ? m->joint_child[0] : m->joint_parent[0];
        if (b < 0) continue;
        int nb = m->body_particle[b] ? 3 : 6;
        for (int k = 0; k < nb; k++) jv += e.rowJ[12 * r + 6 * side + k] * v[m->body_vadr[b] + k];
      }
      curve(m, q, v, h, qe);
      double fp = row_value(&e, r, qe);
      curve(m, q, v, -h, qe);
      double fm = row_value(&e, r, qe);
      double fd = (fp - fm) / (2 * h);
      double scale = 1 + fabs(jv);
      worst[0] = fmax(worst[0], fabs(jv - fd) / scale);
      CHECK(fabs(jv - fd) < 1e-6 * scale, "%s row %d: J u %.12g vs difference %.12g", type, r, jv, fd);
      /* γ against the second difference (u constant along the curve) */
      curve(m, q, v, h2, qe);
      double gp = row_value(&e, r, qe);
      curve(m, q, v, -h2, qe);
      double gm = row_value(&e, r, qe);
      double g0 = row_value(&e, r, q);
      double gd = (gp - 2 * g0 + gm) / (h2 * h2);
      ks_maximal_kinematics(&e, q, v);
      ks_maximal_rows(&e);
      ks_maximal_gamma(&e);
      double gs = 1 + fabs(e.gamma[r]);
      worst[1] = fmax(worst[1], fabs(e.gamma[r] - gd) / gs);
      CHECK(fabs(e.gamma[r] - gd) < 1e-5 * gs, "%s row %d: gamma %.12g vs difference %.12g", type, r,
            e.gamma[r], gd);
    }
  }
  ks_maximal_free(&e);
  ks_model_free(&m);
  ks_scene_free(&s);
}


/* Random joint coordinates and rates as the JSON members "q0" and "u0". */
static void random_coords(int type, int nq, int nu, double *q0, double *u0, char *buf, size_t n) {
  for (int i = 0; i < nq; i++) q0[i] = 2.5 * tu_rnd();
  if (type == KS_JOINT_SPHERICAL) tu_rnd_quat(q0);
  if (type == KS_JOINT_FREE) tu_rnd_quat(q0 + 3);
  for (int i = 0; i < nu; i++) u0[i] = 2 * tu_rnd();
  int k = 0;
  if (nq == 1) {
    k += snprintf(buf + k, n - k, ",\"q0\":%.17g,\"u0\":%.17g", q0[0], u0[0]);
    return;
  }
  k += snprintf(buf + k, n - k, ",\"q0\":[");
  for (int i = 0; i < nq; i++) k += snprintf(buf + k, n - k, i ? ",%.17g" : "%.17g", q0[i]);
  k += snprintf(buf + k, n - k, "],\"u0\":[");
  for (int i = 0; i < nu; i++) k += snprintf(buf + k, n - k, i ? ",%.17g" : "%.17g", u0[i]);
  snprintf(buf + k, n - k, "]");
}

/* On states the joint admits (placed from random q0/u0 by the tree kinematics):
 * the coordinates read back equal q0/u0, the rates are the derivatives of the
 * coordinates, the accelerations the derivatives of the rates (v̇ = 0 along the
 * curve). */
static void check_rates(const char *type, int ground_parent, double *worst) {
  int t = 0;
  while (strcmp(ks_joint_type_name((ks_joint_type)t), type)) t++;
  int nq = ks_joint_type_nq((ks_joint_type)t), nu = ks_joint_type_nu((ks_joint_type)t);
  if (nq == 0) return;
  for (int trial = 0; trial < 20; trial++) {
    char coords[512], json[4096];
    double q0[7], u0[6];
    random_coords(t, nq, nu, q0, u0, coords, sizeof coords);
    joint_scene(json, sizeof json, type, ground_parent, 0, coords);
    ks_scene *s = NULL;
    ks_model *m = NULL;
    ks_error err = {0};
    if (ks_scene_load_string(json, "<rates>", &s, &err) || ks_model_compile(s, &m, &err)) {
      CHECK(0, "%s: %s", type, err.text);
      ks_scene_free(&s);
      return;
    }
    const double *q = m->q0, *v = m->v0;
    double qe[20], zero[20] = {0};
    const double h = 1e-5;
    double qj[7], uj[6], aj[6], qp[7], qm[7], up[6], um[6], tmp[6];
    ks_joint_state(m, 0, q, v, q0, qj, uj);
    for (int i = 0; i < nq; i++)
      CHECK(fabs(qj[i] - q0[i]) < 1e-12, "%s: coordinate %d read back %.15g, set %.15g", type, i, qj[i], q0[i]);
    for (int i = 0; i < nu; i++)
      CHECK(fabs(uj[i] - u0[i]) < 1e-12, "%s: rate %d read back %.15g, set %.15g", type, i, uj[i], u0[i]);
    ks_joint_rates_accels(m, 0, q, v, zero, tmp, aj);
    for (int i = 0; i < nu; i++) CHECK(fabs(tmp[i] - uj[i]) < 1e-12 * (1 + fabs(uj[i])), "%s rates differ", type);
    curve(m, q, v, h, qe);
    ks_joint_state(m, 0, qe, v, qj, qp, up);
    curve(m, q, v, -h, qe);
    ks_joint_state(m, 0, qe, v, qj, qm, um);
    double dq[7];
    for (int i = 0; i < nq; i++) dq[i] = (qp[i] - qm[i]) / (2 * h);
    double rate[6];
    if (t == KS_JOINT_SPHERICAL || t == KS_JOINT_FREE) {
      int o = t == KS_JOINT_FREE ? 3 : 0;
      for (int i = 0; i < o; i++) rate[i] = dq[i];
      double G[12];
      ks_quat_gmat(G, qj + o);
      for (int k = 0; k < 3; k++) {
        rate[o + k] = 0;
        for (int i = 0; i < 4; i++) rate[o + k] += 2 * G[4 * k + i] * dq[o + i];
      }
    } else {
      for (int i = 0; i < nu; i++) rate[i] = dq[i];
    }
    for (int i = 0; i < nu; i++) {
      double sc = 1 + fabs(uj[i]);
      worst[2] = fmax(worst[2], fabs(uj[i] - rate[i]) / sc);
      CHECK(fabs(uj[i] - rate[i]) < 1e-6 * sc, "%s rate %d: %.12g vs difference %.12g", type, i, uj[i], rate[i]);
      /* accelerations with v̇ = 0 (v, ω body constant along the curve) */
      double ad = (up[i] - um[i]) / (2 * h), as = 1 + fabs(aj[i]);
      worst[3] = fmax(worst[3], fabs(aj[i] - ad) / as);
      CHECK(fabs(aj[i] - ad) < 1e-6 * as, "%s accel %d: %.12g vs difference %.12g", type, i, aj[i], ad);
    }
    ks_model_free(&m);
    ks_scene_free(&s);
  }
}

/* Every joint type, with a body parent and with the ground as parent. */
static void test_rows(void) {
  static const char *types[] = {"revolute", "prismatic", "spherical", "universal", "cylindrical",
                                "planar", "fixed", "free", "distance"};
  double worst[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < sizeof types / sizeof types[0]; k++)
    for (int gp = 0; gp < 2; gp++) {
      check_joint(types[k], gp, 0, worst);
      check_rates(types[k], gp, worst);
    }
  check_joint("distance", 0, 1, worst);
  check_joint("distance", 1, 1, worst);
  printf("max relative error: J u %.2g, gamma %.2g, rates %.2g, accelerations %.2g\n", worst[0], worst[1],
         worst[2], worst[3]);
}

/* The coloured Newton matrix against dense column differences: same values
 * (1e-6 of the column scale: both are differences with the same step) and no
 * nonzero of the dense one outside the pattern. */
static void check_newton(const char *path, const char *label) {
  ks_sim_options o = tu_options(1e-6, 1e-8);
  tu_run r;
  if (tu_open(&r, path, 1, &o)) return;
  tu_advance(&r, 0.05);
  ks_maximal e;
  ks_newton_matrix nm;
  const ks_model *m = r.model;
  if (ks_maximal_init(&e, m) || ks_newton_matrix_init(&nm, &e)) { CHECK(0, "init"); return; }
  int64_t ny = e.ny;
  double *y = calloc((size_t)ny, sizeof(double)), *yp = calloc((size_t)ny, sizeof(double));
  double *F0 = malloc(sizeof(double) * (size_t)ny), *F1 = malloc(sizeof(double) * (size_t)ny);
  double *val = calloc((size_t)nm.A.nnz, sizeof(double));
  memcpy(y, ks_sim_q(r.sim), sizeof(double) * (size_t)m->nq);
  memcpy(y + e.off_v, ks_sim_v(r.sim), sizeof(double) * (size_t)m->nv);
  for (int64_t i = e.off_lam; i < ny; i++) y[i] = tu_rnd();     /* nonzero multipliers */
  for (int64_t i = 0; i < ny; i++) yp[i] = tu_rnd();
  double cj = 123.0;
  ks_maximal_residual(&e, 0.05, y, yp, F0);
  ks_newton_matrix_fill(&nm, &e, 0.05, cj, y, yp, F0, val);
  double worst = 0, outside = 0;
  for (int64_t c = 0; c < ny; c++) {
    double hc = 1e-7 * fmax(1.0, fabs(y[c]));
    double keep = y[c];
    y[c] = keep + hc;
    ks_maximal_residual(&e, 0.05, y, yp, F1);
    y[c] = keep;
    /* ∂F/∂ẏ column by its own difference */
    double keep_p = yp[c];
    yp[c] = keep_p + 1.0;
    double *F2 = malloc(sizeof(double) * (size_t)ny);
    ks_maximal_residual(&e, 0.05, y, yp, F2);
    yp[c] = keep_p;
    for (int64_t i = 0; i < ny; i++) {
      double d = (F1[i] - F0[i]) / hc + cj * (F2[i] - F0[i]);
      int64_t p = ks_csc_find(&nm.A, i, c);
      if (p < 0) {
        outside = fmax(outside, fabs(d));
      } else {
        double sc = 1 + fabs(d);
        worst = fmax(worst, fabs(val[p] - d) / sc);
      }
    }
    free(F2);
  }
  printf("%s: Newton matrix %lld x %lld, nnz %lld, %d colours: max relative difference %.2g, largest "
         "entry outside the pattern %.2g\n",
         label, (long long)ny, (long long)ny, (long long)nm.A.nnz, nm.ncolour, worst, outside);
  CHECK(worst < 1e-5, "%s: coloured and dense differ by %.3g", label, worst);
  CHECK(outside < 1e-6, "%s: nonzero %.3g outside the pattern", label, outside);
  free(y); free(yp); free(F0); free(F1); free(val);
  ks_newton_matrix_free(&nm);
  ks_maximal_free(&e);
  tu_close(&r);
}

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  if (!strcmp(argv[1], "rows")) {
    test_rows();
  } else if (!strcmp(argv[1], "newton") && argc == 3) {
    static const char *scenes[] = {"rhombic_linkage.json", "double_pendulum.json", "slider_crank.json",
                                   "four_bar.json"};
    for (size_t k = 0; k < sizeof scenes / sizeof scenes[0]; k++) {
      char path[4096];
      snprintf(path, sizeof path, "%s/%s", argv[2], scenes[k]);
      check_newton(path, scenes[k]);
    }
  } else {
    return 2;
  }
  return tu_result(argv[1]);
}
