/* Rank decisions of a large loop block by sparse multifrontal Householder QR
 * (SuiteSparseQR) instead of the dense PUTD kernel: a ladder of thousands of
 * loops is one block, where the dense kernel costs O(n² m). Same semantics as
 * the ordered PUTD (KS_PUTD_PIVOT_ORDERED) with fill_reducing = 0: the columns
 * of A = Bᵀ are taken in the given order (SPQR_ORDERING_FIXED) and a column
 * whose remaining norm falls to tol or below is dependent. With fill_reducing
 * = 1 SPQR orders the columns by COLAMD first: far less fill (a ladder of 500
 * loops: 0.36 s against 7.9 s), but which of a dependent set is called
 * dependent then follows that order. Q is never formed. */
#ifndef KANESIM_BLOCK_RANK_H
#define KANESIM_BLOCK_RANK_H

#include <stdint.h>

/* A is n x m in CSC (colptr m+1, rowind/val nnz). dependent (m) gets 1 for the
 * dependent columns, 0 otherwise. tol is absolute (SPQR's column-norm
 * threshold). Returns the rank, or -1 on failure (out of memory). */
long ks_block_rank_sparse(int64_t n, int64_t m, const int64_t *colptr, const int64_t *rowind,
                          const double *val, double tol, int fill_reducing, int *dependent);

/* The same in the fixed column order `order` (order[k]: the k-th column taken;
 * a permutation of 0..m-1), dependent[] indexed by the original columns. */
long ks_block_rank_sparse_order(int64_t n, int64_t m, const int64_t *colptr, const int64_t *rowind,
                                const double *val, double tol, const int *order, int *dependent);

#endif
