/* Output quantities from a maximal-coordinate state (maximal_output.h). */
#include "model/maximal_output.h"

#include <stdlib.h>
#include <string.h>

#include "base/spatial.h"
#include "kanesim/putd.h"
#include "linalg/block_columns.h"
#include "linalg/dense_limits.h"
#include "model/joint_load.h"
#include "model/joint_rows.h"
#include "model/kinematics.h"

/* Workspaces over kin; qprev from the scene's q0. */
int ks_maximal_output_init(ks_maximal_output *o, ks_maximal *kin) {
  const ks_model *m = kin->m;
  memset(o, 0, sizeof *o);
  o->kin = kin;
  o->qprev = malloc(sizeof(double) * 7 * ((size_t)m->njoint + 1));
  o->vdot = malloc(sizeof(double) * ((size_t)m->nv + 1));
  o->lambda = malloc(sizeof(double) * ((size_t)m->nrow_active + 1));
  o->lam_full = malloc(sizeof(double) * ((size_t)m->nrow + 1));
  if (!o->qprev || !o->vdot || !o->lambda || !o->lam_full) {
    ks_maximal_output_free(o);
    return KS_ERR_MEMORY;
  }
  for (int j = 0; j < m->njoint; j++) memcpy(o->qprev + 7 * j, m->scene->joints[j].q0, 7 * sizeof(double));
  return 0;
}

/* Free the workspaces. */
void ks_maximal_output_free(ks_maximal_output *o) {
  free(o->qprev);
  free(o->vdot);
  free(o->lambda);
  free(o->lam_full);
  memset(o, 0, sizeof *o);
}

/* Minimum-norm multipliers of the loop blocks that have dependent rows:
 * among all λ over the block's rows giving the same generalised constraint
 * forces, the one of least norm (moments divided by the length scale). */
static int minnorm_blocks(ks_maximal_output *o) {
  ks_maximal *e = o->kin;
  const ks_model *m = e->m;
  int rc = 0;
  for (int k = 0; k < m->nblock && !rc; k++) {
    int r0 = m->block_rowadr[k], nr = m->block_rowadr[k + 1] - r0;
    if (m->block_rank[k] == nr) continue;
    /* a block too large for the dense kernel keeps the loads of its dependent
     * rows at zero (determinate components are unaffected; dense_limits.h) */
    if ((double)nr * 6.0 * nr > KS_DENSE_MINNORM_LIMIT) continue;
    int *col = malloc(sizeof(int) * ((size_t)m->nbody + 1));
    if (!col) return KS_ERR_MEMORY;
    for (int b = 0; b < m->nbody; b++) col[b] = -1;
    int n = ks_block_columns(m, m->block_rows + r0, nr, col);
    double *A = calloc((size_t)n * nr + 1, sizeof(double));
    double *rhs = calloc((size_t)n + 1, sizeof(double));
    double *lam = calloc((size_t)nr + 1, sizeof(double));
    size_t nw = ks_putd_workspace(n, nr), nmw = ks_putd_minnorm_workspace(n, nr);
    double *work = malloc(sizeof(double) * (nw + 1));
    double *mwork = malloc(sizeof(double) * (nmw + 1));
    int *iwork = malloc(sizeof(int) * (ks_putd_iworkspace(n, nr) + 1));
    if (!A || !rhs || !lam || !work || !mwork || !iwork) {
      rc = KS_ERR_MEMORY;
    } else {
      for (int i = 0; i < nr; i++) {
        int r = m->block_rows[r0 + i], j = m->row_joint[r];
        double phi, J[12];
        ks_row_eval(m, r, e->xpos, e->xmat, &phi, J, J + 6);
        double w = m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
        for (int t = 0; t < 2; t++) {
          int b = t ? m->joint_child[j] : m->joint_parent[j];
          if (b < 0) continue;
          int nb = m->body_particle[b] ? 3 : 6;
          for (int c = 0; c < nb; c++) {
            A[(size_t)i * n + col[b] + c] += J[6 * t + c] * w;
            rhs[col[b] + c] += J[6 * t + c] * o->lam_full[r];
          }
        }
      }
      ks_putd f;
      ks_putd_options opt = {KS_PUTD_STABLE, KS_PUTD_PIVOT_NORM, 1e-10};
      if (ks_putd_factor(&f, n, nr, A, n, &opt, work, iwork) == 0) {
        ks_putd_minnorm_multipliers(&f, lam, rhs, mwork);
        for (int i = 0; i < nr; i++) {
          int r = m->block_rows[r0 + i];
          double w = m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
          o->lam_full[r] = lam[i] * w;
        }
      }
    }
    free(A); free(rhs); free(lam); free(work); free(mwork); free(iwork); free(col);
  }
  return rc;
}

/* Load that joint j's rows exert on the child (F world; M world about the child frame origin). */
static void joint_load(const ks_maximal_output *o, int j, double F[3], double M[3]) {
  const ks_maximal *e = o->kin;
  const ks_model *m = e->m;
  int a = m->joint_parent[j], b = m->joint_child[j];
  int side = b >= 0 ? 1 : 0, body = side ? b : a;
  double f[3] = {0, 0, 0}, mb[3] = {0, 0, 0};
  for (int k = 0; k < m->joint_nrow[j]; k++) {
    int r = m->joint_rowadr[j] + k;
    double phi, J[12];
    ks_row_eval(m, r, e->xpos, e->xmat, &phi, J, J + 6);
    const double *Js = J + 6 * side;
    for (int i = 0; i < 3; i++) {
      f[i] += Js[i] * o->lam_full[r];
      mb[i] += Js[3 + i] * o->lam_full[r];
    }
  }
  double mw[3];
  if (body < 0 || m->body_particle[body]) {
    mw[0] = mw[1] = mw[2] = 0;
  } else {
    ks_mat3_mulvec(mw, e->xmat + 9 * body, mb);
  }
  ks_joint_load_at_child(m, j, e->xpos, e->xmat, f, mw, F, M);
}

/* Each joint's force and moment (6 a joint) from o->lambda, with the
 * minimum-norm split over the dependent rows of small loop blocks. */
static int fill_loads(ks_maximal_output *o, double *out) {
  const ks_model *m = o->kin->m;
  for (int r = 0; r < m->nrow; r++) o->lam_full[r] = m->row_active[r] >= 0 ? o->lambda[m->row_active[r]] : 0.0;
  int rc = minnorm_blocks(o);
  if (rc) return rc;
  int c = 0;
  for (int j = 0; j < m->njoint; j++) {
    double F[3], M[3];
    joint_load(o, j, F, M);
    for (int k = 0; k < 3; k++) out[c++] = F[k];
    for (int k = 0; k < 3; k++) out[c++] = M[k];
  }
  return 0;
}

/* Joint and body quantities of f from (q, v, vdot). */
void ks_maximal_output_motion(ks_maximal_output *o, double t, const double *q, const double *v,
                              const double *vdot, ks_output_frame *f) {
  const ks_model *m = o->kin->m;
  f->t = t;
  for (int j = 0; j < m->njoint; j++) {
    int nq = m->joint_nq[j];
    if (nq == 0) continue;
    ks_joint_state(m, j, q, v, o->qprev + 7 * j, f->joint_q + 7 * j, NULL);
    ks_joint_rates_accels(m, j, q, v, vdot, f->joint_u + 6 * j, f->joint_a + 6 * j);
    memcpy(o->qprev + 7 * j, f->joint_q + 7 * j, sizeof(double) * (size_t)nq);
  }
  for (int b = 0; b < m->nbody; b++) memcpy(f->body_x + 3 * b, q + m->body_qadr[b], 3 * sizeof(double));
}

/* The singular-system error at time t. */
int ks_maximal_output_singular(const ks_model *m, double t, ks_error *err) {
  return ks_error_set(err, KS_ERR_SINGULAR,
                      "%s: singular acceleration system at t = %.9g (a configuration where the "
                      "constraints lose rank)", m->scene->source, t);
}

/* The whole frame from the acceleration-level system. */
int ks_maximal_output_frame(ks_maximal_output *o, double t, const double *q, const double *v,
                            ks_output_frame *f, ks_error *err) {
  if (ks_maximal_accelerations(o->kin, t, q, v, o->vdot, o->lambda))
    return ks_maximal_output_singular(o->kin->m, t, err);
  ks_maximal_output_motion(o, t, q, v, o->vdot, f);
  if (f->load) {
    int rc = fill_loads(o, f->load);
    if (rc) return ks_error_set(err, rc, "out of memory computing joint loads");
  }
  return 0;
}

/* The joint loads alone. */
int ks_maximal_output_loads(ks_maximal_output *o, double t, const double *q, const double *v, double *load,
                            ks_error *err) {
  if (ks_maximal_accelerations(o->kin, t, q, v, o->vdot, o->lambda)) return 1;
  int rc = fill_loads(o, load);
  return rc ? ks_error_set(err, rc, "out of memory computing joint loads") : 0;
}
