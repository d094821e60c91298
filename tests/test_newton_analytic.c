/* The analytic Newton matrix (newton_analytic.c) against dense central
 * differences of the GGL residual, every entry of the pattern, on random
 * states: every joint type (body-body and ground-body), particles on distance
 * links, springs with damping and joint torques, the shipped scenes and a
 * generated chain. The dense columns also check that the pattern holds every
 * nonzero. `timing` compares the time per Jacobian with the coloured
 * differences (not a ctest: it measures, it does not check).
 *
 *   test_newton_analytic joints | scenes SCENE_DIR | timing SCENE_DIR */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <dirent.h>
#include <stdarg.h>
#include <time.h>

#include "model/maximal.h"
#include "engine/maximal/newton_analytic.h"
#include "engine/maximal/newton_matrix.h"
#include "base/spatial.h"
#include "testrand.h"

/* Append printf-style text to buf (size n) at *k. */
static void cat(char *buf, size_t n, size_t *k, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int w = *k < n ? vsnprintf(buf + *k, n - *k, fmt, ap) : 0;
  va_end(ap);
  if (w > 0) *k += (size_t)w;
}

/* Append a random 3-vector scaled by s as a JSON array. */
static void cat_vec(char *buf, size_t n, size_t *k, double s) {
  cat(buf, n, k, "[%.17g,%.17g,%.17g]", s * tu_rnd(), s * tu_rnd(), s * tu_rnd());
}

/* Append a random unit quaternion as a JSON array. */
static void cat_quat(char *buf, size_t n, size_t *k) {
  double q[4];
  tu_rnd_quat(q);
  cat(buf, n, k, "[%.17g,%.17g,%.17g,%.17g]", q[0], q[1], q[2], q[3]);
}

/* One joint of a type between body A (or the ground) and body B, random
 * frames; with forces: a damped spring A-B, a damped spring ground-B, and a
 * joint torque (force) on the joint when it has coordinates. */
static void joint_scene(char *buf, size_t n, const char *type, int ground_parent, int particleA,
                        int particleB, int forces) {
  size_t k = 0;
  cat(buf, n, &k, "{\"gravity\":[0,-9.81,0],\"bodies\":[");
  cat(buf, n, &k, "{\"name\":\"A\",\"mass\":2,\"inertia\":%s,\"position\":",
      particleA ? "[0,0,0]" : "[0.2,0.3,0.4,0.01,0.02,-0.015]");
  cat_vec(buf, n, &k, 1.0);
  if (!particleA) {
    cat(buf, n, &k, ",\"rotation\":");
    cat_quat(buf, n, &k);
  }
  cat(buf, n, &k, "},{\"name\":\"B\",\"mass\":1.5,\"inertia\":%s,\"position\":",
      particleB ? "[0,0,0]" : "[0.3,0.4,0.5,0.01,-0.02,0.03]");
  cat_vec(buf, n, &k, 1.0);
  if (!particleB) {
    cat(buf, n, &k, ",\"rotation\":");
    cat_quat(buf, n, &k);
  }
  int pa = !ground_parent && particleA;
  cat(buf, n, &k, "}],\"joints\":[{\"name\":\"j\",\"type\":\"%s\",\"parent\":\"%s\",\"child\":\"B\","
      "\"parent_frame\":{\"position\":", type, ground_parent ? "ground" : "A");
  cat_vec(buf, n, &k, 0.3);
  if (!pa) {
    cat(buf, n, &k, ",\"rotation\":");
    cat_quat(buf, n, &k);
  }
  cat(buf, n, &k, "},\"child_frame\":{\"position\":");
  cat_vec(buf, n, &k, 0.4);
  if (!particleB) {
    cat(buf, n, &k, ",\"rotation\":");
    cat_quat(buf, n, &k);
  }
  cat(buf, n, &k, "}}]");
  if (forces) {
    cat(buf, n, &k, ",\"forces\":[{\"type\":\"spring\",\"body1\":\"A\",\"point1\":");
    cat_vec(buf, n, &k, 0.3);
    cat(buf, n, &k, ",\"body2\":\"B\",\"point2\":");
    cat_vec(buf, n, &k, 0.3);
    cat(buf, n, &k, ",\"stiffness\":40,\"damping\":2.5,\"rest_length\":0.3},"
        "{\"type\":\"spring\",\"body1\":\"ground\",\"point1\":");
    cat_vec(buf, n, &k, 1.0);
    cat(buf, n, &k, ",\"body2\":\"B\",\"point2\":");
    cat_vec(buf, n, &k, 0.3);
    cat(buf, n, &k, ",\"stiffness\":25,\"damping\":1.5,\"rest_length\":0.2}");
    ks_joint_type t;
    if (!ks_joint_type_from_name(type, &t) && ks_joint_type_nq(t) > 0)
      cat(buf, n, &k, ",{\"type\":\"joint_torque\",\"joint\":\"j\",\"value\":%.17g}", 2 * tu_rnd());
    cat(buf, n, &k, "]");
  }
  cat(buf, n, &k, "}");
}

/* A random state: poses (quaternion norms 1, or in [0.8, 1.2] when off_unit),
 * speeds, multipliers and ẏ in [-2, 2]. */
static void random_state(const ks_maximal *e, int off_unit, double *y, double *yp) {
  const ks_model *m = e->m;
  for (int64_t i = 0; i < e->ny; i++) {
    y[i] = 2 * tu_rnd();
    yp[i] = 2 * tu_rnd();
  }
  for (int b = 0; b < m->nbody; b++) {
    double *r = y + m->body_qadr[b];
    for (int i = 0; i < 3; i++) r[i] = tu_rnd();
    if (m->body_particle[b]) continue;
    tu_rnd_quat(r + 3);
    double s = off_unit ? 1 + 0.2 * tu_rnd() : 1.0;
    for (int i = 0; i < 4; i++) r[3 + i] *= s;
  }
}

/* Largest errors of one comparison. */
typedef struct {
  double worst;       /* max |A − D| / max(1, |D|) over the pattern (NaN propagates) */
  double worst_clean; /* the same over the entries within ENTRY_TOL */
  double worst_noisy; /* the same over those accepted only through the round-off allowance */
  double outside;     /* max |D| outside the pattern */
  int64_t bad;        /* entries over the tolerance */
  int64_t bad_outside; /* entries outside the pattern over the tolerance */
  int64_t noisy;      /* entries over ENTRY_TOL but within the round-off allowance of their row */
} cmp_result;

/* The oracle: central differences with steps h = 1e-6 and 2h, combined by
 * Richardson extrapolation (4 D_h − D_2h)/3, which cancels the h² term of the
 * truncation error. Without it the stiff springs of the flyball governor
 * (k = 8e5 N/m: ∂³F/∂q³ ~ k/L² ~ 1e7) leave h²/6 |∂³F| ~ 3e-6 in plain
 * central differences. What remains is O(h⁴) (negligible) and round-off,
 * ≈ 1.5 eps |F_i| / h ≈ 3e-10 |F_i|.
 *
 * Entry tolerance, relative to max(1, |entry|): 1e-6. The oracle is good
 * to ~1e-8 in the unit-scale scenes (|F_i| ≲ 50), while a wrong or missing
 * analytic term is of the size of the multipliers, speeds or stiffness that
 * weight it (O(0.1..1e5)): 1e-6 sits two decades above the oracle's noise and
 * five below any real error. In a stiff scene the force rows have |F_i| up
 * to ~1e5 and there the differences are only good to ~eps |F_i| / h ~ 2e-5
 * absolute, so each entry is also allowed ROUNDOFF_SAFETY times that bound of
 * its row (|F_i| the largest of the column's evaluations; the ẏ difference
 * adds eps |F_i| c_j). The allowance is < 1e-7 in the unit-scale scenes. */
#define ENTRY_TOL 1e-6
#define ROUNDOFF_SAFETY 10.0

/* Compare val (the analytic matrix at (t, y, yp, cj)) with dense differences:
 * columns of y as above, columns of ẏ with step 1 (F is linear in ẏ: that
 * difference is exact up to round-off). */
static void compare(const ks_newton_matrix *nm, ks_maximal *e, double t, double cj, const double *y,
                    const double *yp, const double *val, cmp_result *res) {
  int64_t ny = e->ny;
  const double h = 1e-6, eps = 2.220446049250313e-16;
  double *yy = malloc(sizeof(double) * (size_t)ny), *yyp = malloc(sizeof(double) * (size_t)ny);
  double *Fp = malloc(sizeof(double) * (size_t)ny), *Fm = malloc(sizeof(double) * (size_t)ny);
  double *Fp2 = malloc(sizeof(double) * (size_t)ny), *Fm2 = malloc(sizeof(double) * (size_t)ny);
  double *Gp = malloc(sizeof(double) * (size_t)ny), *Gm = malloc(sizeof(double) * (size_t)ny);
  memcpy(yy, y, sizeof(double) * (size_t)ny);
  memcpy(yyp, yp, sizeof(double) * (size_t)ny);
  memset(res, 0, sizeof *res);
  for (int64_t c = 0; c < ny; c++) {
    yy[c] = y[c] + h;
    ks_maximal_residual(e, t, yy, yp, Fp);
    yy[c] = y[c] - h;
    ks_maximal_residual(e, t, yy, yp, Fm);
    yy[c] = y[c] + 2 * h;
    ks_maximal_residual(e, t, yy, yp, Fp2);
    yy[c] = y[c] - 2 * h;
    ks_maximal_residual(e, t, yy, yp, Fm2);
    yy[c] = y[c];
    yyp[c] = yp[c] + 1;
    ks_maximal_residual(e, t, y, yyp, Gp);
    yyp[c] = yp[c] - 1;
    ks_maximal_residual(e, t, y, yyp, Gm);
    yyp[c] = yp[c];
    for (int64_t i = 0; i < ny; i++) {
      double dh = (Fp[i] - Fm[i]) / (2 * h), d2h = (Fp2[i] - Fm2[i]) / (4 * h);
      double d = (4 * dh - d2h) / 3 + cj * (Gp[i] - Gm[i]) / 2;
      double fmag = fmax(fmax(fmax(fabs(Fp[i]), fabs(Fm[i])), fmax(fabs(Fp2[i]), fabs(Fm2[i]))),
                         fmax(fabs(Gp[i]), fabs(Gm[i])));
      double noise = ROUNDOFF_SAFETY * eps * fmag * (1.5 / h + cj);
      int64_t p = ks_csc_find(&nm->A, i, c);
      if (p < 0) { /* the pattern must hold every nonzero */
        if (!(fabs(d) <= res->outside)) res->outside = fabs(d);
        if (!(fabs(d) < ENTRY_TOL + noise)) res->bad_outside++;
        continue;
      }
      double dev = fabs(val[p] - d), err = dev / fmax(1.0, fabs(d));
      if (!(err <= res->worst)) res->worst = err;
      if (!(dev < ENTRY_TOL * fmax(1.0, fabs(d)) + noise)) {
        if (res->bad < 5)
          fprintf(stderr, "  entry (%lld, %lld): analytic %.12g, differences %.12g\n", (long long)i,
                  (long long)c, val[p], d);
        res->bad++;
      } else if (!(err < ENTRY_TOL)) {
        res->noisy++;
        if (!(err <= res->worst_noisy)) res->worst_noisy = err;
      } else if (!(err <= res->worst_clean)) {
        res->worst_clean = err;
      }
    }
  }
  free(yy); free(yyp); free(Fp); free(Fm); free(Fp2); free(Fm2); free(Gp); free(Gm);
}

/* Compile a scene (text or file); all rows active when all_rows. NULL on failure (recorded). */
static ks_model *compile(const char *text_or_path, int is_path, int all_rows, ks_scene **s) {
  ks_model *m = NULL;
  ks_error err = {0};
  int rc = is_path ? ks_scene_load_file(text_or_path, s, &err) : ks_scene_load_string(text_or_path, "<na>", s, &err);
  if (!rc) rc = ks_model_compile(*s, &m, &err);
  if (rc) {
    CHECK(0, "%s", err.text);
    ks_scene_free(s);
    return NULL;
  }
  if (all_rows) { /* every row evaluated, as in test_jacobians */
    for (int r = 0; r < m->nrow; r++) m->row_active[r] = m->active_row[r] = r;
    m->nrow_active = m->nrow;
  }
  return m;
}

/* ntrial random states of model m (state 0 from q0, v0 when from_q0): every
 * entry of the analytic matrix against dense differences. Returns the largest error. */
static double check_model(const ks_model *m, const char *label, int ntrial, int from_q0) {
  ks_maximal e;
  ks_newton_matrix nm;
  if (ks_maximal_init(&e, m) || ks_newton_matrix_init(&nm, &e)) {
    CHECK(0, "%s: init", label);
    return INFINITY;
  }
  int64_t ny = e.ny;
  double *y = malloc(sizeof(double) * (size_t)ny), *yp = malloc(sizeof(double) * (size_t)ny);
  double *val = malloc(sizeof(double) * (size_t)nm.A.nnz);
  double worst = 0, outside = 0, worst_noisy = 0, worst_clean = 0;
  int64_t noisy = 0;
  for (int trial = 0; trial < ntrial; trial++) {
    random_state(&e, trial % 2, y, yp);
    if (from_q0) { /* around the consistent start: q0, v0 (perturbed after the first) */
      memcpy(y, m->q0, sizeof(double) * (size_t)m->nq);
      memcpy(y + e.off_v, m->v0, sizeof(double) * (size_t)m->nv);
      if (trial)
        for (int64_t i = 0; i < e.off_lam; i++) y[i] += 0.05 * tu_rnd();
    }
    /* from the fifth trial on, one row switched off as the rank monitor does near a rank change */
    for (int a = 0; a < m->nrow_active; a++) e.row_on[a] = 1;
    if (trial >= 4 && m->nrow_active > 1) e.row_on[(7 * trial) % m->nrow_active] = 0;
    double cj = pow(10.0, 4 * (0.5 + 0.5 * tu_rnd())); /* 1 .. 1e4 */
    for (int64_t p = 0; p < nm.A.nnz; p++) val[p] = NAN; /* every entry must be written */
    ks_newton_matrix_fill_analytic(&nm, &e, 0.1, cj, y, yp, val);
    cmp_result r;
    compare(&nm, &e, 0.1, cj, y, yp, val, &r);
    CHECK(r.bad == 0, "%s trial %d: %lld entries off by up to %.3g (relative)", label, trial,
          (long long)r.bad, r.worst);
    CHECK(r.bad_outside == 0, "%s trial %d: nonzero %.3g outside the pattern", label, trial, r.outside);
    if (!(r.worst <= worst)) worst = r.worst;
    if (!(r.worst_clean <= worst_clean)) worst_clean = r.worst_clean;
    if (!(r.worst_noisy <= worst_noisy)) worst_noisy = r.worst_noisy;
    if (r.outside > outside) outside = r.outside;
    noisy += r.noisy;
  }
  printf("%-34s ny %4lld nnz %6lld: max relative error %.2g, outside the pattern %.2g", label,
         (long long)ny, (long long)nm.A.nnz, worst, outside);
  if (noisy)
    printf(" (%lld entries within their row's round-off allowance, up to %.2g; all others %.2g)",
           (long long)noisy, worst_noisy, worst_clean);
  printf("\n");
  free(y); free(yp); free(val);
  ks_newton_matrix_free(&nm);
  ks_maximal_free(&e);
  return worst;
}

/* The comparison itself can fail: one entry moved by 1e-5 of its size must be reported. */
static void check_oracle_sensitive(void) {
  char json[8192];
  joint_scene(json, sizeof json, "revolute", 0, 0, 0, 1);
  ks_scene *s = NULL;
  ks_model *m = compile(json, 0, 1, &s);
  if (!m) return;
  ks_maximal e;
  ks_newton_matrix nm;
  if (ks_maximal_init(&e, m) || ks_newton_matrix_init(&nm, &e)) { CHECK(0, "init"); return; }
  double *y = malloc(sizeof(double) * (size_t)e.ny), *yp = malloc(sizeof(double) * (size_t)e.ny);
  double *val = malloc(sizeof(double) * (size_t)nm.A.nnz);
  random_state(&e, 0, y, yp);
  ks_newton_matrix_fill_analytic(&nm, &e, 0.1, 50.0, y, yp, val);
  int64_t p = nm.A.nnz / 3;
  val[p] += 1e-5 * fmax(1.0, fabs(val[p]));
  cmp_result r;
  fprintf(stderr, "(one deliberately wrong entry follows)\n");
  compare(&nm, &e, 0.1, 50.0, y, yp, val, &r);
  CHECK(r.bad == 1, "a wrong entry went unnoticed (%lld reported)", (long long)r.bad);
  printf("oracle check: one entry off by 1e-5 reported (%lld bad, relative error %.2g)\n",
         (long long)r.bad, r.worst);
  free(y); free(yp); free(val);
  ks_newton_matrix_free(&nm);
  ks_maximal_free(&e);
  ks_model_free(&m);
  ks_scene_free(&s);
}

/* Every joint type, body-body and ground-body, with springs and a joint torque;
 * particles on distance links; each also without forces. */
static void test_joints(void) {
  static const char *types[] = {"revolute", "prismatic", "spherical", "universal", "cylindrical",
                                "planar", "fixed", "free", "distance"};
  struct { const char *type; int gp, pa, pb; } cases[32];
  int nc = 0;
  for (size_t k = 0; k < sizeof types / sizeof types[0]; k++)
    for (int gp = 0; gp < 2; gp++) {
      cases[nc].type = types[k]; cases[nc].gp = gp; cases[nc].pa = 0; cases[nc].pb = 0; nc++;
    }
  cases[nc].type = "distance"; cases[nc].gp = 0; cases[nc].pa = 0; cases[nc].pb = 1; nc++;
  cases[nc].type = "distance"; cases[nc].gp = 1; cases[nc].pa = 0; cases[nc].pb = 1; nc++;
  cases[nc].type = "distance"; cases[nc].gp = 0; cases[nc].pa = 1; cases[nc].pb = 1; nc++;
  double worst = 0;
  for (int c = 0; c < nc; c++) {
    for (int forces = 1; forces >= 0; forces--) {
      char json[8192], label[96];
      joint_scene(json, sizeof json, cases[c].type, cases[c].gp, cases[c].pa, cases[c].pb, forces);
      snprintf(label, sizeof label, "%s %s%s%s%s", cases[c].type, cases[c].gp ? "ground-" : "A-",
               cases[c].pb ? "particle" : "B", cases[c].pa ? " (A particle)" : "",
               forces ? " +springs,torque" : "");
      ks_scene *s = NULL;
      ks_model *m = compile(json, 0, 1, &s);
      if (!m) continue;
      double w = check_model(m, label, 8, 0);
      if (!(w <= worst)) worst = w;
      ks_model_free(&m);
      ks_scene_free(&s);
    }
  }
  printf("joints: max relative error %.2g (tolerance %.0g)\n", worst, ENTRY_TOL);
  check_oracle_sensitive();
}

/* Name order for the scene files. */
static int cmp_names(const void *a, const void *b) { return strcmp((const char *)a, (const char *)b); }

/* The *.json files of dir into names (at most max), sorted; returns how many. */
static int scene_files(const char *dir, char names[][256], int max) {
  DIR *d = opendir(dir);
  int n = 0;
  if (!d) return 0;
  struct dirent *de;
  while ((de = readdir(d)) && n < max) {
    size_t l = strlen(de->d_name);
    if (l > 5 && l < 256 && !strcmp(de->d_name + l - 5, ".json")) snprintf(names[n++], 256, "%s", de->d_name);
  }
  closedir(d);
  qsort(names, (size_t)n, sizeof names[0], cmp_names);
  return n;
}

/* The shipped scenes (their own active rows) and a generated chain. */
static void test_scenes(const char *dir) {
  static char names[64][256];
  int n = scene_files(dir, names, 64);
  CHECK(n >= 4, "only %d scenes in %s", n, dir);
  double worst = 0;
  for (int i = 0; i < n; i++) {
    char path[4096];
    if (snprintf(path, sizeof path, "%s/%s", dir, names[i]) >= (int)sizeof path) continue;
    ks_scene *s = NULL;
    ks_model *m = compile(path, 1, 0, &s);
    if (!m) continue;
    double w = check_model(m, names[i], 6, 1);
    if (!(w <= worst)) worst = w;
    ks_model_free(&m);
    ks_scene_free(&s);
  }
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  if (ks_gen_chain_scene(6, &s, &err) || ks_model_compile(s, &m, &err)) {
    CHECK(0, "gen chain: %s", err.text);
  } else {
    double w = check_model(m, "gen chain --n 6", 4, 1);
    if (!(w <= worst)) worst = w;
  }
  ks_model_free(&m);
  ks_scene_free(&s);
  printf("scenes: max relative error %.2g (tolerance %.0g, plus the round-off allowance of stiff rows)\n", worst,
         ENTRY_TOL);
}

/* Seconds of this process's CPU time (other processes on the machine do not count). */
static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Time per Jacobian of both fills on model m (CPU time, fastest of 15
 * batches of each), one machine-readable line. */
static void time_model(const ks_model *m, const char *label) {
  ks_maximal e;
  ks_newton_matrix nm;
  if (ks_maximal_init(&e, m) || ks_newton_matrix_init(&nm, &e)) { CHECK(0, "init"); return; }
  int64_t ny = e.ny;
  double *y = calloc((size_t)ny, sizeof(double)), *yp = calloc((size_t)ny, sizeof(double));
  double *F0 = malloc(sizeof(double) * (size_t)ny);
  double *vfd = malloc(sizeof(double) * (size_t)nm.A.nnz), *van = malloc(sizeof(double) * (size_t)nm.A.nnz);
  memcpy(y, m->q0, sizeof(double) * (size_t)m->nq);
  memcpy(y + e.off_v, m->v0, sizeof(double) * (size_t)m->nv);
  for (int64_t i = e.off_lam; i < ny; i++) y[i] = tu_rnd();
  for (int64_t i = 0; i < ny; i++) yp[i] = tu_rnd();
  double cj = 1e3;
  ks_maximal_residual(&e, 0, y, yp, F0); /* IDA hands the residual to the callback */
  /* batches of each fill in turn (the same machine load for both), the
   * fastest batch of each counts: the least disturbed by other processes */
  double t_fd = INFINITY, t_an = INFINITY, t0 = now();
  ks_newton_matrix_fill(&nm, &e, 0, cj, y, yp, F0, vfd);
  int batch = (int)fmax(1.0, 0.01 / fmax(now() - t0, 1e-9)); /* ~10 ms of differences */
  for (int round = 0; round < 15; round++) {
    t0 = now();
    for (int k = 0; k < batch; k++) ks_newton_matrix_fill(&nm, &e, 0, cj, y, yp, F0, vfd);
    double t1 = now();
    for (int k = 0; k < batch; k++) ks_newton_matrix_fill_analytic(&nm, &e, 0, cj, y, yp, van);
    double t2 = now();
    t_fd = fmin(t_fd, (t1 - t0) / batch);
    t_an = fmin(t_an, (t2 - t1) / batch);
  }
  double diff = 0;
  for (int64_t p = 0; p < nm.A.nnz; p++) diff = fmax(diff, fabs(vfd[p] - van[p]) / fmax(1.0, fabs(van[p])));
  printf("newton_fill scene=\"%s\" ny=%lld nnz=%lld colours=%d fd_us=%.2f analytic_us=%.2f speedup=%.2f "
         "max_rel_diff=%.2g\n",
         label, (long long)ny, (long long)nm.A.nnz, nm.ncolour, 1e6 * t_fd, 1e6 * t_an, t_fd / t_an, diff);
  free(y); free(yp); free(F0); free(vfd); free(van);
  ks_newton_matrix_free(&nm);
  ks_maximal_free(&e);
}

/* Time per Jacobian: the rhombic linkage and `gen chain --n 10, 100, 1000`. */
static void test_timing(const char *dir) {
  char path[4096];
  snprintf(path, sizeof path, "%s/rhombic_linkage.json", dir);
  ks_scene *s = NULL;
  ks_model *m = compile(path, 1, 0, &s);
  if (m) time_model(m, "rhombic_linkage");
  ks_model_free(&m);
  ks_scene_free(&s);
  static const long sizes[] = {10, 100, 1000};
  for (int i = 0; i < 3; i++) {
    ks_error err = {0};
    char label[64];
    snprintf(label, sizeof label, "gen chain --n %ld", sizes[i]);
    if (ks_gen_chain_scene(sizes[i], &s, &err) || ks_model_compile(s, &m, &err))
      CHECK(0, "gen chain: %s", err.text);
    else
      time_model(m, label);
    ks_model_free(&m);
    ks_scene_free(&s);
  }
}

int main(int argc, char **argv) {
  tu_rnd_seed(0x9E3779B97F4A7C15ULL); /* this test's states since it was written */
  if (argc < 2) return 2;
  if (!strcmp(argv[1], "joints"))
    test_joints();
  else if (!strcmp(argv[1], "scenes") && argc == 3)
    test_scenes(argv[2]);
  else if (!strcmp(argv[1], "timing") && argc == 3)
    test_timing(argv[2]);
  else
    return 2;
  return tu_result(argv[1]);
}
