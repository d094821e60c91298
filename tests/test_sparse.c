/* Pattern builder (lib/src/sparse.c) against a dense reference: random
 * entries with duplicates, long columns (the quicksort), empty columns, an
 * empty builder, dense blocks; every ks_csc_find against the dense mask; and
 * a pattern moved into borrowed arrays. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "kanesim/status.h"
#include "linalg/sparse.h"
#include "testrand.h"
#include "testutil.h"

/* Build an nrow x ncol pattern of nadd random entries (columns < ncol_long get
 * 4x more), check CSC order, merging and lookups against the dense mask. */
static void check_random(const char *label, int64_t nrow, int64_t ncol, int64_t nadd, int64_t ncol_long,
                         uint64_t seed) {
  unsigned char *dense = calloc((size_t)(nrow * ncol) + 1, 1);
  ks_pattern_builder pb = {0};
  int rc = 0;
  for (int64_t k = 0; k < nadd && !rc; k++) {
    int64_t c = (int64_t)(tu_xorshift64s(&seed) % (uint64_t)ncol);
    int reps = c < ncol_long ? 4 : 1;
    for (int t = 0; t < reps && !rc; t++) {
      int64_t r = (int64_t)(tu_xorshift64s(&seed) % (uint64_t)nrow);
      dense[c * nrow + r] = 1;
      rc = ks_pattern_add(&pb, r, c);
    }
  }
  if (!rc && ncol > 2 && nrow > 3) { /* a dense block over duplicates */
    rc = ks_pattern_add_block(&pb, 1, 3, 0, 2);
    for (int64_t c = 0; c < 2; c++)
      for (int64_t r = 1; r < 4; r++) dense[c * nrow + r] = 1;
  }
  ks_csc A;
  CHECK(!rc && !ks_pattern_finish(&pb, nrow, ncol, &A), "%s: build", label);
  CHECK(pb.pairs == NULL && pb.n == 0, "%s: builder freed", label);
  int64_t nnz = 0;
  for (int64_t i = 0; i < nrow * ncol; i++) nnz += dense[i];
  CHECK(A.nnz == nnz && A.colptr[0] == 0 && A.colptr[ncol] == nnz, "%s: nnz %lld, expected %lld", label,
        (long long)A.nnz, (long long)nnz);
  int bad = 0;
  for (int64_t c = 0; c < ncol; c++) {
    for (int64_t k = A.colptr[c]; k < A.colptr[c + 1]; k++) {
      if (k > A.colptr[c] && A.rowind[k] <= A.rowind[k - 1]) bad++;
      if (!dense[c * nrow + A.rowind[k]]) bad++;
    }
    for (int64_t r = 0; r < nrow; r++) {
      int64_t p = ks_csc_find(&A, r, c);
      if (dense[c * nrow + r] ? (p < 0 || A.rowind[p] != r) : p >= 0) bad++;
    }
  }
  CHECK(bad == 0, "%s: %d entries out of order, extra or not found", label, bad);
  ks_csc_free(&A);
  free(dense);
}

/* Indices outside 0 .. 2^31 - 1 are refused; entries outside the finished size too. */
static void check_limits(void) {
  ks_pattern_builder pb = {0};
  CHECK(ks_pattern_add(&pb, -1, 0) == KS_ERR_ARGUMENT, "negative row");
  CHECK(ks_pattern_add(&pb, 0, (int64_t)1 << 31) == KS_ERR_ARGUMENT, "column 2^31");
  CHECK(ks_pattern_add(&pb, INT32_MAX, INT32_MAX) == 0, "largest index");
  ks_csc A;
  CHECK(ks_pattern_finish(&pb, 10, 10, &A) == KS_ERR_ARGUMENT && pb.pairs == NULL, "outside the size");
  ks_pattern_builder empty = {0};
  CHECK(ks_pattern_finish(&empty, 0, 3, &A) == 0 && A.nnz == 0 && A.colptr[3] == 0, "empty pattern");
  ks_csc_free(&A);
}

/* ks_csc_move_into: the pattern moves into the caller's arrays, lookups use
 * them, and ks_csc_free leaves them to their owner. */
static void check_move(void) {
  ks_pattern_builder pb = {0};
  ks_csc A;
  int rc = ks_pattern_add_block(&pb, 0, 3, 0, 2);
  CHECK(!rc && !ks_pattern_finish(&pb, 4, 2, &A) && A.nnz == 6, "move: build");
  int64_t cp[3], ri[6];
  ks_csc_move_into(&A, cp, ri);
  CHECK(A.borrowed && A.colptr == cp && A.rowind == ri && cp[2] == 6 && ri[5] == 2, "move: arrays");
  CHECK(ks_csc_find(&A, 2, 1) == 5 && ks_csc_find(&A, 3, 0) == -1, "move: lookups");
  ks_csc_free(&A); /* must not free cp, ri (stack arrays: a crash or ASan report otherwise) */
  CHECK(A.colptr == NULL && cp[1] == 3, "move: free");
}

int main(void) {
  check_random("small", 7, 5, 30, 0, 1);
  check_random("square", 200, 200, 3000, 0, 2);
  check_random("long columns", 500, 40, 4000, 10, 3);
  check_random("sparse, empty columns", 1000, 3000, 500, 0, 4);
  check_random("one column", 300, 1, 2000, 1, 5);
  check_limits();
  check_move();
  if (tu_failures) fprintf(stderr, "%d failure(s)\n", tu_failures);
  return tu_failures ? 1 : 0;
}
