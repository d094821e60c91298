/* The planar acceleration-level system on 32-bit KLU. */
#include "engine/planar/planar_kkt.h"

#include <stdlib.h>
#include <string.h>

#include "kanesim/status.h"
#include "linalg/sparse.h"

/* Position of (row, col) in k->val; -1 if not in the pattern. */
static int32_t find(const ks_planar_kkt *k, int32_t row, int32_t col) {
  int32_t lo = k->colptr[col], hi = k->colptr[col + 1] - 1;
  while (lo <= hi) {
    int32_t mid = lo + (hi - lo) / 2;
    if (k->rowind[mid] == row) return mid;
    if (k->rowind[mid] < row) lo = mid + 1; else hi = mid - 1;
  }
  return -1;
}

/* Pattern of [W Jᵀ; J 0] and its analysis. */
int ks_planar_kkt_init(ks_planar_kkt *k, const ks_pmodel *p, const int *act, int na) {
  memset(k, 0, sizeof *k);
  int np = p->np;
  int64_t n = (int64_t)np + na;
  ks_pattern_builder pb = {0, 0, NULL};
  int rc = 0;
  for (int i = 0; i < np && !rc; i++) rc = ks_pattern_add(&pb, i, i);
  for (int a = 0; a < na && !rc; a++) {
    const ks_prow *r = p->rows + act[a];
    if (p->m->joint_block[r->joint] >= 0) rc |= ks_pattern_add(&pb, np + a, np + a);
    for (int z = 0; z < 6; z++)
      if (ks_prow_grad_mask(r, z)) rc |= ks_pattern_add(&pb, np + a, r->loc[z]) | ks_pattern_add(&pb, r->loc[z], np + a);
  }
  ks_csc K;
  memset(&K, 0, sizeof K);
  if (rc || ks_pattern_finish(&pb, n, n, &K)) {
    free(pb.pairs);
    return rc == KS_ERR_ARGUMENT ? rc : KS_ERR_MEMORY;
  }
  if (K.nnz >= INT32_MAX) {
    ks_csc_free(&K);
    return KS_ERR_ARGUMENT;
  }
  k->n = (int32_t)n;
  k->nnz = (int32_t)K.nnz;
  k->colptr = malloc(sizeof(int32_t) * ((size_t)n + 1));
  k->rowind = malloc(sizeof(int32_t) * ((size_t)K.nnz + 1));
  k->val = malloc(sizeof(double) * ((size_t)K.nnz + 1));
  k->rhs = malloc(sizeof(double) * ((size_t)n + 1));
  if (k->colptr && k->rowind) {
    for (int64_t i = 0; i <= n; i++) k->colptr[i] = (int32_t)K.colptr[i];
    for (int64_t i = 0; i < K.nnz; i++) k->rowind[i] = (int32_t)K.rowind[i];
  }
  ks_csc_free(&K);
  if (!k->colptr || !k->rowind || !k->val || !k->rhs) return KS_ERR_MEMORY;
  klu_defaults(&k->common);
  k->sym = klu_analyze(k->n, k->colptr, k->rowind, &k->common);
  return k->sym ? 0 : KS_ERR_MEMORY;
}

/* Fill at q, factor, solve k->rhs in place, free the factor. */
int ks_planar_kkt_solve(ks_planar_kkt *k, const ks_pmodel *p, const int *act, int na, const double *q,
                        const int *on) {
  int np = p->np;
  memset(k->val, 0, sizeof(double) * (size_t)k->nnz);
  for (int i = 0; i < np; i++) k->val[find(k, i, i)] = p->mdiag[i];
  for (int a = 0; a < na; a++) {
    const ks_prow *r = p->rows + act[a];
    if (on && !on[a]) {
      k->val[find(k, np + a, np + a)] = 1.0;
      continue;
    }
    double phi, g[6];
    ks_prow_eval(r, q, &phi, g, NULL);
    for (int z = 0; z < 6; z++) {
      if (!ks_prow_grad_mask(r, z)) continue;
      k->val[find(k, np + a, r->loc[z])] += g[z];
      k->val[find(k, r->loc[z], np + a)] += g[z];
    }
  }
  klu_numeric *num = klu_factor(k->colptr, k->rowind, k->val, k->sym, &k->common);
  int ok = num && klu_solve(k->sym, num, k->n, 1, k->rhs, &k->common);
  if (num) klu_free_numeric(&num, &k->common);
  return ok ? 0 : KS_ERR_SINGULAR;
}

/* Free everything. */
void ks_planar_kkt_free(ks_planar_kkt *k) {
  if (k->sym) klu_free_symbolic(&k->sym, &k->common);
  free(k->colptr);
  free(k->rowind);
  free(k->val);
  free(k->rhs);
  memset(k, 0, sizeof *k);
}
