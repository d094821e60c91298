/* Rank changes of the loop blocks while the mechanism moves. */
#include "engine/maximal/rank_monitor.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/joint_rows.h"
#include "kanesim/putd.h"
#include "linalg/dense_limits.h"


/* Workspaces for the model's loop blocks. */
int ks_rank_monitor_init(ks_rank_monitor *rm, const ks_model *m, const ks_tuning *tu) {
  memset(rm, 0, sizeof *rm);
  /* Thresholds measured on the rhombic linkage falling through its horizontal
   * configuration (issue #3 note): narrower bands fail in the Newton iteration
   * before the switch, wider ones let the loop drift while the row is off. */
  rm->tau_off = tu->tau_off; /* 5e-2 */
  rm->tau_on = tu->tau_on;   /* 6e-2 */
  rm->nblock = m->nblock;
  if (m->nblock == 0) return 0;
  rm->blk_adr = calloc((size_t)m->nblock + 1, sizeof(int));
  rm->blk_rows = malloc(sizeof(int) * ((size_t)m->nrow_active + 1));
  rm->blk_ncol = calloc((size_t)m->nblock, sizeof(int));
  rm->col_body = malloc(sizeof(int) * ((size_t)m->nbody + 1));
  rm->gram = calloc((size_t)m->nblock, sizeof(ks_rank_gram));
  rm->dep_on = malloc(sizeof(int) * ((size_t)m->nrow_active + 1));
  rm->dep_off = malloc(sizeof(int) * ((size_t)m->nrow_active + 1));
  rm->hold = calloc((size_t)m->nrow_active + 1, sizeof(int));
  rm->hold_steps = tu->rank_hold;
  if (!rm->blk_adr || !rm->blk_rows || !rm->blk_ncol || !rm->col_body || !rm->dep_on || !rm->dep_off ||
      !rm->gram || !rm->hold)
    return KS_ERR_MEMORY;
  int max_sparse = 0;
  for (int b = 0; b < m->nbody; b++) rm->col_body[b] = -1;
  int n = 0;
  size_t maxA = 1, maxw = 1, maxiw = 1;
  for (int k = 0; k < m->nblock; k++) {
    rm->blk_adr[k] = n;
    int ncol = 0;
    for (int i = m->block_rowadr[k]; i < m->block_rowadr[k + 1]; i++) {
      int r = m->block_rows[i];
      if (m->row_active[r] < 0) continue;
      rm->blk_rows[n++] = m->row_active[r];
      int j = m->row_joint[r];
      int bs[2] = {m->joint_parent[j], m->joint_child[j]};
      for (int t = 0; t < 2; t++)
        if (bs[t] >= 0 && rm->col_body[bs[t]] < 0) {
          rm->col_body[bs[t]] = 1;
          ncol += m->body_particle[bs[t]] ? 3 : 6;
        }
    }
    for (int i = m->block_rowadr[k]; i < m->block_rowadr[k + 1]; i++) {
      int j = m->row_joint[m->block_rows[i]];
      if (m->joint_parent[j] >= 0) rm->col_body[m->joint_parent[j]] = -1;
      if (m->joint_child[j] >= 0) rm->col_body[m->joint_child[j]] = -1;
    }
    rm->blk_ncol[k] = ncol;
    int nr = n - rm->blk_adr[k];
    if ((double)ncol * nr > KS_DENSE_STEP_LIMIT) { /* too large for the dense kernel at every step */
      int *rb = malloc(sizeof(int) * 2 * ((size_t)nr + 1));
      if (!rb) return KS_ERR_MEMORY;
      for (int i = 0; i < nr; i++) {
        int j = m->row_joint[m->active_row[rm->blk_rows[rm->blk_adr[k] + i]]];
        rb[2 * i] = m->joint_parent[j];
        rb[2 * i + 1] = m->joint_child[j];
      }
      int rc = ks_rank_gram_init(&rm->gram[k], nr, rb);
      free(rb);
      if (rc) return rc;
      if (!ks_rank_gram_affordable(&rm->gram[k])) { /* a chain of loops: not monitored */
        ks_rank_gram_free(&rm->gram[k]);
        n = rm->blk_adr[k];
        rm->blk_ncol[k] = 0;
        rm->unmonitored++;
        continue;
      }
      if (nr > max_sparse) max_sparse = nr;
      continue;
    }
    if ((size_t)ncol * nr > maxA) maxA = (size_t)ncol * nr;
    if (ks_putd_workspace(ncol, nr) > maxw) maxw = ks_putd_workspace(ncol, nr);
    if (ks_putd_iworkspace(ncol, nr) > maxiw) maxiw = ks_putd_iworkspace(ncol, nr);
  }
  rm->blk_adr[m->nblock] = n;
  rm->A = malloc(sizeof(double) * maxA);
  rm->work = malloc(sizeof(double) * maxw);
  rm->iwork = malloc(sizeof(int) * maxiw);
  rm->rowvec = malloc(sizeof(double) * 12 * ((size_t)max_sparse + 1));
  rm->gram_dep = malloc(sizeof(int) * ((size_t)max_sparse + 1));
  if (!rm->A || !rm->work || !rm->iwork || !rm->rowvec || !rm->gram_dep) return KS_ERR_MEMORY;
  return 0;
}

/* Mark in dep the block rows (active indices) that the ordered PUTD finds dependent at tol. */
static int dependent_rows(ks_rank_monitor *rm, int n, int nr, const int *rows, double tol, int *dep) {
  ks_putd f;
  ks_putd_options opt = {KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, tol};
  if (ks_putd_factor(&f, n, nr, rm->A, n, &opt, rm->work, rm->iwork) < 0) return -1;
  for (int i = 0; i < nr; i++) dep[rows[i]] = 0;
  for (int i = f.rank; i < nr; i++) dep[rows[f.perm[i]]] = 1;
  return 0;
}

/* Rows of a sparse block: the model and the block's active rows. */
typedef struct {
  const ks_model *m;
  const int *rows;
} block_rows;

/* Bodies of the block's row i by side of its coefficients: parent, child. */
static void row_bodies(const void *ctx, int i, int b[2]) {
  const block_rows *br = ctx;
  int j = br->m->row_joint[br->m->active_row[br->rows[i]]];
  b[0] = br->m->joint_parent[j];
  b[1] = br->m->joint_child[j];
}

/* The ordered decisions of a sparse block at both tolerances, from its Gram
 * matrix (rows with angular columns over the length scale, normalised). */
static void sparse_block_decide(ks_rank_monitor *rm, ks_maximal *e, ks_rank_gram *g, const int *rows) {
  const ks_model *m = e->m;
  int nr = g->n;
  double *rv = rm->rowvec;
  for (int i = 0; i < nr; i++) {
    int r = m->active_row[rows[i]], j = m->row_joint[r];
    double phi, *v = rv + 12 * i, s2 = 0;
    ks_row_eval(m, r, e->xpos, e->xmat, &phi, v, v + 6);
    for (int t = 0; t < 2; t++) {
      int b = t ? m->joint_child[j] : m->joint_parent[j];
      for (int c = 0; c < 6; c++) {
        if (b < 0 || (m->body_particle[b] && c >= 3))
          v[6 * t + c] = 0;
        else if (c >= 3)
          v[6 * t + c] /= m->length_scale;
        s2 += v[6 * t + c] * v[6 * t + c];
      }
    }
    double inv = s2 > 0 ? 1.0 / sqrt(s2) : 0.0;
    for (int c = 0; c < 12; c++) v[c] *= inv;
  }
  block_rows br = {m, rows};
  ks_rank_gram_fill(g, rv, 6, row_bodies, &br); /* G(i, j) over the bodies rows i and j share */
  ks_rank_gram_decide(g, rm->tau_on, rm->gram_dep);
  for (int i = 0; i < nr; i++) rm->dep_on[rows[i]] = rm->gram_dep[i];
  ks_rank_gram_decide(g, rm->tau_off, rm->gram_dep);
  for (int i = 0; i < nr; i++) rm->dep_off[rows[i]] = rm->gram_dep[i];
}

/* The ordered decisions of a dense block (n speed columns) at both tolerances;
 * nonzero if the kernel failed. */
static int dense_block_decide(ks_rank_monitor *rm, ks_maximal *e, const int *rows, int nr, int n) {
  const ks_model *m = e->m;
  memset(rm->A, 0, sizeof(double) * (size_t)n * nr);
  int ncol = 0;
  for (int i = 0; i < nr; i++) {
    int r = m->active_row[rows[i]], j = m->row_joint[r];
    double phi, J[12];
    ks_row_eval(m, r, e->xpos, e->xmat, &phi, J, J + 6);
    for (int t = 0; t < 2; t++) {
      int b = t ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      if (rm->col_body[b] < 0) {
        rm->col_body[b] = ncol;
        ncol += m->body_particle[b] ? 3 : 6;
      }
      int nb = m->body_particle[b] ? 3 : 6;
      for (int c = 0; c < nb; c++)
        rm->A[(size_t)i * n + rm->col_body[b] + c] += J[6 * t + c] / (c >= 3 ? m->length_scale : 1.0);
    }
  }
  for (int i = 0; i < nr; i++) {
    int j = m->row_joint[m->active_row[rows[i]]];
    if (m->joint_parent[j] >= 0) rm->col_body[m->joint_parent[j]] = -1;
    if (m->joint_child[j] >= 0) rm->col_body[m->joint_child[j]] = -1;
  }
  /* A is overwritten by nothing (the factorisation copies it), so both tolerances reuse it */
  return dependent_rows(rm, n, nr, rows, rm->tau_on, rm->dep_on) ||
         dependent_rows(rm, n, nr, rows, rm->tau_off, rm->dep_off);
}

/* Re-decide e->row_on at q. */
int ks_rank_monitor_update(ks_rank_monitor *rm, ks_maximal *e, const double *q) {
  if (rm->nblock == 0) return 0;
  ks_maximal_kinematics(e, q, NULL);
  int switched = 0;
  for (int k = 0; k < rm->nblock; k++) {
    int r0 = rm->blk_adr[k], nr = rm->blk_adr[k + 1] - r0, n = rm->blk_ncol[k];
    const int *rows = rm->blk_rows + r0;
    if (nr == 0) continue;
    if (rm->gram[k].n > 0)
      sparse_block_decide(rm, e, &rm->gram[k], rows);
    else if (dense_block_decide(rm, e, rows, nr, n))
      continue;
    for (int i = 0; i < nr; i++) {
      int a = rows[i];
      int want = e->row_on[a] ? !rm->dep_off[a] : !rm->dep_on[a];
      if (rm->hold[a] > 0) { /* switched within the last hold_steps checks */
        rm->hold[a]--;
        continue;
      }
      if (want != e->row_on[a]) {
        rm->hold[a] = rm->hold_steps;
        e->row_on[a] = want;
        switched++;
      }
    }
  }
  rm->checks++;
  rm->switches += switched;
  return switched;
}

/* Free. */
void ks_rank_monitor_free(ks_rank_monitor *rm) {
  free(rm->blk_adr); free(rm->blk_rows); free(rm->blk_ncol); free(rm->col_body);
  free(rm->A); free(rm->work); free(rm->iwork); free(rm->dep_on); free(rm->dep_off); free(rm->hold);
  if (rm->gram)
    for (int k = 0; k < rm->nblock; k++) ks_rank_gram_free(&rm->gram[k]);
  free(rm->gram); free(rm->rowvec); free(rm->gram_dep);
  memset(rm, 0, sizeof *rm);
}
