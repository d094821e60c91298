/* Rank decisions of the planar loop blocks through their Gram matrices. */
#include "engine/planar/planar_rank.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Blocks of the listed rows. */
int ks_planar_rank_init(ks_planar_rank *pr, const ks_pmodel *p, const int *list, int n, int hold_steps) {
  const ks_model *m = p->m;
  memset(pr, 0, sizeof *pr);
  /* the thresholds of the 3-D monitor (rank_monitor.c, measured on the rhombic linkage) */
  pr->tau_off = 5e-2;
  pr->tau_on = 6e-2;
  pr->nblock = m->nblock;
  if (m->nblock == 0) return 0;
  pr->adr = calloc((size_t)m->nblock + 1, sizeof(int));
  pr->rows = malloc(sizeof(int) * ((size_t)n + 1));
  pr->gram = calloc((size_t)m->nblock, sizeof(ks_rank_gram));
  int *rb = malloc(sizeof(int) * 2 * ((size_t)n + 1));
  if (!pr->adr || !pr->rows || !pr->gram || !rb) {
    free(rb);
    return KS_ERR_MEMORY;
  }
  /* rows by block, tree rows first: one pass per (block, tree) would be
   * O(nblock n); count instead */
  int *cnt = calloc(2 * (size_t)m->nblock + 1, sizeof(int));
  if (!cnt) { free(rb); return KS_ERR_MEMORY; }
  for (int i = 0; i < n; i++) {
    int j = p->rows[list[i]].joint, k = m->joint_block[j];
    if (k >= 0) cnt[2 * k + !m->joint_in_tree[j] + 1]++;
  }
  for (int s = 1; s <= 2 * m->nblock; s++) cnt[s] += cnt[s - 1];
  /* block k's rows start at cnt[2k]; rows outside every block (tree branches
   * beside the loops) are in no block and are not listed */
  for (int k = 0; k <= m->nblock; k++) pr->adr[k] = cnt[2 * k];
  for (int i = 0; i < n; i++) {
    int j = p->rows[list[i]].joint, k = m->joint_block[j];
    if (k >= 0) pr->rows[cnt[2 * k + !m->joint_in_tree[j]]++] = i;
  }
  free(cnt);
  int maxr = 0;
  int rc = 0;
  for (int k = 0; k < m->nblock && !rc; k++) {
    int r0 = pr->adr[k], nr = pr->adr[k + 1] - r0;
    if (nr > maxr) maxr = nr;
    for (int i = 0; i < nr; i++) {
      int j = p->rows[list[pr->rows[r0 + i]]].joint;
      rb[2 * i] = m->joint_parent[j];
      rb[2 * i + 1] = m->joint_child[j];
    }
    if (nr > 0) rc = ks_rank_gram_init(&pr->gram[k], nr, rb);
  }
  free(rb);
  /* a switched row keeps its state for 30 checks: without it a row of gen
   * fourbars --n 10 near the all-horizontal configuration chattered off / on at
   * every step (the projection on switching on moves its remaining norm across
   * the band), 2e5 switches in 1.25 s; measured with KS_RANK_HOLD (tuning.h): 8 checks
   * leave 1496 switches (fourbars 40 does not finish in 30 s), 30 give 60, 126,
   * 468 switches on fourbars 10, 20, 40 (the 3-D path: 60, 120, -) */
  pr->hold = calloc((size_t)n + 1, sizeof(int));
  pr->hold_steps = hold_steps;
  if (!pr->hold) return KS_ERR_MEMORY;
  pr->rowvec = malloc(sizeof(double) * 6 * ((size_t)maxr + 1));
  pr->dep = malloc(sizeof(int) * 2 * ((size_t)maxr + 1));
  if (rc || !pr->rowvec || !pr->dep) return KS_ERR_MEMORY;
  return 0;
}

/* Rows of a block: the planar model, the listed rows and the block's positions in the list. */
typedef struct {
  const ks_pmodel *p;
  const int *list, *rows;
} block_rows;

/* Bodies of the block's row i by side of its coefficients (ks_prow_eval's): child, parent. */
static void row_bodies(const void *ctx, int i, int b[2]) {
  const block_rows *br = ctx;
  int j = br->p->rows[br->list[br->rows[i]]].joint;
  b[0] = br->p->m->joint_child[j];
  b[1] = br->p->m->joint_parent[j];
}

/* Ordered decision of block k at q. */
int ks_planar_rank_block(ks_planar_rank *pr, const ks_pmodel *p, const int *list, int k, const double *q,
                         double tol, int *dep) {
  const ks_model *m = p->m;
  ks_rank_gram *g = &pr->gram[k];
  int r0 = pr->adr[k], nr = g->n;
  if (nr == 0) return 0;
  double *rv = pr->rowvec;
  for (int i = 0; i < nr; i++) {
    const ks_prow *r = p->rows + list[pr->rows[r0 + i]];
    double phi, *v = rv + 6 * i, s2 = 0;
    ks_prow_eval(r, q, &phi, v, NULL);
    double w = r->kind == KS_PROW_ANGLE ? m->length_scale : 1.0; /* an angle row: length x angle */
    for (int z = 0; z < 6; z++) {
      v[z] = r->loc[z] < 0 ? 0 : v[z] * w / (z % 3 == 2 ? m->length_scale : 1.0);
      s2 += v[z] * v[z];
    }
    double inv = s2 > 0 ? 1.0 / sqrt(s2) : 0.0;
    for (int z = 0; z < 6; z++) v[z] *= inv;
  }
  block_rows br = {p, list, pr->rows + r0};
  ks_rank_gram_fill(g, rv, 3, row_bodies, &br); /* G(i, j) over the bodies rows i and j share */
  return ks_rank_gram_decide(g, tol, dep);
}

/* Monitor after a step. */
int ks_planar_rank_update(ks_planar_rank *pr, const ks_pmodel *p, const int *list, const double *q,
                          int *row_on) {
  int switched = 0;
  for (int k = 0; k < pr->nblock; k++) {
    int r0 = pr->adr[k], nr = pr->adr[k + 1] - r0;
    if (nr == 0 || !ks_rank_gram_affordable(&pr->gram[k])) continue; /* chains of loops: as rank_monitor.c */
    /* as rank_monitor.c: a row on stays on unless dependent at tau_off; a row
     * off comes back when independent at tau_on (both decisions over all rows) */
    int any_off = 0;
    for (int i = 0; i < nr && !any_off; i++) any_off = !row_on[pr->rows[r0 + i]];
    ks_planar_rank_block(pr, p, list, k, q, pr->tau_off, pr->dep);
    if (any_off) /* the decision at tau_on only matters for rows that are off */
      ks_planar_rank_block(pr, p, list, k, q, pr->tau_on, pr->dep + nr);
    for (int i = 0; i < nr; i++) {
      int a = pr->rows[r0 + i];
      int want = row_on[a] ? !pr->dep[i] : !pr->dep[nr + i];
      if (pr->hold[a] > 0) { /* switched within the last KS_RANK_HOLD checks */
        pr->hold[a]--;
        continue;
      }
      if (want != row_on[a]) {
        pr->hold[a] = pr->hold_steps;
        row_on[a] = want; switched++; }
    }
  }
  pr->checks++;
  pr->switches += switched;
  return switched;
}

/* Free. */
void ks_planar_rank_free(ks_planar_rank *pr) {
  if (pr->gram)
    for (int k = 0; k < pr->nblock; k++) ks_rank_gram_free(&pr->gram[k]);
  free(pr->adr); free(pr->rows); free(pr->gram); free(pr->rowvec); free(pr->dep); free(pr->hold);
  memset(pr, 0, sizeof *pr);
}
