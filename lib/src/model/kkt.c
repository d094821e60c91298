/* The saddle-point system of the maximal coordinates, solved with KLU. */
#include "model/kkt.h"

#include <stdlib.h>
#include <string.h>

/* Speed index of entry e (0..11) of a row's Jacobian, -1 if none. */
static int64_t speed_index(const ks_model *m, int r, int e) {
  int j = m->row_joint[r];
  int b = e < 6 ? m->joint_parent[j] : m->joint_child[j];
  int k = e % 6;
  if (b < 0) return -1;
  if (m->body_particle[b] && k >= 3) return -1;
  return m->body_vadr[b] + k;
}

/* Build the pattern and analyse it. */
int ks_kkt_init(ks_kkt *k, const ks_model *m) {
  memset(k, 0, sizeof *k);
  k->n = m->nv + m->nrow_active;
  ks_pattern_builder pb = {0};
  int rc = 0;
  for (int b = 0; b < m->nbody && !rc; b++) {
    int64_t o = m->body_vadr[b];
    for (int i = 0; i < 3 && !rc; i++) rc = ks_pattern_add(&pb, o + i, o + i);
    if (!m->body_particle[b] && !rc) rc = ks_pattern_add_block(&pb, o + 3, 3, o + 3, 3);
  }
  for (int a = 0; a < m->nrow_active && !rc; a++) {
    int r = m->active_row[a];
    rc = ks_pattern_add(&pb, m->nv + a, m->nv + a);
    for (int e = 0; e < 12 && !rc; e++) {
      int64_t s = speed_index(m, r, e);
      if (s < 0) continue;
      rc = ks_pattern_add(&pb, m->nv + a, s);
      if (!rc) rc = ks_pattern_add(&pb, s, m->nv + a);
    }
  }
  if (!rc) rc = ks_pattern_finish(&pb, k->n, k->n, &k->A);
  else free(pb.pairs);
  if (rc) return rc;
  if (k->A.nnz > INT32_MAX) return KS_ERR_MEMORY; /* positions are 32-bit */
  k->val = calloc((size_t)(k->A.nnz ? k->A.nnz : 1), sizeof(double));
  k->pos_j = malloc(sizeof(int32_t) * (size_t)(12 * m->nrow_active + 1));
  k->pos_jt = malloc(sizeof(int32_t) * (size_t)(12 * m->nrow_active + 1));
  k->pos_w = malloc(sizeof(int32_t) * (size_t)(12 * m->nbody + 1));
  k->pos_d = malloc(sizeof(int32_t) * (size_t)(m->nrow_active + 1));
  if (!k->val || !k->pos_j || !k->pos_jt || !k->pos_w || !k->pos_d) return KS_ERR_MEMORY;
  for (int a = 0; a < m->nrow_active; a++) k->pos_d[a] = (int32_t)ks_csc_find(&k->A, m->nv + a, m->nv + a);
  for (int a = 0; a < m->nrow_active; a++) {
    int r = m->active_row[a];
    for (int e = 0; e < 12; e++) {
      int64_t s = speed_index(m, r, e);
      k->pos_j[12 * a + e] = s < 0 ? -1 : (int32_t)ks_csc_find(&k->A, m->nv + a, s);
      k->pos_jt[12 * a + e] = s < 0 ? -1 : (int32_t)ks_csc_find(&k->A, s, m->nv + a);
    }
  }
  for (int b = 0; b < m->nbody; b++) {
    int64_t o = m->body_vadr[b];
    for (int i = 0; i < 3; i++) k->pos_w[12 * b + i] = (int32_t)ks_csc_find(&k->A, o + i, o + i);
    for (int i = 0; i < 9; i++)
      k->pos_w[12 * b + 3 + i] =
          m->body_particle[b] ? -1 : (int32_t)ks_csc_find(&k->A, o + 3 + i / 3, o + 3 + i % 3);
  }
  klu_l_defaults(&k->common);
  k->common.ordering = 1; /* COLAMD: a saddle point with a zero block (see klu_solver.c) */
  k->sym = klu_l_analyze(k->n, k->A.colptr, k->A.rowind, &k->common);
  if (!k->sym) return KS_ERR_SINGULAR;
  return 0;
}

/* Fill and factor. */
int ks_kkt_factor(ks_kkt *k, const ks_model *m, const double *rowJ, ks_kkt_weight w) {
  return ks_kkt_factor_rows(k, m, rowJ, w, NULL);
}

/* Fill and factor with some rows switched off. */
int ks_kkt_factor_rows(ks_kkt *k, const ks_model *m, const double *rowJ, ks_kkt_weight w,
                       const int *row_on) {
  if (!k->sym) { /* first factorisation: pattern and analysis now (ks_maximal_init defers them) */
    int rc = ks_kkt_init(k, m);
    if (rc) {
      ks_kkt_free(k);
      return rc;
    }
  }
  memset(k->val, 0, sizeof(double) * (size_t)k->A.nnz);
  double L2 = m->length_scale * m->length_scale;
  for (int b = 0; b < m->nbody; b++) {
    for (int i = 0; i < 3; i++) k->val[k->pos_w[12 * b + i]] = w == KS_KKT_MASS ? m->body_mass[b] : 1.0;
    if (m->body_particle[b]) continue;
    for (int i = 0; i < 9; i++)
      k->val[k->pos_w[12 * b + 3 + i]] =
          w == KS_KKT_MASS ? m->body_inertia[9 * b + i] : (i % 4 == 0 ? L2 : 0.0);
  }
  for (int a = 0; a < m->nrow_active; a++)
    for (int e = 0; e < 12; e++) {
      if (k->pos_j[12 * a + e] < 0) continue;
      k->val[k->pos_j[12 * a + e]] += rowJ[12 * a + e];
      k->val[k->pos_jt[12 * a + e]] += rowJ[12 * a + e];
    }
  if (row_on)
    for (int a = 0; a < m->nrow_active; a++)
      if (!row_on[a]) k->val[k->pos_d[a]] = 1.0;
  if (k->num) { /* same pattern: refactor, unless the pivots broke down */
    if (klu_l_refactor(k->A.colptr, k->A.rowind, k->val, k->sym, k->num, &k->common) &&
        klu_l_rcond(k->sym, k->num, &k->common) && k->common.rcond > 1e-13)
      return 0;
    klu_l_free_numeric(&k->num, &k->common);
  }
  k->num = klu_l_factor(k->A.colptr, k->A.rowind, k->val, k->sym, &k->common);
  if (!k->num || k->common.status == KLU_SINGULAR) return KS_ERR_SINGULAR;
  return 0;
}

/* Solve in place. */
int ks_kkt_solve(ks_kkt *k, double *rhs) {
  if (!klu_l_solve(k->sym, k->num, k->n, 1, rhs, &k->common)) return KS_ERR_SINGULAR;
  return 0;
}

/* Free everything. */
void ks_kkt_free(ks_kkt *k) {
  if (k->num) klu_l_free_numeric(&k->num, &k->common);
  if (k->sym) klu_l_free_symbolic(&k->sym, &k->common);
  ks_csc_free(&k->A);
  free(k->val);
  free(k->pos_j);
  free(k->pos_jt);
  free(k->pos_w);
  free(k->pos_d);
  memset(k, 0, sizeof *k);
}
