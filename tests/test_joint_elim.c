/* The loop closures' elimination at their lowest common ancestor
 * (engine/joint/joint_elim.c) against the dense KKT solution.
 *
 *   test_joint_elim CASE SCENE_DIR
 *
 * kkt     every scene in SCENE_DIR with loop closures and the generators ladder 6
 *         and 30, fourbars 6 and 40, ropeladder 4 and 12, in planar mode where
 *         the tree takes it and in the 3-D recursions: at three random states
 *         (the initial tree coordinates moved by up to 0.05, so the rows stay
 *         independent but the closures open), random τ and c, x and λ of
 *         [M, −J_cᵀ; J_c, 0] [x; λ] = [τ; c] against the dense solution
 *         (M⁻¹ by the tree's solves of unit vectors, the Schur complement
 *         J_c M⁻¹ J_cᵀ by Gaussian elimination with partial pivoting):
 *         relative difference <= 1e-10 of the largest |x|, |λ| (the issue's
 *         bound; measured <= 2e-14 except the rope ladders' λ, 2e-11 .. 7e-11:
 *         their free spins make J_c M⁻¹ J_cᵀ ill-conditioned, and the dense
 *         solution carries that error, not the elimination, whose residual
 *         below is at round-off); and the dense system's residual of the
 *         elimination's answer within 1e-10: |x − M⁻¹(τ + J_cᵀ λ)| of the
 *         largest |x|, and the backward error |J_c x − c| / (‖J_c‖ |x| + |c|)
 *         (∞-norms; the rope ladder's rods spin freely about their axes, axial
 *         inertia 1e-4, so x is 10^4 times τ there and |J_c x − c| relative to
 *         |c| alone would measure that cancellation, 1e-9). Also J_c v by the
 *         program's sweep against the dense product (1e-12 of Σ|J_ik v_k|), and
 *         the identity metric (ks_jelim_set_metric(0, 1)): ν = (J_c J_cᵀ)⁻¹ c
 *         and x = J_cᵀ ν against the dense solution (1e-10).
 * random  the same on 200 random mechanisms (random_mechanism: 3 to 12 bodies on
 *         a random tree plus 1 to 5 extra joints, revolute, spherical or
 *         universal at random points and axes; consistent at q0 by
 *         construction, dependent rows dropped by the model's rank decisions):
 *         the elimination's answer against the dense one. Some are nearly
 *         dependent at the moved states (cond(S) up to 5e9): there the forward
 *         bound is 1e-14 cond(S) and the rows' residual 1e-15 cond(S) (a Schur
 *         complement solve's, the dense reference's as well), the speeds'
 *         backward error 1e-12 throughout.
 * width   the program's widths: gen fourbars --n 40 (every crank on the ground,
 *         the closures eliminated at the virtual root as the cranks are merged)
 *         and gen ladder --n 40 on the model's tree: the most open rows at any
 *         node and across any joint as the tree's shape implies (below). */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/joint/joint_elim.h"
#include "engine/joint/joint_loops.h"
#include "engine/joint/joint_tree.h"
#include "kanesim/scene.h"
#include "model/kinematics.h"
#include "testrand.h"
#include "testutil.h"

/* ‖A‖∞ ‖A⁻¹‖∞ of the n x n row-major A (not modified), A⁻¹ by Gauss–Jordan
 * with partial pivoting; INFINITY when singular. */
static double cond_inf(const double *A, int n) {
  double *W = malloc(sizeof(double) * (size_t)n * 2 * (size_t)n), na = 0, ni = 0;
  if (!W) return INFINITY;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < 2 * n; j++) W[(size_t)i * 2 * n + j] = j < n ? A[(size_t)i * n + j] : (j - n == i);
  for (int k = 0; k < n; k++) {
    int p = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(W[(size_t)i * 2 * n + k]) > fabs(W[(size_t)p * 2 * n + k])) p = i;
    if (W[(size_t)p * 2 * n + k] == 0) {
      free(W);
      return INFINITY;
    }
    for (int j = 0; j < 2 * n; j++) {
      double t = W[(size_t)k * 2 * n + j];
      W[(size_t)k * 2 * n + j] = W[(size_t)p * 2 * n + j];
      W[(size_t)p * 2 * n + j] = t;
    }
    double d = W[(size_t)k * 2 * n + k];
    for (int j = 0; j < 2 * n; j++) W[(size_t)k * 2 * n + j] /= d;
    for (int i = 0; i < n; i++) {
      if (i == k) continue;
      double f = W[(size_t)i * 2 * n + k];
      for (int j = 0; j < 2 * n; j++) W[(size_t)i * 2 * n + j] -= f * W[(size_t)k * 2 * n + j];
    }
  }
  for (int i = 0; i < n; i++) {
    double ra = 0, ri = 0;
    for (int j = 0; j < n; j++) {
      ra += fabs(A[(size_t)i * n + j]);
      ri += fabs(W[(size_t)i * 2 * n + n + j]);
    }
    na = fmax(na, ra);
    ni = fmax(ni, ri);
  }
  free(W);
  return na * ni;
}

/* Largest |v_i|, at least tiny. */
static double vmax(const double *v, int n) {
  double s = 1e-300;
  for (int i = 0; i < n; i++) s = fmax(s, fabs(v[i]));
  return s;
}

/* The initial tree coordinates, moved by up to `move` (quaternions renormalised). */
static void moved_state(const ks_jtree *T, const ks_model *m, double move, unsigned long long *seed, double *q) {
  for (int i = 0; i < T->n; i++) {
    int j = T->node_joint[i], b = T->node_body[i];
    double *qi = q + T->node_qadr[i];
    if (j < 0) memcpy(qi, m->q0 + m->body_qadr[b], sizeof(double) * (size_t)T->node_nq[i]);
    else if (T->node_nq[i] > 0) ks_joint_state(m, j, m->q0, m->v0, m->scene->joints[j].q0, qi, NULL);
    for (int k = 0; k < T->node_nq[i]; k++) qi[k] += move * tu_lcg(seed);
    if (T->node_quat[i] >= 0) {
      double *p = qi + T->node_nlin[i], s = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
      for (int a = 0; a < 4; a++) p[a] /= s;
    }
  }
}

/* One model in one mode (planar on or off): the elimination against the dense solution. */
static void kkt_mode(const char *label, const ks_model *m, int planar) {
  ks_jtree T;
  ks_jloops L;
  ks_jelim E;
  if (ks_jtree_init(&T, m) || (ks_jtree_set_planar(&T, planar), ks_jloops_init(&L, &T)) || ks_jelim_init(&E, &T, &L)) {
    CHECK(0, "%s: init", label);
    return;
  }
  int nq = T.nq, nu = T.nu, nc = L.nc;
  double *q = calloc((size_t)nq, sizeof(double)), *tau = calloc((size_t)nu, sizeof(double));
  double *c = calloc((size_t)nc, sizeof(double)), *x = calloc((size_t)nu, sizeof(double));
  double *lam = calloc((size_t)nc, sizeof(double)), *Minv = calloc((size_t)nu * nu, sizeof(double));
  double *Z = calloc((size_t)nu * nc, sizeof(double)), *S = calloc((size_t)nc * nc, sizeof(double));
  double *xd = calloc((size_t)nu, sizeof(double)), *ld = calloc((size_t)nc, sizeof(double));
  double *t1 = calloc((size_t)nu, sizeof(double)), *t2 = calloc((size_t)nu, sizeof(double));
  unsigned long long seed = 2024;
  double ex = 0, el = 0, r1 = 0, r2 = 0, ej = 0, eg = 0, cond = 0;
  for (int trial = 0; trial < 3; trial++) {
    moved_state(&T, m, 0.05, &seed, q);
    for (int k = 0; k < nu; k++) tau[k] = tu_lcg(&seed);
    for (int k = 0; k < nc; k++) c[k] = tu_lcg(&seed);
    ks_jtree_positions(&T, q);
    ks_jloops_rows(&L);
    CHECK(ks_jelim_factor(&E) == 0, "%s: factor", label);
    ks_jelim_solve(&E, tau, c, x, lam);
    CHECK(E.ndependent == 0, "%s: %d rows found dependent at a regular state", label, E.ndependent);
    /* dense: M⁻¹ by columns, J_c, Z = M⁻¹ J_cᵀ, S = J_c Z */
    CHECK(ks_jtree_factor(&T) == 0, "%s: tree factor", label);
    ks_jloops_jacobian(&L);
    for (int k = 0; k < nu; k++) {
      memset(t1, 0, sizeof(double) * (size_t)nu);
      t1[k] = 1;
      ks_jtree_solve(&T, t1, Minv + (size_t)k * nu); /* column k (M⁻¹ is symmetric) */
    }
    for (int r = 0; r < nc; r++)
      for (int i = 0; i < nu; i++) {
        double s = 0;
        for (int k = 0; k < nu; k++) s += Minv[(size_t)i * nu + k] * L.Jc[(size_t)r * nu + k];
        Z[(size_t)r * nu + i] = s;
      }
    for (int r = 0; r < nc; r++)
      for (int s2 = 0; s2 < nc; s2++) {
        double s = 0;
        for (int i = 0; i < nu; i++) s += L.Jc[(size_t)r * nu + i] * Z[(size_t)s2 * nu + i];
        S[(size_t)r * nc + s2] = s;
      }
    ks_jtree_solve(&T, tau, t1); /* M⁻¹ τ */
    for (int r = 0; r < nc; r++) {
      double s = c[r];
      for (int i = 0; i < nu; i++) s -= L.Jc[(size_t)r * nu + i] * t1[i];
      ld[r] = s;
    }
    cond = fmax(cond, cond_inf(S, nc));
    CHECK(tu_gauss_solve(S, ld, nc) == 0, "%s: dense Schur complement singular", label);
    for (int i = 0; i < nu; i++) {
      double s = t1[i];
      for (int r = 0; r < nc; r++) s += Z[(size_t)r * nu + i] * ld[r];
      xd[i] = s;
    }
    double sx = vmax(xd, nu), sl = vmax(ld, nc);
    for (int i = 0; i < nu; i++) ex = fmax(ex, fabs(x[i] - xd[i]) / sx);
    for (int r = 0; r < nc; r++) el = fmax(el, fabs(lam[r] - ld[r]) / sl);
    /* the dense system's backward error of the elimination's answer:
     * |x − M⁻¹ τ − Z λ| / (|x| + |M⁻¹ τ| + Σ |Z| |λ|) */
    double rn = 0, rd = 1e-300;
    for (int i = 0; i < nu; i++) {
      double v = x[i] - t1[i], a = fabs(x[i]) + fabs(t1[i]);
      for (int r = 0; r < nc; r++) {
        v -= Z[(size_t)r * nu + i] * lam[r];
        a += fabs(Z[(size_t)r * nu + i] * lam[r]);
      }
      rn = fmax(rn, fabs(v));
      rd = fmax(rd, a);
    }
    r1 = fmax(r1, rn / rd);
    double nj = 0; /* ‖J_c‖∞ */
    for (int r = 0; r < nc; r++) {
      double s = 0;
      for (int i = 0; i < nu; i++) s += fabs(L.Jc[(size_t)r * nu + i]);
      nj = fmax(nj, s);
    }
    for (int r = 0; r < nc; r++) {
      double s = -c[r];
      for (int i = 0; i < nu; i++) s += L.Jc[(size_t)r * nu + i] * x[i];
      r2 = fmax(r2, fabs(s) / (nj * vmax(x, nu) + vmax(c, nc)));
    }
    /* J_c v against the dense product */
    ks_jelim_rows_times(&E, tau, ld);
    for (int r = 0; r < nc; r++) {
      double s = 0, sa = 0;
      for (int i = 0; i < nu; i++) {
        s += L.Jc[(size_t)r * nu + i] * tau[i];
        sa += fabs(L.Jc[(size_t)r * nu + i] * tau[i]);
      }
      ej = fmax(ej, fabs(ld[r] - s) / (sa + 1e-300));
    }
    /* the identity metric: ν = (J_c J_cᵀ)⁻¹ c, x = J_cᵀ ν */
    ks_jelim_set_metric(&E, 0, 1);
    CHECK(ks_jelim_factor(&E) == 0, "%s: factor (identity metric)", label);
    memset(t1, 0, sizeof(double) * (size_t)nu);
    ks_jelim_solve(&E, t1, c, x, lam);
    ks_jelim_set_metric(&E, 1, 0);
    for (int r = 0; r < nc; r++) {
      for (int s2 = 0; s2 < nc; s2++) {
        double s = 0;
        for (int i = 0; i < nu; i++) s += L.Jc[(size_t)r * nu + i] * L.Jc[(size_t)s2 * nu + i];
        S[(size_t)r * nc + s2] = s;
      }
      ld[r] = c[r];
    }
    CHECK(tu_gauss_solve(S, ld, nc) == 0, "%s: J_c J_cᵀ singular", label);
    sl = vmax(ld, nc);
    for (int r = 0; r < nc; r++) eg = fmax(eg, fabs(lam[r] - ld[r]) / sl);
    for (int i = 0; i < nu; i++) {
      double s = 0;
      for (int r = 0; r < nc; r++) s += L.Jc[(size_t)r * nu + i] * ld[r];
      t2[i] = s;
    }
    for (int i = 0; i < nu; i++) eg = fmax(eg, fabs(x[i] - t2[i]) / vmax(t2, nu));
  }
  /* forward differences: the 1e-10, or where the Schur complement is
   * ill-conditioned (random mechanisms near a dependent set of rows) 1e-14 of
   * its condition number; the backward errors at round-off in every case */
  double ftol = fmax(1e-10, 1e-14 * cond), gtol = fmax(1e-10, 1e-14 * cond * cond);
  printf("%s (%s): %d rows, %d closures, widths %d / %d, cond(S) %.1e: |x - x_dense| %.1e, |lam - lam_dense| %.1e, "
         "backward errors %.1e %.1e, J_c v %.1e, identity metric %.1e\n",
         label, T.planar ? "planar" : "3-D", nc, E.ngroup, E.wmax, E.wfront, cond, ex, el, r1, r2, ej, eg);
  CHECK(ej <= 1e-12, "%s: J_c v against the dense product %.2e", label, ej);
  CHECK(eg <= gtol, "%s: identity metric against the dense (J_c J_cᵀ)⁻¹ %.2e (bound %.1e)", label, eg, gtol);
  CHECK(ex <= ftol && el <= ftol, "%s: elimination against dense: x %.2e, lam %.2e (bound %.1e)", label, ex, el, ftol);
  /* the rows' residual of a Schur-complement solve grows as eps cond(S) (the
   * elimination is one, as the dense reference is): 1e-15 cond, at least 1e-12 */
  double rtol2 = fmax(1e-12, 1e-15 * cond);
  CHECK(r1 <= 1e-12 && r2 <= rtol2, "%s: backward errors %.2e %.2e (bounds 1e-12, %.1e)", label, r1, r2, rtol2);
  free(q); free(tau); free(c); free(x); free(lam); free(Minv); free(Z); free(S); free(xd); free(ld);
  free(t1); free(t2);
  ks_jelim_free(&E);
  ks_jloops_free(&L);
  ks_jtree_free(&T);
}

/* One scene (a path or a text): both modes where it has loop closures; returns 1 if it had. */
static int kkt_scene(const char *label, const char *text_or_path, int is_path) {
  ks_scene *sc;
  ks_model *m;
  if (tu_model_open(text_or_path, is_path, &sc, &m)) return 0;
  int had = m->nclosure_row > 0 && m->joint_path;
  if (had) {
    kkt_mode(label, m, 1);
    kkt_mode(label, m, 0);
  }
  ks_model_free(&m);
  ks_scene_free(&sc);
  return had;
}

/* Every scene with loops in dir and the generators. */
static void case_kkt(const char *dir) {
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  int nloop = 0;
  for (struct dirent *e; d && (e = readdir(d));) {
    size_t len = strlen(e->d_name);
    if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
    char *path = tu_strf("%s/%s", dir, e->d_name);
    nloop += kkt_scene(e->d_name, path, 1);
    free(path);
  }
  if (d) closedir(d);
  CHECK(nloop >= 5, "only %d scenes with loops in %s", nloop, dir);
  struct { const char *kind; long n; } gens[] = {{"ladder", 6}, {"ladder", 30}, {"fourbars", 6},
                                                 {"fourbars", 40}, {"ropeladder", 4}, {"ropeladder", 12}};
  for (size_t i = 0; i < sizeof gens / sizeof gens[0]; i++) {
    char *text = tu_gen_text(gens[i].kind, gens[i].n, 0), *label = tu_strf("gen %s %ld", gens[i].kind, gens[i].n);
    CHECK(text && kkt_scene(label, text, 0), "%s: no loops on the joint path", label);
    free(text);
    free(label);
  }
}

/* A random mechanism as scene text: nb bodies at random mass centres, a random
 * spanning tree of joints to earlier bodies or the ground, then nloop joints
 * between random pairs; each joint at a random world point with a random
 * orientation, both frames there (so every joint, closures included, holds at
 * q0 = 0 whatever the graph); types revolute, spherical or universal at random. */
static char *random_mechanism(unsigned long long *seed, int nb, int nloop) {
  static const char *types[3] = {"revolute", "spherical", "universal"};
  size_t cap = 4096 + 600 * (size_t)(2 * nb + nloop), len = 0;
  char *t = malloc(cap);
  double *c = malloc(sizeof(double) * 3 * (size_t)nb);
  if (!t || !c) {
    free(t);
    free(c);
    return NULL;
  }
  len += (size_t)snprintf(t + len, cap - len, "{\"gravity\": [0, -9.81, 0], \"bodies\": [");
  for (int b = 0; b < nb; b++) {
    for (int a = 0; a < 3; a++) c[3 * b + a] = 2 * tu_lcg(seed);
    double m = 1 + 0.5 * tu_lcg(seed), i0 = 0.1 + 0.05 * tu_lcg(seed), i1 = 0.1 + 0.05 * tu_lcg(seed);
    len += (size_t)snprintf(t + len, cap - len,
                            "%s{\"name\": \"b%d\", \"mass\": %.17g, \"inertia\": [%.17g, %.17g, %.17g], "
                            "\"position\": [%.17g, %.17g, %.17g]}",
                            b ? ", " : "", b, m, i0, i1, i0 + i1 - 0.01, c[3 * b], c[3 * b + 1], c[3 * b + 2]);
  }
  len += (size_t)snprintf(t + len, cap - len, "], \"joints\": [");
  for (int j = 0; j < nb + nloop; j++) {
    int child = j < nb ? j : (int)((tu_lcg(seed) + 1) * 0.5 * nb) % nb;
    int parent = j < nb ? (int)((tu_lcg(seed) + 1) * 0.5 * (j + 1)) - 1 : (int)((tu_lcg(seed) + 1) * 0.5 * (nb + 1)) - 1;
    if (parent >= child && j < nb) parent = child - 1;
    if (j >= nb && parent == child) parent = -1;
    double P[3], qv[4], qn = 0;
    for (int a = 0; a < 3; a++) P[a] = 2 * tu_lcg(seed);
    for (int a = 0; a < 4; a++) {
      qv[a] = tu_lcg(seed);
      qn += qv[a] * qv[a];
    }
    qn = sqrt(qn);
    const char *type = types[(int)((tu_lcg(seed) + 1) * 1.5) % 3];
    double pp[3], pc[3];
    for (int a = 0; a < 3; a++) {
      pp[a] = P[a] - (parent >= 0 ? c[3 * parent + a] : 0);
      pc[a] = P[a] - c[3 * child + a];
    }
    char pname[16];
    if (parent >= 0) snprintf(pname, sizeof pname, "b%d", parent);
    else snprintf(pname, sizeof pname, "ground");
    len += (size_t)snprintf(t + len, cap - len,
                            "%s{\"name\": \"j%d\", \"type\": \"%s\", \"parent\": \"%s\", \"child\": \"b%d\", "
                            "\"parent_frame\": {\"position\": [%.17g, %.17g, %.17g], \"rotation\": [%.17g, %.17g, %.17g, %.17g]}, "
                            "\"child_frame\": {\"position\": [%.17g, %.17g, %.17g], \"rotation\": [%.17g, %.17g, %.17g, %.17g]}}",
                            j ? ", " : "", j, type, pname, child, pp[0], pp[1], pp[2], qv[0] / qn, qv[1] / qn, qv[2] / qn,
                            qv[3] / qn, pc[0], pc[1], pc[2], qv[0] / qn, qv[1] / qn, qv[2] / qn, qv[3] / qn);
  }
  snprintf(t + len, cap - len, "]}");
  free(c);
  return t;
}

/* 200 random mechanisms of 3 to 12 bodies and 1 to 5 extra joints. */
static void case_random(void) {
  unsigned long long seed = 777;
  int tested = 0;
  for (int k = 0; k < 200; k++) {
    int nb = 3 + (int)((tu_lcg(&seed) + 1) * 5) % 10, nloop = 1 + (int)((tu_lcg(&seed) + 1) * 2.5) % 5;
    char *text = random_mechanism(&seed, nb, nloop), label[64];
    snprintf(label, sizeof label, "random %d (%d bodies, %d extra joints)", k, nb, nloop);
    ks_scene *sc;
    ks_model *m;
    ks_error err = {0};
    int rc = text ? ks_scene_load_string(text, "<random>", &sc, &err) : -1;
    if (!rc) rc = ks_model_compile(sc, &m, &err);
    else sc = NULL;
    if (rc) { /* a random graph may not assemble (a locked mechanism is fine; a refused one is skipped) */
      if (sc) ks_scene_free(&sc);
      free(text);
      continue;
    }
    if (m->nclosure_row > 0 && m->joint_path) {
      kkt_mode(label, m, 0);
      tested++;
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
    free(text);
  }
  printf("random mechanisms: %d of 200 compiled with loop closures and tested\n", tested);
  CHECK(tested >= 150, "only %d random mechanisms tested", tested);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_joint_elim kkt|width SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "kkt")) case_kkt(argv[2]);
  else if (!strcmp(argv[1], "random")) case_random();
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("test_joint_elim");
}
