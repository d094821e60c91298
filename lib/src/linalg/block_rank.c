/* Rank decisions of a large loop block by SuiteSparseQR. */
#include "linalg/block_rank.h"

#include <stdlib.h>
#include <string.h>

#include <SuiteSparseQR_C.h>

/* Rank and dependent columns of A by SPQR, in the given column order or a COLAMD one. */
long ks_block_rank_sparse(int64_t n, int64_t m, const int64_t *colptr, const int64_t *rowind,
                          const double *val, double tol, int fill_reducing, int *dependent) {
  cholmod_common cc;
  cholmod_l_start(&cc);
  int64_t nnz = colptr[m];
  cholmod_sparse *A = cholmod_l_allocate_sparse((size_t)n, (size_t)m, (size_t)(nnz ? nnz : 1), 1, 1, 0,
                                                CHOLMOD_REAL, &cc);
  if (!A) {
    cholmod_l_finish(&cc);
    return -1;
  }
  memcpy(A->p, colptr, sizeof(int64_t) * (size_t)(m + 1));
  memcpy(A->i, rowind, sizeof(int64_t) * (size_t)nnz);
  memcpy(A->x, val, sizeof(double) * (size_t)nnz);
  cholmod_sparse *R = NULL;
  SuiteSparse_long *E = NULL;
  long rank = SuiteSparseQR_C(fill_reducing ? SPQR_ORDERING_COLAMD : SPQR_ORDERING_FIXED, tol, 0, 0, A, NULL, NULL, NULL, NULL, &R, &E, NULL,
                              NULL, NULL, &cc);
  if (rank >= 0 && R) {
    /* R is squeezed (rank x m, staircase): in the order E, a column is pivotal when it
     * reaches the next row of R; a dead column only touches rows already taken */
    const SuiteSparse_long *Rp = R->p, *Ri = R->i;
    const double *Rx = R->x;
    long row = 0;
    for (int64_t k = 0; k < m; k++) {
      int64_t col = E ? E[k] : k;
      int pivotal = 0;
      for (SuiteSparse_long p = Rp[k]; p < Rp[k + 1]; p++)
        if (Ri[p] == row && Rx[p] != 0) pivotal = 1;
      dependent[col] = !pivotal;
      if (pivotal) row++;
    }
  }
  cholmod_l_free_sparse(&A, &cc);
  if (R) cholmod_l_free_sparse(&R, &cc);
  if (E) cholmod_l_free((size_t)m, sizeof(SuiteSparse_long), E, &cc);
  cholmod_l_finish(&cc);
  return rank;
}

/* The same in a given column order (SPQR's fixed order on the permuted matrix). */
long ks_block_rank_sparse_order(int64_t n, int64_t m, const int64_t *colptr, const int64_t *rowind,
                                const double *val, double tol, const int *order, int *dependent) {
  int64_t nnz = colptr[m];
  int64_t *cp = malloc(sizeof(int64_t) * (size_t)(m + 1)), *ri = calloc((size_t)(nnz + 1), sizeof(int64_t));
  double *vx = calloc((size_t)(nnz + 1), sizeof(double));
  int *dep = malloc(sizeof(int) * (size_t)(m + 1));
  long rank = -1;
  if (cp && ri && vx && dep && nnz >= 0) {
    int64_t z = 0;
    for (int64_t k = 0; k < m; k++) {
      cp[k] = z;
      for (int64_t p = colptr[order[k]]; p < colptr[order[k] + 1]; p++, z++) {
        ri[z] = rowind[p];
        vx[z] = val[p];
      }
    }
    cp[m] = z;
    rank = ks_block_rank_sparse(n, m, cp, ri, vx, tol, 0, dep);
    for (int64_t k = 0; k < m && rank >= 0; k++) dependent[order[k]] = dep[k];
  }
  free(cp); free(ri); free(vx); free(dep);
  return rank;
}
