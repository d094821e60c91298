/* The 3-D maximal engine behind the engine interface (maximal_engine.h). */
#include "engine/maximal/maximal_engine.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "integrate/error_weights.h"
#include "solver/klu_solver.h"
#include "model/kinematics.h"
#include "engine/maximal/newton_analytic.h"
#include "solver/parallel.h"
#include "model/projection.h"
#include "base/spatial.h"

/* Model's q0, v0 into y. */
static void initial(void *data, double *y) {
  ks_maximal_engine *me = data;
  if (me->m->nq == 0) return; /* no unknowns: y may be NULL */
  memcpy(y, me->m->q0, sizeof(double) * (size_t)me->m->nq);
  memcpy(y + me->eng->off_v, me->m->v0, sizeof(double) * (size_t)me->m->nv);
}

/* Consistent multipliers and ẏ for the q, v in y at time t: λ and v̇ from the
 * acceleration-level system, μ = 0, ṙ = v, ṗ = ½ Gᵀ ω. */
static int consistent(void *data, double t, double *y, double *yp) {
  ks_maximal_engine *me = data;
  const ks_model *m = me->m;
  ks_maximal *e = me->eng;
  memset(y + e->off_lam, 0, sizeof(double) * (size_t)(e->ny - e->off_lam));
  memset(yp, 0, sizeof(double) * (size_t)e->ny);
  if (ks_maximal_accelerations(e, t, y, y + e->off_v, yp + e->off_v, y + e->off_lam)) return KS_ERR_SINGULAR;
  for (int b = 0; b < m->nbody; b++) {
    int oq = m->body_qadr[b], ov = m->body_vadr[b];
    memcpy(yp + oq, y + e->off_v + ov, 3 * sizeof(double));
    if (m->body_particle[b]) continue;
    double G[12];
    ks_quat_gmat(G, y + oq + 3);
    for (int i = 0; i < 4; i++) {
      double s4 = 0;
      for (int k = 0; k < 3; k++) s4 += G[4 * k + i] * y[e->off_v + ov + 3 + k];
      yp[oq + 3 + i] = 0.5 * s4;
    }
  }
  return 0;
}

/* The GGL residual; > 0 when not finite. */
static int residual(void *data, double t, const double *y, const double *yp, double *F) {
  ks_maximal_engine *me = data;
  ks_maximal_residual(me->eng, t, y, yp, F);
  for (int64_t i = 0; i < me->eng->ny; i++)
    if (!isfinite(F[i])) return 1; /* recoverable: IDA retries with a smaller step */
  return 0;
}

/* Newton matrix values: analytic, or coloured finite differences (fd_jacobian). */
static void newton(void *data, double t, double cj, const double *y, const double *yp, const double *r,
                   double *val) {
  ks_maximal_engine *me = data;
  if (me->opt.fd_jacobian)
    ks_newton_matrix_fill(&me->nm, me->eng, t, cj, y, yp, r, val);
  else
    ks_newton_matrix_fill_analytic(&me->nm, me->eng, t, cj, y, yp, val);
}

/* The Newton-matrix pattern. */
static ks_csc *pattern(void *data) { return &((ks_maximal_engine *)data)->nm.A; }

/* The split solver of the 3-D Newton matrix (parallel.h): each body owns its
 * coordinates, speeds and quaternion-norm row, each joint row its two bodies. */
SUNLinearSolver ks_maximal_split_solver(SUNContext ctx, const ks_maximal *e, const ks_csc *A, int threads) {
  const ks_model *m = e->m;
  int64_t n = e->ny;
  int *owner = malloc(sizeof(int) * (size_t)(2 * n + 1));
  if (!owner) return NULL;
  for (int64_t i = 0; i < 2 * n; i++) owner[i] = -2;
  for (int b = 0; b < m->nbody; b++) {
    int nq = m->body_particle[b] ? 3 : 7, nv = m->body_particle[b] ? 3 : 6;
    for (int k = 0; k < nq; k++) owner[2 * (m->body_qadr[b] + k)] = owner[2 * (m->body_qadr[b] + k) + 1] = b;
    for (int k = 0; k < nv; k++) {
      int64_t i = e->off_v + m->body_vadr[b] + k;
      owner[2 * i] = owner[2 * i + 1] = b;
    }
    if (!m->body_particle[b]) {
      int64_t i = e->off_mu + m->nrow_active + m->body_quatrow[b];
      owner[2 * i] = owner[2 * i + 1] = b;
    }
  }
  for (int a = 0; a < m->nrow_active; a++) {
    int j = m->row_joint[m->active_row[a]];
    ks_parallel_joint_owners(m, j, owner + 2 * (e->off_lam + a));
    ks_parallel_joint_owners(m, j, owner + 2 * (e->off_mu + a));
  }
  return ks_parallel_split_owners(ctx, m, n, owner, A, threads);
}

/* KLU in the chosen ordering, or the split solver on two cores (parallel.h). */
static SUNLinearSolver linsol(void *data, SUNContext ctx, void *ida) {
  ks_maximal_engine *me = data;
  SUNLinearSolver LS = NULL;
  if (ks_parallel_split_wanted(me->eng->ny, me->opt.threads))
    LS = ks_maximal_split_solver(ctx, me->eng, &me->nm.A, me->opt.threads);
  if (LS) return LS;
  (void)ida;
  int ord = ks_ordering_resolve_model(me->opt.ordering, me->m);
  if (ks_newton_order_init(&me->order, me->eng, ord)) return NULL;
  me->choice.ordering = ord;
  me->choice.order = &me->order;
  return ks_klu_solver_new(ctx, me->eng->ny, ks_ordering_configure_klu, &me->choice);
}

/* Force scale of the mechanism at y: its weight, at least 1 N. */
static double force_scale(const ks_maximal_engine *me, const double *y) {
  const ks_model *m = me->m;
  double w = 0;
  for (int b = 0; b < m->nbody; b++) w += m->body_mass[b];
  double F = w * ks_vec3_norm(m->gravity);
  /* the constraint loads at the start: a small, fast mechanism (Andrews' squeezer:
   * 0.1 kg, no gravity, 100 N joint loads) has forces far above its weight */
  const double *lam = y + me->eng->off_lam;
  for (int a = 0; a < m->nrow_active; a++) {
    int r = m->active_row[a];
    double l = fabs(lam[a]) / (m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0);
    if (l > F) F = l;
  }
  return F > 0 ? F : 1.0;
}

/* Tolerances of λ (rtol x lam_relax x the force scale, times the length
 * scale for moment rows) and μ (ks_mu_atol_factor x the length scale). */
static void alg_tolerances(void *data, const double *y, double rtol, double lam_relax, double *a) {
  ks_maximal_engine *me = data;
  const ks_model *m = me->m;
  const ks_tuning *tu = &me->tune;
  double F = force_scale(me, y), fl = ks_lam_atol_factor(tu, rtol, lam_relax), fm = ks_mu_atol_factor(tu);
  for (int k = 0; k < m->nrow_active; k++) {
    int r = m->active_row[k];
    double scale = m->row_kind[r] == KS_ROW_ANGULAR ? F * m->length_scale : F;
    a[k] = fl * scale;
  }
  for (int64_t i = me->eng->off_mu - me->eng->off_lam; i < me->eng->ny - me->eng->off_lam; i++)
    a[i] = fm * m->length_scale;
}

/* The floor: coordinates by the length scale (quaternions by 1), speeds by a
 * speed scale V (the largest body speed now, at least sqrt(g L)), rates by V / L;
 * multipliers 0. */
static void floor_scales(void *data, const double *y, double k, double *f) {
  ks_maximal_engine *me = data;
  const ks_model *m = me->m;
  double L = m->length_scale;
  double g = sqrt(m->gravity[0] * m->gravity[0] + m->gravity[1] * m->gravity[1] + m->gravity[2] * m->gravity[2]);
  double V = sqrt(g * L);
  int64_t ov = me->eng->off_v;
  for (int b = 0; b < m->nbody; b++) {
    const double *v = y + ov + m->body_vadr[b];
    V = fmax(V, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    if (!m->body_particle[b]) V = fmax(V, L * sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]));
  }
  memset(f, 0, sizeof(double) * (size_t)me->eng->ny);
  for (int b = 0; b < m->nbody; b++) {
    int p = m->body_particle[b];
    for (int i = 0; i < (p ? 3 : 7); i++) f[m->body_qadr[b] + i] = k * (i < 3 ? L : 1.0);
    for (int i = 0; i < (p ? 3 : 6); i++) f[ov + m->body_vadr[b] + i] = k * (i < 3 ? V : V / L);
  }
}

/* Project q, v of y onto the active rows. */
static int project(void *data, double *y) {
  ks_maximal_engine *me = data;
  return ks_project_state(me->eng, y, y + me->eng->off_v);
}

/* The rank monitor after a step. */
static int rank_update(void *data, const double *y) {
  ks_maximal_engine *me = data;
  return ks_rank_monitor_update(&me->rm, me->eng, y);
}

/* Violations after a step, and the joint angles and quaternion signs followed
 * at every step, so that output rows far apart still report continuous (never
 * wrapped) angles. */
static void after_step(void *data, const double *y, ks_sim_stats *st) {
  ks_maximal_engine *me = data;
  const ks_model *m = me->m;
  double p, v;
  ks_maximal_violation(me->eng, y, y + me->eng->off_v, &p, &v);
  if (p > st->max_position_violation) st->max_position_violation = p;
  if (v > st->max_velocity_violation) st->max_velocity_violation = v;
  for (int j = 0; j < m->njoint; j++) {
    int t = m->joint_type[j];
    if (m->joint_nq[j] == 0 || t == KS_JOINT_PRISMATIC) continue;
    double qj[7];
    ks_joint_state(m, j, y, y + me->eng->off_v, me->out.qprev + 7 * j, qj, NULL);
    memcpy(me->out.qprev + 7 * j, qj, sizeof(double) * (size_t)m->joint_nq[j]);
  }
}

/* The body or joint an unknown belongs to, as text. */
static void describe(const void *data, int64_t i, char *buf, size_t n) {
  const ks_maximal_engine *me = data;
  const ks_model *m = me->m;
  const ks_maximal *e = me->eng;
  if (i < e->off_lam) {
    int64_t k = i < e->off_v ? i : i - e->off_v;
    const int *adr = i < e->off_v ? m->body_qadr : m->body_vadr;
    int b = 0;
    while (b + 1 < m->nbody && adr[b + 1] <= k) b++;
    snprintf(buf, n, "body '%s' (%s)", m->scene->bodies[b].name, i < e->off_v ? "coordinates" : "speeds");
  } else {
    int64_t a = i < e->off_mu ? i - e->off_lam : i - e->off_mu;
    if (a < m->nrow_active) {
      int r = m->active_row[a];
      snprintf(buf, n, "joint '%s' (constraint %s)", m->scene->joints[m->row_joint[r]].name,
               ks_comp_name(m->row_comp[r]));
    } else {
      int q = (int)(a - m->nrow_active), b = 0;
      while (b < m->nbody && m->body_quatrow[b] != q) b++;
      snprintf(buf, n, "body '%s' (quaternion norm)", b < m->nbody ? m->scene->bodies[b].name : "?");
    }
  }
}

/* The engine's statistics: colours and their residuals, solves, rank checks. */
static void stats(const void *data, ks_sim_stats *st) {
  const ks_maximal_engine *me = data;
  st->colours = me->opt.fd_jacobian ? me->nm.ncolour : 0;
  /* residual evaluations of the coloured Jacobian count too */
  if (me->opt.fd_jacobian) st->res_evals += st->jac_evals * me->nm.ncolour;
  st->accel_solves = me->eng->nkkt;
  st->rank_checks = me->rm.checks;
  st->rank_switches = me->rm.switches;
  st->formulation = KS_FORMULATION_MAXIMAL;
  st->ordering = me->choice.order ? me->choice.ordering : -1; /* -1: the split solver's own orders */
}

/* The output frame at y from the 3-D acceleration-level system. */
static int frame(void *data, double t, const double *y, ks_output_frame *f, ks_error *err) {
  ks_maximal_engine *me = data;
  return ks_maximal_output_frame(&me->out, t, y, y + me->eng->off_v, f, err);
}

/* The state is in maximal coordinates already. */
static void maximal_state(void *data, const double *y, const double **q, const double **v) {
  ks_maximal_engine *me = data;
  *q = y;
  *v = y + me->eng->off_v;
}

/* Free the engine (after its integrator, whose linear solver uses the order). */
static void destroy(void *data) {
  ks_maximal_engine *me = data;
  if (!me) return;
  ks_matrix_order_free(&me->order);
  ks_newton_matrix_free(&me->nm);
  ks_rank_monitor_free(&me->rm);
  ks_maximal_output_free(&me->out);
  free(me);
}

static const ks_engine_ops maximal_ops = {
    .name = "maximal",
    .mode_note = "",
    .initial = initial,
    .consistent = consistent,
    .residual = residual,
    .newton = newton,
    .pattern = pattern,
    .linsol = linsol,
    .alg_tolerances = alg_tolerances,
    .floor = floor_scales,
    .project = project,
    .rank_update = rank_update,
    .after_step = after_step,
    .describe = describe,
    .stats = stats,
    .frame = frame,
    .maximal_state = maximal_state,
    .destroy = destroy,
};

/* Create the engine. */
int ks_maximal_engine_create(const ks_model *m, ks_maximal *eng, const ks_sim_options *o, ks_engine *out,
                             ks_error *err) {
  memset(out, 0, sizeof *out);
  ks_maximal_engine *me = calloc(1, sizeof *me);
  if (!me) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  me->m = m;
  me->opt = *o;
  me->eng = eng;
  me->tune = ks_tuning_from_env();
  int rc = ks_newton_matrix_init(&me->nm, eng);
  if (!rc) rc = ks_rank_monitor_init(&me->rm, m, &me->tune);
  if (!rc) rc = ks_maximal_output_init(&me->out, eng);
  if (rc) {
    destroy(me);
    return ks_error_set(err, rc, "out of memory setting up the simulation");
  }
  *out = (ks_engine){.ops = &maximal_ops, .data = me, .m = m, .ny = eng->ny, .off_alg = eng->off_lam,
                     .nlam = eng->off_mu - eng->off_lam, .monitored = me->rm.nblock > 0, .newton_test = 1};
  return 0;
}
