/* The planar engine: GGL index-2 DAE in (x, y, θ) per body on IDA + KLU. */
#include "engine/planar/planar_engine.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <nvector/nvector_serial.h>

#include "kanesim/putd.h"
#include "linalg/block_rank.h"
#include "linalg/dense_limits.h"
#include "model/structure.h"
#include "integrate/error_weights.h"
#include "integrate/ida_driver.h"
#include "solver/klu_solver.h"
#include "solver/parallel.h"
#include "engine/planar/planar_fill.h"
#include "engine/planar/planar_kkt.h"
#include "engine/planar/planar_loads.h"
#include "engine/planar/planar_rank.h"
#include "engine/planar/planar_rows.h"

/* Relative rank tolerance of the in-plane loop-block PUTD (as ks_rank_decide's KS_RANK_TOL). */
#define PLANAR_RANK_TOL 1e-8

struct ks_planar_engine {
  const ks_model *m;
  ks_pmodel p;
  ks_sim_options opt;
  int na;              /* active rows */
  int *act;            /* (na) index into p.rows */
  int nrow_dropped;    /* dependent rows of the rank decision */
  int loads_in_plane;  /* the 3-D joint loads follow from the in-plane λ alone (planar_loads.h) */
  long naccel;         /* acceleration-level solves of output rows */
  int64_t ny, off_v, off_lam, off_mu;
  int *row_on;         /* (na) 1: enforced; 0: switched off by the rank monitor (λ = μ = 0) */
  ks_planar_rank rank; /* the loop blocks' rank monitor over the active rows */
  ks_csc A;            /* Newton-matrix pattern */
  ks_planar_fill fill; /* residual and Newton fill on threads (planar_fill.h) */
  ks_planar_kkt kkt;   /* acceleration-level / projection system [W Jᵀ; J 0] */
  double *f;           /* (np) forces */
  ks_tuning tune;      /* experiment knobs (tuning.h), read at create */
  ks_maximal *kin;     /* the model's maximal equations (the caller's): joint frames of the loads */
  ks_maximal_output out; /* output frames in maximal coordinates (and the 3-D loads of a scene not flat) */
  double *qmax, *vmax; /* (nq), (nv) the state in maximal coordinates */
};

/* The GGL residual (planar_fill.h: rows and coordinates on threads). */
void ks_planar_engine_residual(ks_planar_engine *pe, double t, const double *y, const double *yp,
                               double *F) {
  ks_pmodel_forces(&pe->p, y, y + pe->off_v, pe->f);
  ks_planar_fill_residual(&pe->fill, &pe->p, pe->row_on, pe->f, y, yp, F);
  (void)t;
}

/* Add val at (row, col) of the pattern (entries outside it are structurally zero). */
static void put(const ks_csc *A, double *val, int64_t row, int64_t col, double x) {
  int64_t k = ks_csc_find(A, row, col);
  if (k >= 0) val[k] += x;
}

/* Newton matrix ∂F/∂y + cj ∂F/∂ẏ (planar_fill.h; the force elements after, serial). */
void ks_planar_engine_newton(ks_planar_engine *pe, double t, double cj, const double *y,
                             const double *yp, const ks_csc **Aout, double *val) {
  const ks_pmodel *p = &pe->p;
  const ks_csc *A = &pe->A;
  int64_t ov = pe->off_v;
  const double *q = y, *v = y + ov;
  if (Aout) *Aout = A;
  ks_planar_fill_newton(&pe->fill, p, pe->row_on, cj, y, val); /* all but the force elements */
  /* state-dependent forces: −∂f/∂q, −∂f/∂v of each element by central
   * differences over its 6 + 6 local unknowns (springs, prismatic forces: few,
   * O(1) each); everything else above is analytic */
  double *qw = (double *)q, *vw = (double *)v;
  for (int k = 0; k < p->nforce; k++) {
    const int *loc = p->force_loc + 6 * k;
    for (int c = 0; c < 12; c++) {
      int64_t i = loc[c % 6];
      if (i < 0) continue;
      double *x = c < 6 ? qw + i : vw + i, x0 = *x, h = 6e-6 * fmax(1.0, fabs(x0)), fp[6], fm[6];
      *x = x0 + h;
      ks_pforce_eval(p, k, q, v, fp);
      *x = x0 - h;
      ks_pforce_eval(p, k, q, v, fm);
      *x = x0;
      for (int rr = 0; rr < 6; rr++)
        if (loc[rr] >= 0) put(A, val, ov + loc[rr], (c < 6 ? 0 : ov) + i, -(fp[rr] - fm[rr]) / (2 * h));
    }
  }
  (void)t;
  (void)yp;
}

/* The Newton-matrix pattern (fixed for the run). */
static int build_pattern(ks_planar_engine *pe) {
  const ks_pmodel *p = &pe->p;
  int np = p->np;
  int64_t ov = pe->off_v, ol = pe->off_lam, om = pe->off_mu;
  ks_pattern_builder pb = {0, 0, NULL};
  int rc = 0;
  for (int i = 0; i < np && !rc; i++)
    rc = ks_pattern_add(&pb, i, i) | ks_pattern_add(&pb, i, ov + i) | ks_pattern_add(&pb, ov + i, ov + i);
  for (int a = 0; a < pe->na && !rc; a++) {
    const ks_prow *r = p->rows + pe->act[a];
    if (pe->m->joint_block[r->joint] >= 0) /* the monitor may switch it off: λ = μ = 0 rows */
      rc |= ks_pattern_add(&pb, ol + a, ol + a) | ks_pattern_add(&pb, om + a, om + a);
    for (int z = 0; z < 6 && !rc; z++) {
      int64_t i = r->loc[z];
      if (!ks_prow_grad_mask(r, z)) continue;
      rc |= ks_pattern_add(&pb, ol + a, ov + i) | ks_pattern_add(&pb, om + a, i) |
            ks_pattern_add(&pb, i, om + a) | ks_pattern_add(&pb, ov + i, ol + a) |
            ks_pattern_add(&pb, ol + a, i);
      for (int zz = 0; zz < 6; zz++) {
        int64_t k = r->loc[zz];
        if (k < 0 || !ks_prow_hess_mask(r->kind, z, zz)) continue;
        rc |= ks_pattern_add(&pb, i, k) | ks_pattern_add(&pb, ov + i, k);
      }
    }
  }
  for (int k = 0; k < p->nforce && !rc; k++) {
    const int *loc = p->force_loc + 6 * k;
    for (int r = 0; r < 6; r++)
      for (int c = 0; c < 6; c++)
        if (loc[r] >= 0 && loc[c] >= 0)
          rc |= ks_pattern_add(&pb, ov + loc[r], loc[c]) | ks_pattern_add(&pb, ov + loc[r], ov + loc[c]);
  }
  if (rc) {
    free(pb.pairs);
    return KS_ERR_MEMORY;
  }
  return ks_pattern_finish(&pb, pe->ny, pe->ny, &pe->A);
}

/* The rank decision of a large in-plane loop block (rows (nr), n coordinates
 * numbered by col) by sparse QR (block_rank.c), as the 3-D compile does
 * (assembly.c): COLAMD order first, the given order (tree rows first) again
 * if that one would drop a tree row. The Gram-matrix decision used before
 * (ks_planar_rank_block) fills in on a ladder: creating `gen ladder --n 3000`
 * in planar mode did not finish in 300 s. Dependent rows get on[] = 0. */
static int rank_decide_sparse(ks_planar_engine *pe, const int *rows, int nr, int n, const int *col,
                              const double *q, int *on) {
  const ks_model *m = pe->m;
  const ks_pmodel *p = &pe->p;
  int64_t *cp = malloc(sizeof(int64_t) * ((size_t)nr + 1)), *ri = malloc(sizeof(int64_t) * (6 * (size_t)nr + 1));
  double *val = malloc(sizeof(double) * (6 * (size_t)nr + 1));
  int *dep = malloc(sizeof(int) * ((size_t)nr + 1));
  int rc = !cp || !ri || !val || !dep ? KS_ERR_MEMORY : 0;
  int64_t nnz = 0;
  double maxnorm = 0;
  for (int i = 0; i < nr && !rc; i++) {
    const ks_prow *r = p->rows + rows[i];
    double phi, g[6], wr = r->kind == KS_PROW_ANGLE ? m->length_scale : 1.0, norm2 = 0;
    ks_prow_eval(r, q, &phi, g, NULL);
    cp[i] = nnz;
    for (int z = 0; z < 6; z++) { /* entries of one column in increasing row order */
      int best = -1;
      for (int y = 0; y < 6; y++)
        if (r->loc[y] >= 0 && (nnz == cp[i] || col[r->loc[y]] > ri[nnz - 1]) &&
            (best < 0 || col[r->loc[y]] < col[r->loc[best]]))
          best = y;
      if (best < 0) break;
      double x = g[best] * wr / (best % 3 == 2 ? m->length_scale : 1.0);
      ri[nnz] = col[r->loc[best]];
      val[nnz++] = x;
      norm2 += x * x;
    }
    if (norm2 > maxnorm) maxnorm = norm2;
  }
  if (!rc) {
    cp[nr] = nnz;
    double tol = PLANAR_RANK_TOL * sqrt(maxnorm);
    long rank = ks_block_rank_sparse(n, nr, cp, ri, val, tol, 1, dep);
    int tree_dropped = 0;
    for (int i = 0; i < nr && rank >= 0; i++)
      if (dep[i] && m->joint_in_tree[p->rows[rows[i]].joint]) tree_dropped = 1;
    if (tree_dropped) { /* again with the tree rows first, along the tree (ks_tree_row_order) */
      int *jr = malloc(sizeof(int) * ((size_t)nr + 1)), *order = NULL;
      for (int i = 0; jr && i < nr; i++) jr[i] = p->rows[rows[i]].joint;
      if (jr) order = ks_tree_row_order(m, jr, nr);
      rank = order ? ks_block_rank_sparse_order(n, nr, cp, ri, val, tol, order, dep) : -1;
      free(jr);
      free(order);
    }
    if (rank < 0) rc = KS_ERR_MEMORY;
    for (int i = 0; i < nr && !rc; i++)
      if (dep[i]) on[rows[i]] = 0;
  }
  free(cp); free(ri); free(val); free(dep);
  return rc;
}

/* Drop the dependent in-plane rows of each loop block: ordered decision on
 * the block's rows (tree joints' rows first, θ columns divided by the length
 * scale, as ks_rank_decide does in 3-D) at the initial state: the dense
 * ordered PUTD, or for a block too large for it the same decision from the
 * sparse Gram factor (planar_rank.h). */
static int rank_decide(ks_planar_engine *pe, const double *q) {
  const ks_model *m = pe->m;
  const ks_pmodel *p = &pe->p;
  int *all = malloc(sizeof(int) * ((size_t)p->nrow + 1));
  int *on = malloc(sizeof(int) * ((size_t)p->nrow + 1));
  int *col = malloc(sizeof(int) * ((size_t)p->np + 1));
  ks_planar_rank pr;
  memset(&pr, 0, sizeof pr);
  int rc = !all || !on || !col ? KS_ERR_MEMORY : 0;
  if (!rc) {
    for (int i = 0; i < p->nrow; i++) all[i] = i, on[i] = 1;
    for (int i = 0; i < p->np; i++) col[i] = -1;
    rc = ks_planar_rank_init(&pr, p, all, p->nrow, pe->tune.rank_hold);
  }
  /* the one-time decision's dense/sparse threshold (dense_limits.h), as the 3-D compile's */
  double dense_limit = isnan(pe->tune.rank_dense_limit) ? KS_DENSE_ONCE_LIMIT : pe->tune.rank_dense_limit;
  for (int k = 0; k < pr.nblock && !rc; k++) {
    int r0 = pr.adr[k], nr = pr.adr[k + 1] - r0, n = 0;
    const int *rows = pr.rows + r0;
    for (int i = 0; i < nr; i++)
      for (int z = 0; z < 6; z++) {
        int c = p->rows[rows[i]].loc[z];
        if (c >= 0 && col[c] < 0) col[c] = n++;
      }
    if (nr > 0 && (double)n * nr > dense_limit) {
      rc = rank_decide_sparse(pe, rows, nr, n, col, q, on);
    } else if (nr > 0) {
      double *Bt = calloc((size_t)n * nr + 1, sizeof(double));
      double *work = malloc(sizeof(double) * (ks_putd_workspace(n, nr) + 1));
      int *iwork = malloc(sizeof(int) * (ks_putd_iworkspace(n, nr) + 1));
      if (!Bt || !work || !iwork) {
        rc = KS_ERR_MEMORY;
      } else {
        for (int i = 0; i < nr; i++) {
          const ks_prow *r = p->rows + rows[i];
          double phi, g[6];
          ks_prow_eval(r, q, &phi, g, NULL);
          double wr = r->kind == KS_PROW_ANGLE ? m->length_scale : 1.0; /* an angle row: length x angle */
          for (int z = 0; z < 6; z++)
            if (r->loc[z] >= 0) Bt[(size_t)i * n + col[r->loc[z]]] += g[z] * wr / (z % 3 == 2 ? m->length_scale : 1.0);
        }
        ks_putd f;
        ks_putd_options opt = {KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, PLANAR_RANK_TOL};
        if (ks_putd_factor(&f, n, nr, Bt, n, &opt, work, iwork) < 0) rc = KS_ERR_ARGUMENT;
        else
          for (int i = f.rank; i < nr; i++) on[rows[f.perm[i]]] = 0;
      }
      free(Bt); free(work); free(iwork);
    }
    for (int i = 0; i < nr; i++)
      for (int z = 0; z < 6; z++) {
        int c = p->rows[rows[i]].loc[z];
        if (c >= 0) col[c] = -1;
      }
  }
  pe->na = 0;
  if (!rc)
    for (int i = 0; i < p->nrow; i++)
      if (on[i]) pe->act[pe->na++] = i;
  pe->nrow_dropped = p->nrow - pe->na;
  ks_planar_rank_free(&pr);
  free(all); free(on); free(col);
  return rc;
}

/* Solve the acceleration-level system in place (pe->kkt.rhs) at q with the
 * rows on (NULL: all). Returns 0 or KS_ERR_SINGULAR. */
static int kkt_solve(ks_planar_engine *pe, const double *q, const int *on) {
  return ks_planar_kkt_solve(&pe->kkt, &pe->p, pe->act, pe->na, q, on);
}

/* The right-hand side [f; −J̇v] of the acceleration-level system at (q, v) into
 * kkt.rhs (rows with on[a] == 0 get 0; on NULL: every row enforced). */
static void accel_rhs(ks_planar_engine *pe, const double *q, const double *v, const int *on) {
  const ks_pmodel *p = &pe->p;
  int np = p->np;
  double *rhs = pe->kkt.rhs;
  ks_pmodel_forces(p, q, v, rhs);
  for (int a = 0; a < pe->na; a++) {
    const ks_prow *r = p->rows + pe->act[a];
    double phi, g[6], H[36], gam = 0;
    rhs[np + a] = 0;
    if (on && !on[a]) continue;
    ks_prow_eval(r, q, &phi, g, H);
    for (int z = 0; z < 6; z++)
      for (int zz = 0; zz < 6; zz++)
        if (r->loc[z] >= 0 && r->loc[zz] >= 0) gam += H[6 * z + zz] * v[r->loc[z]] * v[r->loc[zz]];
    rhs[np + a] = -gam;
  }
}

/* Consistent ẏ, λ (μ = 0) for the q, v in y: the acceleration-level system
 * [M Jᵀ; J 0] [v̇; −λ] = [f; −J̇v] (only at the start and at restarts). */
static int consistent_vectors(ks_planar_engine *pe, double t, double *y, double *yp) {
  const ks_pmodel *p = &pe->p;
  int np = p->np, na = pe->na;
  const double *q = y, *v = y + pe->off_v;
  double *rhs = pe->kkt.rhs;
  accel_rhs(pe, q, v, pe->row_on);
  int rc = kkt_solve(pe, q, pe->row_on);
  if (rc) return rc;
  memset(y + pe->off_lam, 0, sizeof(double) * (size_t)(pe->ny - pe->off_lam));
  memset(yp, 0, sizeof(double) * (size_t)pe->ny);
  for (int i = 0; i < np; i++) {
    yp[i] = v[i];
    yp[pe->off_v + i] = rhs[i];
  }
  for (int a = 0; a < na; a++) y[pe->off_lam + a] = -rhs[np + a];
  (void)t;
  return 0;
}

/* Accelerations and multipliers at the output state y, every active row
 * enforced (the rank monitor's switches only concern the integration). */
int ks_planar_engine_output_accelerations(ks_planar_engine *pe, const double *y, const double **acc,
                                          const double **lam) {
  int np = pe->p.np;
  accel_rhs(pe, y, y + pe->off_v, NULL);
  int rc = kkt_solve(pe, y, NULL);
  if (rc) return rc;
  for (int a = 0; a < pe->na; a++) pe->kkt.rhs[np + a] = -pe->kkt.rhs[np + a];
  pe->naccel++;
  *acc = pe->kkt.rhs;
  *lam = pe->kkt.rhs + np;
  return 0;
}

/* The state y in maximal coordinates. */
static void op_maximal_state(void *data, const double *y, const double **q, const double **v) {
  ks_planar_engine *pe = data;
  ks_pmodel_to_maximal(&pe->p, y, y + pe->off_v, pe->qmax, pe->vmax);
  *q = pe->qmax;
  *v = pe->vmax;
}

/* The output frame at y: accelerations from the planar acceleration-level
 * system and, when the scene is flat (planar_loads.h), the joint loads from its
 * in-plane multipliers, so that the 3-D system is never built; a scene that is
 * not flat takes its loads (and with them its accelerations) from the 3-D
 * system (maximal_output.h). */
static int op_frame(void *data, double t, const double *y, ks_output_frame *f, ks_error *err) {
  ks_planar_engine *pe = data;
  const double *q, *v;
  op_maximal_state(pe, y, &q, &v);
  if (f->load && !pe->loads_in_plane) return ks_maximal_output_frame(&pe->out, t, q, v, f, err);
  const double *acc, *lam;
  if (ks_planar_engine_output_accelerations(pe, y, &acc, &lam)) return ks_maximal_output_singular(pe->m, t, err);
  ks_pmodel_accel_to_maximal(&pe->p, acc, pe->out.vdot);
  if (f->load) {
    ks_maximal_kinematics(pe->kin, q, NULL); /* poses for the joint frames */
    ks_planar_joint_loads(&pe->p, pe->act, pe->na, y, lam, pe->kin->xpos, pe->kin->xmat, f->load);
  }
  ks_maximal_output_motion(&pe->out, t, q, v, pe->out.vdot, f);
  return 0;
}

/* Project q, v of y onto the enforced rows (mass-weighted least change):
 * Gauss-Newton on φ = 0 to 1e-13 x the length scale, then J v = 0. */
static int project_state(ks_planar_engine *pe, double *y) {
  const ks_pmodel *p = &pe->p;
  int np = p->np;
  double *q = y, *v = y + pe->off_v, tol = 1e-13 * pe->m->length_scale;
  for (int it = 0; it < 31; it++) {
    double worst = 0;
    for (int a = 0; a < pe->na; a++) {
      double phi = 0, g[6];
      if (pe->row_on[a]) ks_prow_eval(p->rows + pe->act[a], q, &phi, g, NULL);
      pe->kkt.rhs[np + a] = -phi;
      worst = fmax(worst, fabs(phi));
    }
    if (worst <= tol) break;
    if (it == 30) return KS_ERR_ASSEMBLY;
    memset(pe->kkt.rhs, 0, sizeof(double) * (size_t)np);
    if (kkt_solve(pe, q, pe->row_on)) return KS_ERR_SINGULAR;
    for (int i = 0; i < np; i++) q[i] += pe->kkt.rhs[i];
  }
  memset(pe->kkt.rhs, 0, sizeof(double) * (size_t)np);
  for (int a = 0; a < pe->na; a++) {
    const ks_prow *r = p->rows + pe->act[a];
    double phi, g[6], jv = 0;
    if (pe->row_on[a]) {
      ks_prow_eval(r, q, &phi, g, NULL);
      for (int z = 0; z < 6; z++)
        if (r->loc[z] >= 0) jv += g[z] * v[r->loc[z]];
    }
    pe->kkt.rhs[np + a] = -jv;
  }
  if (kkt_solve(pe, q, pe->row_on)) return KS_ERR_SINGULAR;
  for (int i = 0; i < np; i++) v[i] += pe->kkt.rhs[i];
  return 0;
}

/* The model's q0, v0 in planar coordinates into y. */
static void op_initial(void *data, double *y) {
  ks_planar_engine *pe = data;
  ks_pmodel_from_maximal(&pe->p, pe->m->q0, pe->m->v0, y, y + pe->off_v);
}

/* Consistent λ, ẏ at (t, y). */
static int op_consistent(void *data, double t, double *y, double *yp) {
  return consistent_vectors(data, t, y, yp);
}

/* The residual; > 0 when not finite (checked on the fill's threads). */
static int op_residual(void *data, double t, const double *y, const double *yp, double *F) {
  ks_planar_engine *pe = data;
  ks_planar_engine_residual(pe, t, y, yp, F);
  int bad = 0;
#pragma omp parallel for num_threads(pe->fill.threads) if (pe->fill.threads > 1) schedule(static) reduction(|: bad)
  for (int64_t i = 0; i < pe->ny; i++) bad |= !isfinite(F[i]);
  return bad;
}

/* The Newton matrix's values. */
static void op_newton(void *data, double t, double cj, const double *y, const double *yp, const double *r,
                      double *val) {
  ks_planar_engine_newton(data, t, cj, y, yp, NULL, val);
  (void)r;
}

/* The Newton-matrix pattern. */
static ks_csc *op_pattern(void *data) { return &((ks_planar_engine *)data)->A; }

/* The split solver of the planar Newton matrix [p (np) | v (np) | λ (na) | μ (na)]
 * (parallel.h): bodies own their coordinates and speeds, rows their two bodies. */
static SUNLinearSolver planar_split_solver(SUNContext ctx, const ks_pmodel *p, const int *act, int na,
                                         const ks_csc *A, int threads) {
  const ks_model *m = p->m;
  int64_t np = p->np, n = 2 * np + 2 * (int64_t)na;
  int *owner = malloc(sizeof(int) * (size_t)(2 * n + 1));
  if (!owner) return NULL;
  for (int64_t i = 0; i < 2 * n; i++) owner[i] = -2;
  for (int b = 0; b < m->nbody; b++) {
    int nc = m->body_particle[b] ? 2 : 3;
    for (int k = 0; k < nc; k++)
      for (int half = 0; half < 2; half++) { /* coordinates, then speeds */
        int64_t i = p->padr[b] + k + half * np;
        owner[2 * i] = owner[2 * i + 1] = b;
      }
  }
  for (int a = 0; a < na; a++) {
    int j = p->rows[act[a]].joint;
    ks_parallel_joint_owners(m, j, owner + 2 * (2 * np + a));
    ks_parallel_joint_owners(m, j, owner + 2 * (2 * np + na + a));
  }
  return ks_parallel_split_owners(ctx, m, n, owner, A, threads);
}

/* KLU, or the split solver on two cores (parallel.h). */
static SUNLinearSolver op_linsol(void *data, SUNContext ctx, void *ida) {
  ks_planar_engine *pe = data;
  (void)ida;
  SUNLinearSolver LS = NULL;
  if (ks_parallel_split_wanted(pe->ny, pe->opt.threads))
    LS = planar_split_solver(ctx, &pe->p, pe->act, pe->na, &pe->A, pe->opt.threads);
  return LS ? LS : ks_klu_solver_new(ctx, pe->ny, NULL, NULL);
}

/* Tolerances of λ: rtol x lam_relax x the force scale (weight, or the
 * largest load at y), times the length scale for angle rows (moments); of μ:
 * ks_mu_atol_factor x the length scale. */
static void op_alg_tolerances(void *data, const double *y, double rtol, double lam_relax, double *a) {
  ks_planar_engine *pe = data;
  const ks_model *m = pe->m;
  double fl = ks_lam_atol_factor(&pe->tune, rtol, lam_relax), fm = ks_mu_atol_factor(&pe->tune);
  double F = 0;
  for (int b = 0; b < m->nbody; b++) F += m->body_mass[b];
  F *= sqrt(m->gravity[0] * m->gravity[0] + m->gravity[1] * m->gravity[1] + m->gravity[2] * m->gravity[2]);
  for (int k = 0; k < pe->na; k++) {
    double l = fabs(y[pe->off_lam + k]) /
               (pe->p.rows[pe->act[k]].kind == KS_PROW_ANGLE ? m->length_scale : 1.0);
    if (l > F) F = l;
  }
  if (F <= 0) F = 1.0;
  for (int k = 0; k < pe->na; k++)
    a[k] = fl * F * (pe->p.rows[pe->act[k]].kind == KS_PROW_ANGLE ? m->length_scale : 1.0);
  for (int64_t i = pe->off_mu - pe->off_lam; i < pe->ny - pe->off_lam; i++) a[i] = fm * m->length_scale;
}

/* The floor: x, y by the length scale, θ by 1, their rates by a speed scale V
 * (the largest body speed now, at least sqrt(g L)) and V / L. */
static void op_floor(void *data, const double *yy, double k, double *f) {
  ks_planar_engine *pe = data;
  const ks_model *m = pe->m;
  const ks_pmodel *p = &pe->p;
  double L = m->length_scale;
  double g = sqrt(m->gravity[0] * m->gravity[0] + m->gravity[1] * m->gravity[1] + m->gravity[2] * m->gravity[2]);
  double V = sqrt(g * L);
  const double *v = yy + pe->off_v;
  for (int b = 0; b < m->nbody; b++) {
    int a = p->padr[b], nb = (b + 1 < m->nbody ? p->padr[b + 1] : p->np) - a;
    V = fmax(V, sqrt(v[a] * v[a] + v[a + 1] * v[a + 1]));
    if (nb == 3) V = fmax(V, L * fabs(v[a + 2]));
  }
  memset(f, 0, sizeof(double) * (size_t)pe->ny);
  for (int b = 0; b < m->nbody; b++) {
    int a = p->padr[b], nb = (b + 1 < m->nbody ? p->padr[b + 1] : p->np) - a;
    for (int i = 0; i < nb; i++) {
      f[a + i] = k * (i < 2 ? L : 1.0);
      f[pe->off_v + a + i] = k * (i < 2 ? V : V / L);
    }
  }
}

/* Project onto the enforced rows. */
static int op_project(void *data, double *y) { return project_state(data, y); }

/* The loop blocks' rank monitor after a step. */
static int op_rank_update(void *data, const double *y) {
  ks_planar_engine *pe = data;
  return ks_planar_rank_update(&pe->rank, &pe->p, pe->act, y, pe->row_on);
}

/* Largest |φ| and |J v| of the active rows after a step (on the fill's threads: a maximum is exact in any order). */
static void op_after_step(void *data, const double *y, ks_sim_stats *st) {
  ks_planar_engine *pe = data;
  double pos = st->max_position_violation, vel = st->max_velocity_violation;
#pragma omp parallel for num_threads(pe->fill.threads) if (pe->fill.threads > 1) schedule(static) \
    reduction(max: pos, vel)
  for (int a = 0; a < pe->na; a++) {
    const ks_prow *r = pe->p.rows + pe->act[a];
    double phi, g[6], jv = 0;
    if (!pe->row_on[a]) continue;
    ks_prow_eval(r, y, &phi, g, NULL);
    for (int z = 0; z < 6; z++)
      if (r->loc[z] >= 0) jv += g[z] * y[pe->off_v + r->loc[z]];
    double w = r->kind == KS_PROW_ANGLE ? pe->m->length_scale : 1.0;
    if (fabs(phi) * w > pos) pos = fabs(phi) * w;
    if (fabs(jv) * w > vel) vel = fabs(jv) * w;
  }
  st->max_position_violation = pos;
  st->max_velocity_violation = vel;
}

/* The body or joint of unknown i, as text. */
static void op_describe(const void *data, int64_t i, char *buf, size_t n) {
  const ks_planar_engine *pe = data;
  const ks_model *m = pe->m;
  if (i < pe->off_lam) {
    int64_t k = i < pe->off_v ? i : i - pe->off_v;
    int b = 0;
    while (b + 1 < m->nbody && pe->p.padr[b + 1] <= k) b++;
    snprintf(buf, n, "body '%s' (%s)", m->scene->bodies[b].name, i < pe->off_v ? "coordinates" : "speeds");
  } else {
    int64_t a = i < pe->off_mu ? i - pe->off_lam : i - pe->off_mu;
    const ks_prow *r = pe->p.rows + pe->act[a];
    static const char *kind[4] = {"in-plane position", "in-plane position", "angle", "distance"};
    snprintf(buf, n, "joint '%s' (%s constraint)", m->scene->joints[r->joint].name, kind[r->kind]);
  }
}

/* Rank checks and switches, output solves (the planar system's, and the 3-D
 * one's where it is built for the loads of a scene that is not flat). */
static void op_stats(const void *data, ks_sim_stats *st) {
  const ks_planar_engine *pe = data;
  st->rank_checks = pe->rank.checks;
  st->rank_switches = pe->rank.switches;
  st->accel_solves = pe->naccel;
  st->accel_solves += pe->kin->nkkt;
  st->planar = 1;
  st->formulation = KS_FORMULATION_MAXIMAL;
}

/* Free the engine (after its integrator). */
static void op_destroy(void *data) {
  ks_planar_engine *pe = data;
  if (!pe) return;
  ks_csc_free(&pe->A);
  ks_planar_fill_free(&pe->fill);
  ks_planar_kkt_free(&pe->kkt);
  free(pe->row_on);
  ks_planar_rank_free(&pe->rank);
  ks_pmodel_free(&pe->p);
  ks_maximal_output_free(&pe->out);
  free(pe->act);
  free(pe->f);
  free(pe->qmax);
  free(pe->vmax);
  free(pe);
}

static const ks_engine_ops planar_ops = {
    .name = "planar",
    .mode_note = " (planar mode)",
    .initial = op_initial,
    .consistent = op_consistent,
    .residual = op_residual,
    .newton = op_newton,
    .pattern = op_pattern,
    .linsol = op_linsol,
    .alg_tolerances = op_alg_tolerances,
    .floor = op_floor,
    .project = op_project,
    .rank_update = op_rank_update,
    .after_step = op_after_step,
    .describe = op_describe,
    .stats = op_stats,
    .frame = op_frame,
    .maximal_state = op_maximal_state,
    .destroy = op_destroy,
};
/* Create at the model's initial state. */
int ks_planar_engine_create(const ks_model *m, const ks_plane *pl, ks_maximal *kin, const ks_sim_options *o,
                            ks_engine *out, ks_error *err) {
  memset(out, 0, sizeof *out);
  ks_planar_engine *pe = calloc(1, sizeof *pe);
  if (!pe) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  pe->m = m;
  pe->kin = kin;
  if (o) pe->opt = *o; else ks_sim_options_default(&pe->opt);
  pe->tune = ks_tuning_from_env();
  int rc = ks_pmodel_init(&pe->p, m, pl);
  if (rc) goto fail_rc;
  int np = pe->p.np;
  pe->act = malloc(sizeof(int) * ((size_t)pe->p.nrow + 1));
  pe->f = malloc(sizeof(double) * ((size_t)np + 1));
  pe->qmax = malloc(sizeof(double) * ((size_t)m->nq + 1));
  pe->vmax = malloc(sizeof(double) * ((size_t)m->nv + 1));
  if (!pe->act || !pe->f || !pe->qmax || !pe->vmax) { rc = KS_ERR_MEMORY; goto fail_rc; }
  if ((rc = ks_maximal_output_init(&pe->out, kin))) goto fail_rc;
  {
    double *q = malloc(sizeof(double) * 2 * ((size_t)np + 1));
    if (!q) { rc = KS_ERR_MEMORY; goto fail_rc; }
    ks_pmodel_from_maximal(&pe->p, m->q0, m->v0, q, q + np);
    rc = rank_decide(pe, q);
    free(q);
    if (rc) goto fail_rc;
  }
  pe->loads_in_plane = pe->nrow_dropped == 0 && ks_planar_loads_in_plane(&pe->p);
  pe->off_v = np;
  pe->off_lam = 2 * (int64_t)np;
  pe->off_mu = pe->off_lam + pe->na;
  pe->ny = pe->off_mu + pe->na;
  pe->row_on = malloc(sizeof(int) * ((size_t)pe->na + 1));
  if (!pe->row_on) { rc = KS_ERR_MEMORY; goto fail_rc; }
  for (int a = 0; a < pe->na; a++) pe->row_on[a] = 1;
  if ((rc = build_pattern(pe))) goto fail_rc;
  { /* two cores: the residual and Newton fill on threads above the split solver's size (parallel.h) */
    int threads = pe->opt.threads > 1 && pe->ny >= KS_PARALLEL_MIN_UNKNOWNS ? pe->opt.threads : 1;
    if ((rc = ks_planar_fill_init(&pe->fill, &pe->p, pe->act, pe->na, &pe->A, threads))) goto fail_rc;
  }
  if ((rc = ks_planar_kkt_init(&pe->kkt, &pe->p, pe->act, pe->na))) goto fail_rc;
  if ((rc = ks_planar_rank_init(&pe->rank, &pe->p, pe->act, pe->na, pe->tune.rank_hold))) goto fail_rc;
  *out = (ks_engine){.ops = &planar_ops, .data = pe, .m = m, .ny = pe->ny, .off_alg = pe->off_lam,
                     .nlam = pe->na, .monitored = pe->rank.nblock > 0, .newton_test = 1};
  return 0;
fail_rc:
  op_destroy(pe);
  return ks_error_set(err, rc, "out of memory setting up the planar engine");
}

/* Unknowns of the DAE. */
int64_t ks_planar_engine_size(const ks_planar_engine *pe) { return pe->ny; }

/* In-plane rows and active rows. */
void ks_planar_engine_rows(const ks_planar_engine *pe, int *nrow, int *nactive) {
  *nrow = pe->p.nrow;
  *nactive = pe->na;
}

/* The Newton-matrix pattern. */
const ks_csc *ks_planar_engine_pattern(const ks_planar_engine *pe) { return &pe->A; }

/* Whether the 3-D joint loads follow from the in-plane multipliers alone. */
int ks_planar_engine_loads_in_plane(const ks_planar_engine *pe) { return pe->loads_in_plane; }
