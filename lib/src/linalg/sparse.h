/* Sparsity patterns built once: collect (row, col) pairs, compress to CSC
 * (64-bit indices, as SUNDIALS and KLU's klu_l_* use), then look entries up
 * so the step loop only writes values at known positions. */
#ifndef KANESIM_SPARSE_H
#define KANESIM_SPARSE_H

#include <stdint.h>

typedef struct {
  int64_t nrow, ncol, nnz;
  int64_t *colptr; /* (ncol + 1) */
  int64_t *rowind; /* (nnz) sorted within each column */
  int64_t *rowptr; /* (nrow + 1) CSR view of the same pattern (built on request) */
  int64_t *colind; /* (nnz) */
  int borrowed;    /* 1: colptr, rowind are another object's (ks_csc_move_into); ks_csc_free leaves them */
} ks_csc;

/* Growing list of (row, col) pairs, one 8-byte key each (col << 32 | row;
 * rows and columns below 2^31), sorted in place by ks_pattern_finish. */
typedef struct {
  int64_t n, cap;
  int64_t *pairs; /* (cap) keys col << 32 | row */
} ks_pattern_builder;

/* Add the entry (row, col); returns 0, KS_ERR_MEMORY, or KS_ERR_ARGUMENT for
 * an index outside 0 .. 2^31 - 1. */
int ks_pattern_add(ks_pattern_builder *pb, int64_t row, int64_t col);
/* Add the dense block rows [r0, r0+nr) x cols [c0, c0+nc). */
int ks_pattern_add_block(ks_pattern_builder *pb, int64_t r0, int64_t nr, int64_t c0, int64_t nc);
/* Compress into a CSC pattern (duplicates merged) and free the builder: the
 * keys are bucketed by column and deduplicated in their own array, which
 * becomes rowind (no second copy of the pairs, no sort buffer). */
int ks_pattern_finish(ks_pattern_builder *pb, int64_t nrow, int64_t ncol, ks_csc *out);
/* Build the CSR view (rowptr, colind). */
int ks_csc_build_rows(ks_csc *a);
/* Position of (row, col) in the value array, -1 if not in the pattern. */
int64_t ks_csc_find(const ks_csc *a, int64_t row, int64_t col);
/* Make a use the caller's colptr (ncol + 1) and rowind (nnz) arrays, e.g. a
 * SUNDIALS sparse matrix's that already hold (or are given here) the same
 * pattern, and free its own: the pattern is then held once. The caller's
 * arrays must keep the pattern and outlive a. */
void ks_csc_move_into(ks_csc *a, int64_t *colptr, int64_t *rowind);
/* Free the arrays. */
void ks_csc_free(ks_csc *a);

#endif
