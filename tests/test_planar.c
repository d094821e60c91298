/* Planar mode of the maximal path (issue #4): detection on every scene and
 * generator, the rhombic linkage against eq. (83), trajectories and loads
 * against the 3-D maximal path (--no-planar), energy conservation on a chain,
 * the analytic planar Newton matrix against central differences, and two
 * threads against one above the parallel size.
 *
 *   test_planar detect|rhombic|compare|energy|jacobian|switch|threads SCENE_DIR */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include "testutil.h"
#include "kanesim/exact.h"
#include "solver/parallel.h"
#include "model/planar.h"
#include "engine/planar/planar_engine.h"
#include "testsim.h"

/* Scene text of a generator (malloc'd). */
static char *gen_text(const char *kind, long a, long b) {
  char *buf = NULL;
  size_t n = 0;
  FILE *f = open_memstream(&buf, &n);
  if (!f) return NULL;
  int rc = !strcmp(kind, "chain")      ? ks_gen_chain_write(f, a)
           : !strcmp(kind, "tree")     ? ks_gen_tree_write(f, a, b)
           : !strcmp(kind, "rope")     ? ks_gen_rope_write(f, a)
           : !strcmp(kind, "fourbars") ? ks_gen_fourbars_write(f, a)
                                       : ks_gen_ladder_write(f, a);
  fclose(f);
  if (rc) { free(buf); return NULL; }
  return buf;
}

/* A scene to run: an app scene file or a generator. */
typedef struct {
  const char *file; /* under SCENE_DIR, or NULL */
  const char *gen;
  long a, b;
} scene_ref;

/* Load and compile a scene reference. */
static int load(const char *dir, const scene_ref *s, ks_scene **sc, ks_model **m) {
  ks_error err = {0};
  char path[1024];
  int rc;
  if (s->file) {
    snprintf(path, sizeof path, "%s/%s", dir, s->file);
    rc = ks_scene_load_file(path, sc, &err);
  } else {
    char *text = gen_text(s->gen, s->a, s->b);
    rc = text ? ks_scene_load_string(text, s->gen, sc, &err) : KS_ERR_MEMORY;
    free(text);
  }
  if (!rc) rc = ks_model_compile(*sc, m, &err);
  if (rc) {
    fprintf(stderr, "load %s: %s\n", s->file ? s->file : s->gen, err.text);
    tu_failures++;
  }
  return rc;
}

/* Open a run of a scene reference (text for tu_open). */
static int open_ref(tu_run *r, const char *dir, const scene_ref *s, const ks_sim_options *o) {
  if (s->file) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, s->file);
    return tu_open(r, path, 1, o);
  }
  char *text = gen_text(s->gen, s->a, s->b);
  if (!text) { tu_failures++; return -1; }
  int rc = tu_open(r, text, 0, o);
  free(text);
  return rc;
}

/* Name of a scene reference for messages. */
static const char *ref_name(const scene_ref *s, char *buf, size_t n) {
  if (s->file) snprintf(buf, n, "%s", s->file);
  else snprintf(buf, n, "gen %s %ld", s->gen, s->a);
  return buf;
}

/* Detection: the expected answer on every app scene and generator. The IFToMM
 * Bricard and flyball governor are spatial; the IFToMM pendulum's second
 * bearing link leaves the plane of the first; the rope has spherical joints. */
static void test_detect(const char *dir) {
  static const struct { scene_ref s; int planar; } cases[] = {
      {{"double_pendulum.json", NULL, 0, 0}, 1},     {{"four_bar.json", NULL, 0, 0}, 1},
      {{"iftomm_andrews.json", NULL, 0, 0}, 1},      {{"iftomm_bricard.json", NULL, 0, 0}, 0},
      {{"iftomm_flyball_governor.json", NULL, 0, 0}, 0},
      {{"iftomm_simple_pendulum.json", NULL, 0, 0}, 0},
      {{"rhombic_linkage.json", NULL, 0, 0}, 1},     {{"slider_crank.json", NULL, 0, 0}, 1},
      {{NULL, "chain", 5, 0}, 1},  {{NULL, "tree", 3, 2}, 1},   {{NULL, "ladder", 3, 0}, 1},
      {{NULL, "fourbars", 3, 0}, 1}, {{NULL, "rope", 5, 0}, 0}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    ks_scene *sc = NULL;
    ks_model *m = NULL;
    char nm[256], why[256];
    if (load(dir, &cases[i].s, &sc, &m)) continue;
    ks_plane pl;
    int p = ks_planar_detect(m, &pl, why, sizeof why);
    ref_name(&cases[i].s, nm, sizeof nm);
    printf("%-32s planar=%d %s\n", nm, p, p ? "" : why);
    CHECK(p == cases[i].planar, "%s: planar=%d, expected %d (%s)", nm, p, cases[i].planar, why);
    CHECK(p || why[0], "%s: no reason given", nm);
    if (p) { /* every generator and planar app scene is in the x-y plane */
      CHECK(fabs(fabs(pl.n[2]) - 1) < 1e-12, "%s: normal (%g %g %g), expected ±z", nm, pl.n[0], pl.n[1], pl.n[2]);
      double c[3] = {pl.e1[1] * pl.e2[2] - pl.e1[2] * pl.e2[1], pl.e1[2] * pl.e2[0] - pl.e1[0] * pl.e2[2],
                     pl.e1[0] * pl.e2[1] - pl.e1[1] * pl.e2[0]};
      CHECK(fabs(c[0] - pl.n[0]) + fabs(c[1] - pl.n[1]) + fabs(c[2] - pl.n[2]) < 1e-12, "%s: e1 x e2 != n", nm);
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  /* a tilted gravity, an out-of-plane initial velocity of a free body and a
   * non-principal normal each break it */
  static const char *bad[3][2] = {
      {"\"gravity\": [0, -9.81, 0.1]", "gravity"},
      {"\"gravity\": [0, -9.81, 0], \"bodies\": [{\"name\": \"rod\", \"mass\": 1, \"inertia\": [1, 1, 1, 0, 0, 0], "
       "\"position\": [0.5, 0, 0]}, {\"name\": \"ball\", \"mass\": 1, \"inertia\": [1, 1, 1, 0, 0, 0], "
       "\"position\": [3, 0, 0], \"velocity\": [0, 0, 0.1]}]", "velocity"},
      {"\"gravity\": [0, -9.81, 0], \"bodies\": [{\"name\": \"rod\", \"mass\": 1, \"inertia\": [2, 2, 3, 0, 0.5, 0], "
       "\"position\": [0.5, 0, 0]}]", "principal"}};
  for (int k = 0; k < 3; k++) {
    char text[2048];
    const char *bodies = strstr(bad[k][0], "bodies") ? "" :
        ", \"bodies\": [{\"name\": \"rod\", \"mass\": 1, \"inertia\": [1, 1, 1, 0, 0, 0], \"position\": [0.5, 0, 0]}]";
    snprintf(text, sizeof text,
             "{%s%s, \"joints\": [{\"name\": \"pin\", \"type\": \"revolute\", \"parent\": \"ground\", "
             "\"child\": \"rod\", \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": "
             "[-0.5, 0, 0]}}%s]}", bad[k][0], bodies,
             k == 1 ? ", {\"name\": \"fly\", \"type\": \"free\", \"parent\": \"ground\", \"child\": \"ball\", "
                      "\"q0\": [3, 0, 0, 1, 0, 0, 0], \"u0\": [0, 0, 0.1, 0, 0, 0]}" : "");
    ks_scene *sc = NULL;
    ks_model *m = NULL;
    ks_error err = {0};
    if (ks_scene_load_string(text, "<bad>", &sc, &err) || ks_model_compile(sc, &m, &err)) {
      fprintf(stderr, "bad scene %d: %s\n", k, err.text);
      tu_failures++;
    } else {
      char why[256];
      int p = ks_planar_detect(m, NULL, why, sizeof why);
      printf("tilted case %d: planar=%d (%s)\n", k, p, why);
      CHECK(!p && strstr(why, bad[k][1]), "case %d: planar=%d, reason '%s' (expected one naming %s)", k, p, why,
            bad[k][1]);
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
}

/* Rhombic linkage in planar mode: θ, θ̇, θ̈ within 1e-7 of eq. (83) at rtol
 * 1e-10 every 0.01 s over 1 s (the bound of the 3-D path's test_rhombic). */
static void test_rhombic(const char *dir) {
  const double ell = 0.5, g = 9.81, theta0 = 0.3490658503988659;
  ks_sim_options o = tu_options(1e-10, 1e-12);
  o.t_stop = 1.0;
  scene_ref s = {"rhombic_linkage.json", NULL, 0, 0};
  tu_run r;
  if (open_ref(&r, dir, &s, &o)) return;
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  CHECK(st.planar == 1, "rhombic linkage did not run in planar mode");
  int nrow, na;
  ks_planar_engine_rows(tu_planar_engine(r.sim), &nrow, &na);
  /* 4 revolutes x 2 in-plane rows, none dependent (the 3 redundant rows of the 3-D model are out of plane) */
  CHECK(nrow == 8 && na == 8, "in-plane rows %d, active %d (expected 8, 8)", nrow, na);
  double omega = sqrt(6 * g / (5 * ell)), worst[3] = {0, 0, 0};
  for (int k = 0; k <= 100; k++) {
    if (k > 0 && tu_advance(&r, 0.01 * k)) break;
    double e[3];
    ks_exact_pendulum(theta0, omega, 0.01 * k, e, e + 1, e + 2);
    double v[3] = {tu_get(&r, "pin1.q"), tu_get(&r, "pin1.u"), tu_get(&r, "pin1.a")};
    for (int i = 0; i < 3; i++) worst[i] = fmax(worst[i], fabs(v[i] - e[i]));
  }
  printf("planar rhombic: max |error| vs eq. (83): theta %.3g, theta' %.3g, theta'' %.3g\n", worst[0], worst[1],
         worst[2]);
  for (int i = 0; i < 3; i++) CHECK(worst[i] < 1e-7, "component %d error %.3g", i, worst[i]);
  tu_close(&r);
}

/* Planar and 3-D maximal paths on the same scenes at rtol 1e-10, atol 1e-12,
 * every 0.05 s over 1 s: every output column (joint q, u, a; positions; loads)
 * agrees within TOL x (1 + the column's largest magnitude). Both are
 * integrations to rtol 1e-10 of the same equations; their differences measured
 * 2e-9..9e-9 relative (printed), so TOL = 1e-6 is loose for the integration
 * error and far below any modelling difference (a wrong row or inertia gives
 * O(1e-2) or more). */
static void test_compare(const char *dir) {
  static const scene_ref scenes[] = {{"rhombic_linkage.json", NULL, 0, 0}, {NULL, "chain", 5, 0},
                                     {NULL, "ladder", 3, 0},              {"four_bar.json", NULL, 0, 0},
                                     {"slider_crank.json", NULL, 0, 0},   {"double_pendulum.json", NULL, 0, 0},
                                     {"iftomm_andrews.json", NULL, 0, 0}};
  for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
    /* the slider-crank (accelerations ~1e4) and Andrews' squeezer (at rtol 1e-9)
     * get 1e-5: the slider-crank's own run at rtol 1e-10 differs from one at 1e-11
     * by 3e-6 relative in crank_pin.a, more than planar and 3-D differ (1.7e-6),
     * and the planar/3-D difference shrinks with the tolerance (2e-2, 8e-4, 3e-5 at
     * rtol 1e-9, 1e-10, 1e-11): integration error, not a modelling difference */
    int stiff = scenes[i].file && (strstr(scenes[i].file, "slider") || strstr(scenes[i].file, "andrews"));
    const double TOL = stiff ? 1e-5 : 1e-6;
    char nm[256];
    ref_name(&scenes[i], nm, sizeof nm);
    /* Andrews' squeezer (lengths ~ 0.03 m, 0.03 s) at rtol 1e-9: the 3-D path fails at
     * t = 0.022 at rtol 1e-10 with atol 1e-12; the ladder passes a singular
     * configuration (rank change) near t = 0.81: compared before it */
    int andrews = scenes[i].file && strstr(scenes[i].file, "andrews");
    int ladder = scenes[i].gen && !strcmp(scenes[i].gen, "ladder");
    double t_end = andrews ? 0.03 : ladder ? 0.75 : 1.0, dt = t_end / 20;
    ks_sim_options o = andrews ? tu_options(1e-9, 1e-11) : tu_options(1e-10, 1e-12);
    o.t_stop = t_end;
    tu_run a, b;
    if (open_ref(&a, dir, &scenes[i], &o)) continue;
    o.no_planar = 1;
    if (open_ref(&b, dir, &scenes[i], &o)) { tu_close(&a); continue; }
    ks_sim_stats sa, sb;
    ks_sim_get_stats(a.sim, &sa);
    ks_sim_get_stats(b.sim, &sb);
    CHECK(sa.planar == 1 && sb.planar == 0, "%s: planar %d / no_planar %d", nm, sa.planar, sb.planar);
    int nc = a.ncol;
    CHECK(nc == b.ncol, "%s: %d vs %d columns", nm, nc, b.ncol);
    double *scale = calloc((size_t)nc, sizeof(double)), *diff = calloc((size_t)nc, sizeof(double));
    for (int k = 0; k <= 20 && scale && diff; k++) {
      if (k > 0 && (tu_advance(&a, dt * k) || tu_advance(&b, dt * k))) break;
      for (int c = 1; c < nc; c++) {
        scale[c] = fmax(scale[c], fmax(fabs(a.row[c]), fabs(b.row[c])));
        diff[c] = fmax(diff[c], fabs(a.row[c] - b.row[c]));
      }
    }
    double worst = 0;
    int wc = 0;
    for (int c = 1; c < nc && scale && diff; c++) {
      double rel = diff[c] / (1 + scale[c]);
      if (rel > worst) { worst = rel; wc = c; }
    }
    ks_sim_get_stats(a.sim, &sa);
    ks_sim_get_stats(b.sim, &sb);
    printf("%-24s planar vs 3-D: worst column %s, |diff| %.3g (relative %.3g); steps %ld vs %ld\n", nm,
           ks_sim_column_name(a.sim, wc), diff ? diff[wc] : 0, worst, sa.steps, sb.steps);
    CHECK(worst < TOL, "%s: column %s differs by %.3g relative", nm, ks_sim_column_name(a.sim, wc), worst);
    free(scale);
    free(diff);
    tu_close(&a);
    tu_close(&b);
  }
}

/* Energy of gen chain 10 (no damping, no springs) in planar mode over 5 s at
 * rtol 1e-9: |E − E0| ≤ 1e-6 x max kinetic energy (BDF at rtol 1e-9 drifts
 * ~1e-8 of it; a wrong inertia or force term breaks conservation at O(1)). */
static void test_energy(const char *dir) {
  scene_ref s = {NULL, "chain", 10, 0};
  ks_sim_options o = tu_options(1e-9, 1e-11);
  o.t_stop = 5.0;
  tu_run r;
  if (open_ref(&r, dir, &s, &o)) return;
  ks_sim_stats st;
  ks_sim_get_stats(r.sim, &st);
  CHECK(st.planar == 1, "chain not planar");
  double T, V;
  ks_sim_energy(r.sim, &T, &V);
  double E0 = T + V, tmax = T, drift = 0;
  for (int k = 1; k <= 50; k++) {
    if (tu_advance(&r, 0.1 * k)) break;
    ks_sim_energy(r.sim, &T, &V);
    tmax = fmax(tmax, T);
    drift = fmax(drift, fabs(T + V - E0));
  }
  printf("chain 10 planar: energy drift %.3g of max T %.3g (%.3g)\n", drift, tmax, drift / tmax);
  CHECK(tmax > 1, "the chain did not move (max T %.3g J)", tmax);
  CHECK(drift <= 1e-6 * tmax, "energy drift %.3g > 1e-6 x %.3g", drift, tmax);
  tu_close(&r);
  (void)dir;
}

/* Analytic Newton matrix against central differences of the residual
 * (∂F/∂y + cj ∂F/∂ẏ; h = 1e-6 (1 + |y_j|): truncation ~h², round-off
 * ~eps |F| / h, both below 1e-7 of the largest entry), at a state 0.1 s into the
 * run with nonzero μ and λ shifted so that every Hessian term counts. Also no
 * difference outside the fixed pattern. */
static void test_jacobian(const char *dir) {
  static const scene_ref scenes[] = {{"rhombic_linkage.json", NULL, 0, 0}, {"four_bar.json", NULL, 0, 0},
                                     {"slider_crank.json", NULL, 0, 0},   {"iftomm_andrews.json", NULL, 0, 0},
                                     {NULL, "chain", 4, 0},               {NULL, "ladder", 2, 0}};
  for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
    char nm[256];
    ref_name(&scenes[i], nm, sizeof nm);
    ks_sim_options o = tu_options(1e-8, 1e-10);
    tu_run r;
    if (open_ref(&r, dir, &scenes[i], &o)) continue;
    ks_planar_engine *pe = tu_planar_engine(r.sim);
    CHECK(pe != NULL, "%s: not in planar mode", nm);
    if (!pe || tu_advance(&r, scenes[i].file && strstr(scenes[i].file, "andrews") ? 0.002 : 0.1)) {
      tu_close(&r);
      continue;
    }
    int64_t n = ks_planar_engine_size(pe);
    double *y = malloc(sizeof(double) * (size_t)n), *yp = malloc(sizeof(double) * (size_t)n);
    double *Fp = malloc(sizeof(double) * (size_t)n), *Fm = malloc(sizeof(double) * (size_t)n);
    double *D = calloc((size_t)n * (size_t)n, sizeof(double));
    memcpy(y, N_VGetArrayPointer(r.sim->drv->yy), sizeof(double) * (size_t)n);
    memcpy(yp, N_VGetArrayPointer(r.sim->drv->yp), sizeof(double) * (size_t)n);
    int np, na;
    ks_planar_engine_rows(pe, &np, &na);
    srand(7);
    for (int64_t k = n - 2 * na; k < n; k++) y[k] += 0.5 + (double)rand() / RAND_MAX; /* λ, μ */
    const double cj = 37.0;
    for (int64_t j = 0; j < n; j++) {
      double h = 1e-6 * (1 + fabs(y[j])), y0 = y[j], p0 = yp[j];
      y[j] = y0 + h; yp[j] = p0 + cj * h;
      ks_planar_engine_residual(pe, 0.1, y, yp, Fp);
      y[j] = y0 - h; yp[j] = p0 - cj * h;
      ks_planar_engine_residual(pe, 0.1, y, yp, Fm);
      y[j] = y0; yp[j] = p0;
      for (int64_t k = 0; k < n; k++) D[j * n + k] = (Fp[k] - Fm[k]) / (2 * h);
    }
    const ks_csc *A = ks_planar_engine_pattern(pe);
    double *val = malloc(sizeof(double) * (size_t)(A->nnz + 1));
    ks_planar_engine_newton(pe, 0.1, cj, y, yp, &A, val);
    double big = 0, err = 0;
    for (int64_t j = 0; j < n; j++)
      for (int64_t p = A->colptr[j]; p < A->colptr[j + 1]; p++) {
        int64_t k = A->rowind[p];
        big = fmax(big, fabs(val[p]));
        err = fmax(err, fabs(val[p] - D[j * n + k]));
        D[j * n + k] = 0; /* seen */
      }
    double outside = 0;
    for (int64_t k = 0; k < n * n; k++) outside = fmax(outside, fabs(D[k]));
    printf("%-24s Newton matrix %lld x %lld, nnz %lld: |analytic - FD| %.3g of max %.3g; outside pattern %.3g\n", nm,
           (long long)n, (long long)n, (long long)A->nnz, err, big, outside);
    CHECK(err <= 1e-6 * big, "%s: analytic vs FD %.3g (max entry %.3g)", nm, err, big);
    CHECK(outside <= 1e-6 * big, "%s: FD entry %.3g outside the pattern", nm, outside);
    free(y); free(yp); free(Fp); free(Fm); free(D); free(val);
    tu_close(&r);
  }
}

/* The switch: planar only on the maximal path and only without no_planar. */
static void test_switch(const char *dir) {
  scene_ref s = {NULL, "chain", 5, 0};
  static const struct { int form, no_planar, expect; } c[] = {
      {KS_FORMULATION_MAXIMAL, 0, 1}, {KS_FORMULATION_MAXIMAL, 1, 0}, {KS_FORMULATION_JOINT, 0, 0}};
  for (int k = 0; k < 3; k++) {
    ks_sim_options o = tu_options(1e-6, 1e-8);
    o.formulation = c[k].form;
    o.no_planar = c[k].no_planar;
    tu_run r;
    if (open_ref(&r, dir, &s, &o)) continue;
    ks_sim_stats st;
    tu_advance(&r, 0.1);
    ks_sim_get_stats(r.sim, &st);
    CHECK(st.planar == c[k].expect && (tu_planar_engine(r.sim) != NULL) == c[k].expect, "case %d: planar %d", k, st.planar);
    CHECK(st.steps > 0, "case %d: no steps counted", k);
    tu_close(&r);
  }
  /* a non-planar scene on the maximal path stays 3-D */
  scene_ref rope = {NULL, "rope", 4, 0};
  ks_sim_options o = tu_options(1e-6, 1e-8);
  tu_run r;
  if (!open_ref(&r, dir, &rope, &o)) {
    CHECK(tu_planar_engine(r.sim) == NULL, "rope in planar mode");
    tu_close(&r);
  }
}

/* A chain of n rods with a spring from rod a to rod b (text; NULL if out of memory). */
static char *chain_with_spring(long n, int a, int b) {
  char *base = gen_text("chain", n, 0);
  const char *empty = "\"forces\": []";
  char *at = base ? strstr(base, empty) : NULL, *text = at ? malloc(strlen(base) + 512) : NULL;
  if (text) {
    size_t head = (size_t)(at - base);
    memcpy(text, base, head);
    int k = snprintf(text + head, 512,
                     "\"forces\": [{\"type\": \"spring\", \"body1\": \"rod%d\", \"body2\": \"rod%d\", "
                     "\"stiffness\": 50, \"damping\": 0.5, \"rest_length\": 2}]", a, b);
    strcpy(text + head + k, at + strlen(empty));
  }
  free(base);
  return text;
}

/* Two threads against one above KS_PARALLEL_MIN_UNKNOWNS, where the planar
 * residual and Newton fill run on threads (planar_fill.h): the split solver
 * forced on for both and serial vectors (as test_split_solver's sim case), so
 * any difference is the fill's. Bitwise equal: a short run's output row and
 * state, then the residual and the Newton matrix of both engines at one state
 * with λ and μ shifted (every term counts). A chain of 2500 rods with a
 * spring across 40 rods (entries of the force element alone), a ladder
 * (loops), a row of four-bars (distance and loop rows). */
static void test_threads(const char *dir) {
  static const struct { const char *label, *gen; long n; } cases[] = {
      {"chain 2500 + spring", NULL, 2500}, {"ladder 800", "ladder", 800}, {"fourbars 1200", "fourbars", 1200}};
  setenv("KS_SPLIT", "1", 1);
  setenv("KS_OMP_VECTORS", "0", 1);
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    char *text = cases[c].gen ? gen_text(cases[c].gen, cases[c].n, 0) : chain_with_spring(cases[c].n, 1000, 1040);
    CHECK(text != NULL, "%s: scene", cases[c].label);
    if (!text) continue;
    tu_run r[2];
    memset(r, 0, sizeof r);
    int ok = 1;
    for (int k = 0; k < 2 && ok; k++) {
      ks_sim_options o = tu_options(1e-6, 1e-8);
      o.threads = k + 1;
      o.t_stop = 0.02;
      ok = !tu_open(&r[k], text, 0, &o) && tu_planar_engine(r[k].sim) != NULL && !tu_advance(&r[k], 0.02);
    }
    free(text);
    CHECK(ok, "%s: runs in planar mode", cases[c].label);
    if (!ok) {
      for (int k = 0; k < 2; k++) tu_close(&r[k]);
      continue;
    }
    ks_planar_engine *pe[2] = {tu_planar_engine(r[0].sim), tu_planar_engine(r[1].sim)};
    int64_t n = ks_planar_engine_size(pe[0]);
    CHECK(n >= KS_PARALLEL_MIN_UNKNOWNS, "%s: %lld unknowns, below the parallel size", cases[c].label, (long long)n);
    int same_run = r[0].ncol == r[1].ncol && !memcmp(r[0].row, r[1].row, sizeof(double) * (size_t)r[0].ncol) &&
                   !memcmp(N_VGetArrayPointer(r[0].sim->drv->yy), N_VGetArrayPointer(r[1].sim->drv->yy), sizeof(double) * (size_t)n);
    const ks_csc *A = ks_planar_engine_pattern(pe[0]);
    double *y = malloc(sizeof(double) * (size_t)n), *yp = malloc(sizeof(double) * (size_t)n);
    double *F[2], *val[2];
    for (int k = 0; k < 2; k++) {
      F[k] = malloc(sizeof(double) * (size_t)n);
      val[k] = malloc(sizeof(double) * (size_t)(A->nnz + 1));
    }
    memcpy(y, N_VGetArrayPointer(r[0].sim->drv->yy), sizeof(double) * (size_t)n);
    memcpy(yp, N_VGetArrayPointer(r[0].sim->drv->yp), sizeof(double) * (size_t)n);
    int np, na;
    ks_planar_engine_rows(pe[0], &np, &na);
    srand(11);
    for (int64_t k = n - 2 * (int64_t)na; k < n; k++) y[k] += 0.5 + (double)rand() / RAND_MAX; /* λ, μ */
    for (int k = 0; k < 2; k++) {
      ks_planar_engine_residual(pe[k], 0.02, y, yp, F[k]);
      ks_planar_engine_newton(pe[k], 0.02, 37.0, y, yp, NULL, val[k]);
    }
    int same_F = !memcmp(F[0], F[1], sizeof(double) * (size_t)n);
    int same_J = A->nnz == ks_planar_engine_pattern(pe[1])->nnz &&
                 !memcmp(val[0], val[1], sizeof(double) * (size_t)A->nnz);
    printf("%-20s %lld unknowns, nnz %lld: 1 vs 2 threads: run %s, residual %s, Newton matrix %s\n",
           cases[c].label, (long long)n, (long long)A->nnz, same_run ? "bitwise equal" : "DIFFER",
           same_F ? "bitwise equal" : "DIFFER", same_J ? "bitwise equal" : "DIFFER");
    CHECK(same_run, "%s: the runs on 1 and 2 threads differ", cases[c].label);
    CHECK(same_F, "%s: the residuals on 1 and 2 threads differ", cases[c].label);
    CHECK(same_J, "%s: the Newton matrices on 1 and 2 threads differ", cases[c].label);
    free(y); free(yp);
    for (int k = 0; k < 2; k++) {
      free(F[k]);
      free(val[k]);
      tu_close(&r[k]);
    }
  }
  unsetenv("KS_SPLIT");
  unsetenv("KS_OMP_VECTORS");
  (void)dir;
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_planar detect|rhombic|compare|energy|jacobian|switch|threads SCENE_DIR\n");
    return 2;
  }
  const char *c = argv[1], *dir = argv[2];
  if (!strcmp(c, "detect")) test_detect(dir);
  else if (!strcmp(c, "rhombic")) test_rhombic(dir);
  else if (!strcmp(c, "compare")) test_compare(dir);
  else if (!strcmp(c, "energy")) test_energy(dir);
  else if (!strcmp(c, "jacobian")) test_jacobian(dir);
  else if (!strcmp(c, "switch")) test_switch(dir);
  else if (!strcmp(c, "threads")) test_threads(dir);
  else { fprintf(stderr, "unknown case %s\n", c); return 2; }
  return tu_result(c);
}
