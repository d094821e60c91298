/* The loop blocks' rank monitor (lib/src rank_monitor.c) through a singular
 * configuration: a parallelogram four-bar (ground 1 m, crank and rocker
 * 0.4 m, coupler 1 m) whose crank sweeps from 60° through 0° (all bars on
 * the ground line: the closure rows lose one rank) to -60° and back, on the
 * dense PUTD path (18 columns x 17 rows) and, with the coupler cut into three
 * welded pieces (30 x 29 > 400 entries), on the sparse Gram path. At every
 * step the monitor's row_on must match a reference: ordered Gram-Schmidt of
 * the block's rows (angular columns over the length scale) in the monitor's
 * order, row k dependent at tol when its part orthogonal to the earlier
 * independent rows is below tol of its norm, and the hysteresis rule (a row
 * on goes off below tau_off, a row off comes back at tau_on). Known answers
 * besides: every row on away from the singularity, exactly one row off at
 * 0°, the switch counts (1 off and 1 on per passage) and the return value,
 * the hysteresis band (a state between tau_off and tau_on keeps what it had),
 * and the band of a ks_tuning (tau 0.2 / 0.3: the switches move away from 0°);
 * with a hold, a switched row keeps its state for that many checks. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "joint_rows.h"
#include "kinematics.h"
#include "maximal.h"
#include "rank_monitor.h"
#include "spatial.h"
#include "testutil.h"

#define DEG (KS_PI / 180)

/* The scene: crank angle th0 (radians) at the start; pieces: coupler bodies (1 or 3). */
static char *scene_text(int pieces, double th0) {
  char *s = NULL;
  size_t n = 0;
  FILE *f = open_memstream(&s, &n);
  double L = 1.0 / pieces, mc = L, Ic = mc * L * L / 12;
  fprintf(f, "{\"name\": \"parallelogram\", \"gravity\": [0, -9.81, 0], \"bodies\": [\n");
  fprintf(f, " {\"name\": \"crank\", \"mass\": 0.4, \"inertia\": [1e-5, 0.00533, 0.00533]},\n");
  for (int k = 0; k < pieces; k++)
    fprintf(f, " {\"name\": \"c%d\", \"mass\": %.17g, \"inertia\": [1e-5, %.17g, %.17g]},\n", k, mc, Ic, Ic);
  fprintf(f, " {\"name\": \"rocker\", \"mass\": 0.4, \"inertia\": [1e-5, 0.00533, 0.00533]}],\n \"joints\": [\n");
  fprintf(f, " {\"name\": \"crank_pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"crank\","
             " \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [-0.2, 0, 0]},"
             " \"q0\": %.17g, \"u0\": 0},\n", th0);
  fprintf(f, " {\"name\": \"coupler_pin\", \"type\": \"revolute\", \"parent\": \"crank\", \"child\": \"c0\","
             " \"parent_frame\": {\"position\": [0.2, 0, 0]}, \"child_frame\": {\"position\": [%.17g, 0, 0]},"
             " \"q0\": %.17g, \"u0\": 0},\n", -L / 2, -th0);
  for (int k = 1; k < pieces; k++)
    fprintf(f, " {\"name\": \"weld%d\", \"type\": \"fixed\", \"parent\": \"c%d\", \"child\": \"c%d\","
               " \"parent_frame\": {\"position\": [%.17g, 0, 0]}, \"child_frame\": {\"position\": [%.17g, 0, 0]}},\n",
            k, k - 1, k, L / 2, -L / 2);
  fprintf(f, " {\"name\": \"rocker_pin\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rocker\","
             " \"parent_frame\": {\"position\": [1, 0, 0]}, \"child_frame\": {\"position\": [-0.2, 0, 0]},"
             " \"q0\": %.17g, \"u0\": 0},\n", th0);
  fprintf(f, " {\"name\": \"loop_pin\", \"type\": \"revolute\", \"parent\": \"c%d\", \"child\": \"rocker\","
             " \"parent_frame\": {\"position\": [%.17g, 0, 0]}, \"child_frame\": {\"position\": [0.2, 0, 0]},"
             " \"q0\": %.17g, \"u0\": 0}],\n", pieces - 1, L / 2, th0);
  fprintf(f, " \"forces\": [], \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}}\n");
  fclose(f);
  return s;
}

/* Maximal coordinates at crank angle th: crank and rocker turned by th, the
 * coupler pieces translated (bodies in scene order). */
static void pose(const ks_model *m, int pieces, double th, double *q) {
  double c = cos(th), s = sin(th), qz[4] = {cos(th / 2), 0, 0, sin(th / 2)}, q1[4] = {1, 0, 0, 0};
  memset(q, 0, sizeof(double) * (size_t)m->nq);
  double *b = q + m->body_qadr[0]; /* crank */
  b[0] = 0.2 * c; b[1] = 0.2 * s;
  memcpy(b + 3, qz, sizeof qz);
  for (int k = 0; k < pieces; k++) {
    b = q + m->body_qadr[1 + k];
    b[0] = 0.4 * c + (k + 0.5) / pieces; b[1] = 0.4 * s;
    memcpy(b + 3, q1, sizeof q1);
  }
  b = q + m->body_qadr[pieces + 1]; /* rocker */
  b[0] = 1 + 0.2 * c; b[1] = 0.2 * s;
  memcpy(b + 3, qz, sizeof qz);
}

/* The reference: rho[i] = remaining relative norm of block row i (rows in
 * the monitor's order: the block's active rows) at tol, ordered Gram-Schmidt
 * over the earlier rows independent at tol. */
typedef struct {
  int nr, ncol;
  int *rows;     /* active indices */
  double *B, *Q; /* nr x ncol rows, orthonormal basis */
} reference;

static void ref_init(reference *R, const ks_model *m) {
  R->ncol = 6 * m->nbody;
  R->rows = malloc(sizeof(int) * (size_t)m->nrow_active);
  R->nr = 0;
  for (int i = m->block_rowadr[0]; i < m->block_rowadr[1]; i++)
    if (m->row_active[m->block_rows[i]] >= 0) R->rows[R->nr++] = m->row_active[m->block_rows[i]];
  R->B = calloc((size_t)R->nr * R->ncol, sizeof(double));
  R->Q = calloc((size_t)R->nr * R->ncol, sizeof(double));
}

static void ref_free(reference *R) {
  free(R->rows);
  free(R->B);
  free(R->Q);
}

/* Rows at q, then rho at tol. */
static void ref_rho(reference *R, const ks_model *m, const double *q, double tol, double *rho) {
  double *xpos = malloc(sizeof(double) * 3 * (size_t)m->nbody), *xmat = malloc(sizeof(double) * 9 * (size_t)m->nbody);
  ks_body_poses(m, q, xpos, xmat);
  int n = R->ncol, nq = 0;
  memset(R->B, 0, sizeof(double) * (size_t)R->nr * n);
  for (int i = 0; i < R->nr; i++) {
    int r = m->active_row[R->rows[i]], j = m->row_joint[r];
    double phi, J[12];
    ks_row_eval(m, r, xpos, xmat, &phi, J, J + 6);
    for (int t = 0; t < 2; t++) {
      int b = t ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      for (int c = 0; c < 6; c++) R->B[(size_t)i * n + 6 * b + c] += J[6 * t + c] / (c >= 3 ? m->length_scale : 1.0);
    }
  }
  for (int i = 0; i < R->nr; i++) {
    double *x = R->Q + (size_t)nq * n, nb = 0, nx = 0;
    memcpy(x, R->B + (size_t)i * n, sizeof(double) * (size_t)n);
    for (int c = 0; c < n; c++) nb += x[c] * x[c];
    for (int pass = 0; pass < 2; pass++) /* twice is enough */
      for (int k = 0; k < nq; k++) {
        const double *e = R->Q + (size_t)k * n;
        double d = 0;
        for (int c = 0; c < n; c++) d += e[c] * x[c];
        for (int c = 0; c < n; c++) x[c] -= d * e[c];
      }
    for (int c = 0; c < n; c++) nx += x[c] * x[c];
    rho[i] = nb > 0 ? sqrt(nx / nb) : 0;
    if (rho[i] > tol) {
      for (int c = 0; c < n; c++) x[c] /= sqrt(nx);
      nq++;
    }
  }
  free(xpos);
  free(xmat);
}

/* One sweep of angles (degrees) on a model: monitor against reference. */
typedef struct {
  const ks_model *m;
  ks_maximal e;
  ks_rank_monitor rm;
  reference R;
  int pieces;
  int *on;           /* the reference's row states (block order) */
  int *hold;         /* the reference's checks left before a switched row may switch again */
  int hold_steps;
  double *rho_off, *rho_on;
  long switches;     /* sum of the update's return values */
  int worst_off;     /* most rows off at once */
  int mismatches;
} sweep;

/* The monitor at angle th against the reference; returns the rows off. */
static int step(sweep *S, double th, const char *label) {
  const ks_model *m = S->m;
  double *q = malloc(sizeof(double) * (size_t)m->nq);
  pose(m, S->pieces, th, q);
  int sw = ks_rank_monitor_update(&S->rm, &S->e, q);
  ref_rho(&S->R, m, q, S->rm.tau_off, S->rho_off);
  ref_rho(&S->R, m, q, S->rm.tau_on, S->rho_on);
  int want_sw = 0, off = 0;
  for (int i = 0; i < S->R.nr; i++) {
    int want = S->on[i] ? S->rho_off[i] > S->rm.tau_off : S->rho_on[i] > S->rm.tau_on;
    double near = S->on[i] ? fabs(S->rho_off[i] - S->rm.tau_off) : fabs(S->rho_on[i] - S->rm.tau_on);
    if (S->hold[i] > 0) { /* switched within the last hold_steps checks: keeps its state */
      S->hold[i]--;
      want = S->on[i];
      near = 1;
    } else if (want != S->on[i]) {
      S->hold[i] = S->hold_steps;
    }
    want_sw += want != S->on[i];
    S->on[i] = want;
    int got = S->e.row_on[S->R.rows[i]];
    if (got != want && near > 1e-9) {
      S->mismatches++;
      CHECK(got == want, "%s, crank %.3f deg: row %d on = %d, reference %d (rho %.6g / %.6g)", label, th / DEG, i,
            got, want, S->rho_off[i], S->rho_on[i]);
    }
    S->on[i] = got; /* follow the monitor (a tie at the tolerance may go either way) */
    off += !got;
  }
  CHECK(sw == want_sw || S->mismatches, "%s, crank %.3f deg: %d rows switched, reference %d", label, th / DEG, sw, want_sw);
  S->switches += sw;
  if (off > S->worst_off) S->worst_off = off;
  free(q);
  return off;
}

static int sweep_open(sweep *S, int pieces, const ks_tuning *tu, ks_scene **sc, ks_model **mp) {
  memset(S, 0, sizeof *S);
  char *text = scene_text(pieces, 60 * DEG);
  ks_error err = {0};
  int rc = ks_scene_load_string(text, "parallelogram", sc, &err);
  if (!rc) rc = ks_model_compile(*sc, mp, &err);
  free(text);
  CHECK(!rc, "scene: %s", err.text);
  if (rc) return -1;
  const ks_model *m = S->m = *mp;
  S->pieces = pieces;
  CHECK(m->nblock == 1 && m->nbody == pieces + 2, "blocks %d, bodies %d", m->nblock, m->nbody);
  CHECK(!ks_maximal_init(&S->e, m) && !ks_rank_monitor_init(&S->rm, m, tu), "init");
  ref_init(&S->R, m);
  S->on = malloc(sizeof(int) * (size_t)S->R.nr);
  S->hold = calloc((size_t)S->R.nr, sizeof(int));
  S->hold_steps = tu->rank_hold;
  for (int i = 0; i < S->R.nr; i++) S->on[i] = 1;
  S->rho_off = malloc(sizeof(double) * (size_t)S->R.nr);
  S->rho_on = malloc(sizeof(double) * (size_t)S->R.nr);
  /* my poses are the compile's: the initial state at 60° */
  double *q = malloc(sizeof(double) * (size_t)m->nq), d = 0;
  pose(m, pieces, 60 * DEG, q);
  for (int i = 0; i < m->nq; i++) d = fmax(d, fabs(q[i] - m->q0[i]));
  CHECK(d < 1e-9, "pieces %d: poses differ from the compiled q0 by %g", pieces, d);
  free(q);
  return 0;
}

static void sweep_close(sweep *S, ks_scene **sc, ks_model **m) {
  ks_rank_monitor_free(&S->rm);
  ks_maximal_free(&S->e);
  ref_free(&S->R);
  free(S->on);
  free(S->hold);
  free(S->rho_off);
  free(S->rho_on);
  ks_model_free(m);
  ks_scene_free(sc);
}

/* 60° -> -60° -> 60° in steps of 0.25°; the band tau, a switched row held for hold checks. */
static void run(int pieces, double tau_off, double tau_on, int hold) {
  ks_tuning tu = ks_tuning_from_env();
  tu.tau_off = tau_off;
  tu.tau_on = tau_on;
  tu.rank_hold = hold;
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  sweep S;
  char label[96];
  snprintf(label, sizeof label, "%s path, tau %g / %g, hold %d", pieces > 1 ? "Gram" : "dense", tau_off, tau_on,
           hold);
  if (sweep_open(&S, pieces, &tu, &sc, &m)) return;
  int ncol = 6 * m->nbody;
  CHECK((pieces > 1) == (S.rm.gram[0].n > 0), "%s: %d x %d block on the wrong path", label, ncol, S.R.nr);
  CHECK(S.rm.tau_off == tau_off && S.rm.tau_on == tau_on, "%s: monitor's band %g / %g", label, S.rm.tau_off, S.rm.tau_on);
  CHECK(S.R.nr == ncol - 1, "%s: %d active block rows, expected %d (mobility 1)", label, S.R.nr, ncol - 1);
  int off_at_zero = -1;
  double first_off = NAN, first_on = NAN; /* angles of the first switch off / back on, going down */
  int calls = 0, prev_off = 0;
  for (int pass = 0; pass < 2; pass++)
    for (int k = 0; k <= 480; k++) {
      double deg = pass == 0 ? 60 - 0.25 * k : -60 + 0.25 * k;
      int off = step(&S, deg * DEG, label);
      calls++;
      if (k == 0 && pass == 0) CHECK(off == 0, "%s: rows off at the start: %d", label, off);
      if (fabs(deg) < 1e-12 && pass == 0) off_at_zero = off;
      if (pass == 0 && off && !prev_off && isnan(first_off)) first_off = deg;
      if (pass == 0 && !off && prev_off && isnan(first_on)) first_on = deg;
      prev_off = off;
    }
  CHECK(off_at_zero == 1, "%s: %d rows off at 0 deg, expected 1", label, off_at_zero);
  CHECK(S.worst_off == 1, "%s: up to %d rows off at once", label, S.worst_off);
  CHECK(prev_off == 0, "%s: rows still off at the end", label);
  CHECK(S.switches == 4 && S.rm.switches == 4, "%s: %ld switches (monitor %ld), expected 4", label, S.switches,
        S.rm.switches);
  CHECK(S.rm.checks == calls, "%s: %ld checks for %d updates", label, S.rm.checks, calls);
  /* going down, the row goes off at a smaller angle than it comes back on beyond 0 (tau_off < tau_on) */
  CHECK(first_off > 0 && first_on < 0 && -first_on > first_off, "%s: off at %g deg, back on at %g deg", label,
        first_off, first_on);
  printf("%s: %d x %d block; the row goes off at %g deg and comes back at %g deg\n", label, ncol, S.R.nr, first_off,
         first_on);

  /* the hysteresis band: an angle where the critical row's rho lies between
   * tau_off and tau_on keeps the state it comes with */
  double band = NAN;
  for (double deg = first_off; deg < 60 && isnan(band); deg += 0.01) {
    double *q = malloc(sizeof(double) * (size_t)m->nq);
    pose(m, pieces, deg * DEG, q);
    ref_rho(&S.R, m, q, tau_off, S.rho_off);
    ref_rho(&S.R, m, q, tau_on, S.rho_on);
    for (int i = 0; i < S.R.nr; i++)
      if (S.rho_off[i] > tau_off * (1 + 1e-6) && S.rho_on[i] < tau_on * (1 - 1e-6)) band = deg;
    free(q);
  }
  CHECK(!isnan(band), "%s: no angle in the hysteresis band", label);
  if (!isnan(band)) {
    int off1 = step(&S, 60 * DEG, label), off2 = step(&S, band * DEG, label); /* from regular: stays on */
    CHECK(off1 == 0 && off2 == 0, "%s: from 60 deg to %g deg: %d rows off", label, band, off2);
    int off3 = step(&S, 0.0, label), off4 = step(&S, band * DEG, label); /* from singular: stays off */
    CHECK(off3 == 1 && off4 == 1, "%s: from 0 deg to %g deg: %d rows off", label, band, off4);
    /* the row switched off at 0 deg: held off for hold checks even where it is
     * independent (hold - 1 of them left after the check at the band angle), on at the next */
    for (int k = 0; k < hold - 1; k++) {
      int off = step(&S, 60 * DEG, label);
      CHECK(off == 1, "%s: at 60 deg %d checks after the switch: %d rows off (held: 1)", label, k + 2, off);
    }
    int off5 = step(&S, 60 * DEG, label);
    CHECK(off5 == 0, "%s: back at 60 deg: %d rows off", label, off5);
  }
  CHECK(S.mismatches == 0, "%s: %d decisions differ from the reference", label, S.mismatches);
  sweep_close(&S, &sc, &m);
}

int main(void) {
  ks_tuning d = ks_tuning_from_env();
  run(1, d.tau_off, d.tau_on, 0);
  run(3, d.tau_off, d.tau_on, 0);
  run(1, 0.2, 0.3, 0);
  run(3, 0.2, 0.3, 0);
  run(1, d.tau_off, d.tau_on, d.rank_hold); /* the default hold (30 checks: longer than the 0.25 deg steps' band) */
  run(3, d.tau_off, d.tau_on, d.rank_hold);
  return tu_result("rank_monitor");
}
