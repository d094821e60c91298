/* The planar engine's residual and Newton fill (lib/src/engine/planar/
 * planar_fill.c) on their own: a planar model, its rows all active, a dense
 * Newton-matrix pattern (every entry, so that an entry the fill leaves alone
 * must be exactly zero), and random y, ẏ with nonzero λ, μ. Checked:
 *   residual: F against the GGL residual written out from ks_prow_eval,
 *     F_q = ẏ_q − v − Σ g_a μ_a, F_v = M ẏ_v − f − Σ g_a λ_a, F_λ = g·v,
 *     F_μ = φ; and for a row switched off F_λ = λ, F_μ = μ;
 *   newton: every value of ∂F/∂y + cj ∂F/∂ẏ against central differences of
 *     the residual (f fixed: the caller adds the force elements), all rows on
 *     and each row off in turn;
 *   threads: two threads give the same bits as one (residual and Newton
 *     values) on gen chain 30 and gen ladder 6.
 *
 *   test_planar_fill residual|newton|threads TEST_SCENE_DIR APP_SCENE_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/planar/planar_fill.h"
#include "engine/planar/planar_rows.h"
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

/* A problem: all rows active, the dense pattern, the fill plan, a random state. */
typedef struct {
  int np, na;
  int64_t n;
  int *act, *on;
  ks_csc A;
  ks_planar_fill pf;
  double *y, *yp, *f;
} problem;

static int problem_init(problem *pr, const ks_pmodel *p, int threads) {
  memset(pr, 0, sizeof *pr);
  pr->np = p->np;
  pr->na = p->nrow;
  pr->n = 2 * (int64_t)p->np + 2 * p->nrow;
  const int64_t n = pr->n;
  pr->act = malloc(sizeof(int) * (size_t)(pr->na + 1));
  pr->on = malloc(sizeof(int) * (size_t)(pr->na + 1));
  for (int a = 0; a < pr->na; a++) pr->act[a] = a, pr->on[a] = 1;
  ks_pattern_builder pb = {0, 0, NULL};
  int rc = 0;
  for (int64_t j = 0; j < n && !rc; j++)
    for (int64_t i = 0; i < n && !rc; i++) rc = ks_pattern_add(&pb, i, j);
  if (!rc) rc = ks_pattern_finish(&pb, n, n, &pr->A);
  if (!rc) rc = ks_planar_fill_init(&pr->pf, p, pr->act, pr->na, &pr->A, threads);
  pr->y = malloc(sizeof(double) * (size_t)n);
  pr->yp = malloc(sizeof(double) * (size_t)n);
  pr->f = malloc(sizeof(double) * (size_t)pr->np);
  CHECK(rc == 0 && pr->A.nnz == n * n, "problem_init: %d", rc);
  return rc;
}

static void problem_free(problem *pr) {
  ks_planar_fill_free(&pr->pf);
  ks_csc_free(&pr->A);
  free(pr->act); free(pr->on); free(pr->y); free(pr->yp); free(pr->f);
}

/* Random state: q near q0 (angles ± 0.5), everything else in [-1, 1) plus λ, μ of O(1). */
static void random_state(problem *pr, const tu_planar *s) {
  double *v0 = malloc(sizeof(double) * (size_t)pr->np);
  ks_pmodel_from_maximal(&s->p, s->m->q0, s->m->v0, pr->y, v0);
  for (int i = 0; i < pr->np; i++) pr->y[i] += 0.5 * tu_rnd();
  for (int64_t i = pr->np; i < pr->n; i++) pr->y[i] = tu_rnd() + (i >= 2 * pr->np ? 1.5 : 0);
  for (int64_t i = 0; i < pr->n; i++) pr->yp[i] = tu_rnd();
  for (int i = 0; i < pr->np; i++) pr->f[i] = 3 * tu_rnd();
  free(v0);
}

/* The GGL residual written out from the rows (on: as pr->on). */
static void residual_ref(const problem *pr, const ks_pmodel *p, double *F) {
  const int np = pr->np, na = pr->na;
  const double *q = pr->y, *v = pr->y + np, *lam = pr->y + 2 * np, *mu = pr->y + 2 * np + na;
  for (int i = 0; i < np; i++) {
    F[i] = pr->yp[i] - v[i];
    F[np + i] = p->mdiag[i] * pr->yp[np + i] - pr->f[i];
  }
  for (int a = 0; a < na; a++) {
    const ks_prow *r = p->rows + pr->act[a];
    if (!pr->on[a]) {
      F[2 * np + a] = lam[a];
      F[2 * np + na + a] = mu[a];
      continue;
    }
    double phi, g[6], jv = 0;
    ks_prow_eval(r, q, &phi, g, NULL);
    for (int z = 0; z < 6; z++) {
      if (r->loc[z] < 0) continue;
      F[r->loc[z]] -= g[z] * mu[a];
      F[np + r->loc[z]] -= g[z] * lam[a];
      jv += g[z] * v[r->loc[z]];
    }
    F[2 * np + a] = jv;
    F[2 * np + na + a] = phi;
  }
}

/* The residual against its formula. Same terms, possibly summed in another
 * order: 1e-13 is ~100 ulps of the O(10) sums. */
static void test_residual(const char *tdir, const char *adir) {
  tu_rnd_seed(31);
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    problem pr;
    if (scene_open(&s, i, tdir, adir) || problem_init(&pr, &s.p, 1)) {
      tu_planar_close(&s);
      continue;
    }
    double *F = malloc(sizeof(double) * (size_t)pr.n), *G = malloc(sizeof(double) * (size_t)pr.n);
    double worst = 0;
    for (int off = -1; off < pr.na; off++) { /* all on, then each row off in turn */
      for (int a = 0; a < pr.na; a++) pr.on[a] = a != off;
      random_state(&pr, &s);
      ks_planar_fill_residual(&pr.pf, &s.p, pr.on, pr.f, pr.y, pr.yp, F);
      residual_ref(&pr, &s.p, G);
      for (int64_t k = 0; k < pr.n; k++) {
        worst = fmax(worst, fabs(F[k] - G[k]));
        CHECK(fabs(F[k] - G[k]) < 1e-13 * (1 + fabs(G[k])), "%s (row %d off): F[%lld] %.17g, formula %.17g", s.name, off,
              (long long)k, F[k], G[k]);
      }
      if (off >= 0)
        CHECK(F[2 * pr.np + off] == pr.y[2 * pr.np + off] && F[2 * pr.np + pr.na + off] == pr.y[2 * pr.np + pr.na + off],
              "%s: row %d off: F_λ, F_μ are not λ, μ", s.name, off);
    }
    printf("%-24s n %3lld: |F - formula| %.2e\n", s.name, (long long)pr.n, worst);
    free(F); free(G);
    problem_free(&pr);
    tu_planar_close(&s);
  }
}

/* The Newton values against central differences: h = 1e-6 (1 + |y_j|), the
 * residual is at most quadratic in λ, μ and trigonometric in the angles with
 * O(1) offsets: truncation ~h² |F'''| ~ 1e-11, round-off ~eps |F| / h ~ 1e-9
 * for |F| ~ 10; 1e-7 of the largest entry (>= 1: cj M) bounds both. */
static void test_newton(const char *tdir, const char *adir) {
  tu_rnd_seed(57);
  const double cj = 37.0;
  for (int i = 0; i < NSCENE; i++) {
    tu_planar s;
    problem pr;
    if (scene_open(&s, i, tdir, adir) || problem_init(&pr, &s.p, 1)) {
      tu_planar_close(&s);
      continue;
    }
    const int64_t n = pr.n;
    double *Fp = malloc(sizeof(double) * (size_t)n), *Fm = malloc(sizeof(double) * (size_t)n);
    double *val = malloc(sizeof(double) * (size_t)(n * n)), *D = malloc(sizeof(double) * (size_t)(n * n));
    double worst = 0, big = 0, zero_bad = 0;
    for (int off = -1; off < pr.na; off++) {
      for (int a = 0; a < pr.na; a++) pr.on[a] = a != off;
      random_state(&pr, &s);
      for (int64_t j = 0; j < n; j++) {
        double h = 1e-6 * (1 + fabs(pr.y[j])), y0 = pr.y[j], p0 = pr.yp[j];
        pr.y[j] = y0 + h; pr.yp[j] = p0 + cj * h;
        ks_planar_fill_residual(&pr.pf, &s.p, pr.on, pr.f, pr.y, pr.yp, Fp);
        pr.y[j] = y0 - h; pr.yp[j] = p0 - cj * h;
        ks_planar_fill_residual(&pr.pf, &s.p, pr.on, pr.f, pr.y, pr.yp, Fm);
        pr.y[j] = y0; pr.yp[j] = p0;
        for (int64_t k = 0; k < n; k++) D[j * n + k] = (Fp[k] - Fm[k]) / (2 * h);
      }
      for (int64_t k = 0; k < n * n; k++) val[k] = NAN; /* every entry must be written */
      ks_planar_fill_newton(&pr.pf, &s.p, pr.on, cj, pr.y, val);
      double e = 0, b = 0;
      for (int64_t j = 0; j < n; j++)
        for (int64_t p = pr.A.colptr[j]; p < pr.A.colptr[j + 1]; p++) {
          int64_t k = pr.A.rowind[p];
          b = fmax(b, fabs(val[p]));
          double d = fabs(val[p] - D[j * n + k]);
          if (!(d <= e)) e = d; /* NaN: not written */
          if (val[p] != 0 && D[j * n + k] == 0 && fabs(val[p]) > zero_bad) zero_bad = fabs(val[p]);
        }
      CHECK(e <= 1e-7 * b, "%s (row %d off): |analytic - FD| %.3g of max %.3g", s.name, off, e, b);
      worst = fmax(worst, e);
      big = fmax(big, b);
    }
    printf("%-24s n %3lld, rows off in turn: |Newton - FD| %.2e of max %.3g; nonzero where FD is exactly 0: %.2e\n",
           s.name, (long long)n, worst, big, zero_bad);
    free(Fp); free(Fm); free(val); free(D);
    problem_free(&pr);
    tu_planar_close(&s);
  }
}

/* One thread against two: the same bits (gen chain 30, gen ladder 6, all_rows). */
static void test_threads(const char *tdir) {
  tu_rnd_seed(8);
  static const struct { const char *gen; long n; } cases[] = {{"chain", 30}, {"ladder", 6}, {NULL, 0}};
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    tu_planar s;
    char *path = NULL;
    if (cases[c].gen) {
      char *text = tu_gen_text(cases[c].gen, cases[c].n, 0);
      path = tu_strf("planar_fill_%s%ld.json", cases[c].gen, cases[c].n);
      FILE *fo = fopen(path, "w");
      if (!text || !fo) {
        CHECK(0, "writing %s", path);
        free(text); free(path);
        if (fo) fclose(fo);
        continue;
      }
      fputs(text, fo);
      fclose(fo);
      free(text);
    } else {
      path = tu_strf("%s/planar/all_rows.json", tdir);
    }
    problem p1, p2;
    int rc = tu_planar_open(&s, path);
    if (!rc) rc = problem_init(&p1, &s.p, 1) || problem_init(&p2, &s.p, 2);
    if (rc) {
      tu_planar_close(&s);
      free(path);
      continue;
    }
    const int64_t n = p1.n;
    double *F1 = malloc(sizeof(double) * (size_t)n), *F2 = malloc(sizeof(double) * (size_t)n);
    double *v1 = malloc(sizeof(double) * (size_t)(n * n)), *v2 = malloc(sizeof(double) * (size_t)(n * n));
    for (int trial = 0; trial < 3; trial++) {
      random_state(&p1, &s);
      memcpy(p2.y, p1.y, sizeof(double) * (size_t)n);
      memcpy(p2.yp, p1.yp, sizeof(double) * (size_t)n);
      memcpy(p2.f, p1.f, sizeof(double) * (size_t)p1.np);
      if (trial == 2) p1.on[p1.na / 2] = p2.on[p1.na / 2] = 0;
      ks_planar_fill_residual(&p1.pf, &s.p, p1.on, p1.f, p1.y, p1.yp, F1);
      ks_planar_fill_residual(&p2.pf, &s.p, p2.on, p2.f, p2.y, p2.yp, F2);
      ks_planar_fill_newton(&p1.pf, &s.p, p1.on, 11.0, p1.y, v1);
      ks_planar_fill_newton(&p2.pf, &s.p, p2.on, 11.0, p2.y, v2);
      CHECK(!memcmp(F1, F2, sizeof(double) * (size_t)n), "%s trial %d: residual differs on two threads", s.name, trial);
      CHECK(!memcmp(v1, v2, sizeof(double) * (size_t)(n * n)), "%s trial %d: Newton values differ on two threads", s.name,
            trial);
    }
    printf("%-24s n %4lld: one and two threads bitwise equal\n", s.name, (long long)n);
    free(F1); free(F2); free(v1); free(v2);
    problem_free(&p1);
    problem_free(&p2);
    tu_planar_close(&s);
    free(path);
  }
}

int main(int argc, char **argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: test_planar_fill residual|newton|threads TEST_SCENE_DIR APP_SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "residual")) test_residual(argv[2], argv[3]);
  else if (!strcmp(argv[1], "newton")) test_newton(argv[2], argv[3]);
  else if (!strcmp(argv[1], "threads")) test_threads(argv[2]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("planar_fill");
}
