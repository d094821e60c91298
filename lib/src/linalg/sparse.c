/* Sparsity patterns built once and looked up afterwards. */
#include "linalg/sparse.h"

#include <stdlib.h>
#include <string.h>

#include "kanesim/status.h"

/* Add the entry (row, col) as the key col << 32 | row. */
int ks_pattern_add(ks_pattern_builder *pb, int64_t row, int64_t col) {
  if ((uint64_t)row > INT32_MAX || (uint64_t)col > INT32_MAX) return KS_ERR_ARGUMENT;
  if (pb->n == pb->cap) {
    int64_t cap = pb->cap ? 2 * pb->cap : 1024;
    int64_t *p = realloc(pb->pairs, (size_t)cap * sizeof(int64_t));
    if (!p) return KS_ERR_MEMORY;
    pb->pairs = p;
    pb->cap = cap;
  }
  pb->pairs[pb->n++] = (int64_t)((uint64_t)col << 32 | (uint64_t)row);
  return 0;
}

/* Add a dense block. */
int ks_pattern_add_block(ks_pattern_builder *pb, int64_t r0, int64_t nr, int64_t c0, int64_t nc) {
  for (int64_t c = 0; c < nc; c++)
    for (int64_t r = 0; r < nr; r++) {
      int rc = ks_pattern_add(pb, r0 + r, c0 + c);
      if (rc) return rc;
    }
  return 0;
}

/* Sort keys a[0..n-1] ascending in place (quicksort, median of three,
 * insertion sort below 24 keys; a column's keys are few and mostly sorted). */
static void sort_keys(int64_t *a, int64_t n) {
  while (n > 24) {
    int64_t x = a[0], y = a[n / 2], z = a[n - 1];
    int64_t piv = x < y ? (y < z ? y : (x < z ? z : x)) : (x < z ? x : (y < z ? z : y));
    int64_t i = 0, j = n - 1;
    for (;;) {
      while (a[i] < piv) i++;
      while (a[j] > piv) j--;
      if (i >= j) break;
      int64_t t = a[i]; a[i] = a[j]; a[j] = t;
      i++;
      j--;
    }
    /* a[0..j] <= piv <= a[j+1..n-1]: recurse on the smaller part, loop on the larger */
    if (j + 1 < n - j - 1) {
      sort_keys(a, j + 1);
      a += j + 1;
      n -= j + 1;
    } else {
      sort_keys(a + j + 1, n - j - 1);
      n = j + 1;
    }
  }
  for (int64_t i = 1; i < n; i++) {
    int64_t v = a[i], k = i;
    for (; k > 0 && a[k - 1] > v; k--) a[k] = a[k - 1];
    a[k] = v;
  }
}

/* Compress into CSC (duplicates merged) and free the builder. The keys are
 * moved into their column's bucket in place (cycle leader), each bucket is
 * sorted and deduplicated, and the key array shrinks into rowind. */
int ks_pattern_finish(ks_pattern_builder *pb, int64_t nrow, int64_t ncol, ks_csc *out) {
  memset(out, 0, sizeof *out);
  int64_t n = pb->n, *key = pb->pairs;
  int64_t *colptr = calloc((size_t)ncol + 1, sizeof(int64_t));
  int64_t *next = malloc(((size_t)ncol + 1) * sizeof(int64_t));
  int rc = colptr && next ? 0 : KS_ERR_MEMORY;
  for (int64_t k = 0; k < n && !rc; k++) {
    int64_t c = key[k] >> 32, r = key[k] & INT32_MAX;
    if (c >= ncol || r >= nrow) rc = KS_ERR_ARGUMENT;
    else colptr[c + 1]++;
  }
  if (rc) {
    free(colptr);
    free(next);
    free(key);
    pb->pairs = NULL;
    pb->n = pb->cap = 0;
    return rc;
  }
  for (int64_t c = 0; c < ncol; c++) colptr[c + 1] += colptr[c];
  memcpy(next, colptr, (size_t)ncol * sizeof(int64_t));
  for (int64_t c = 0; c < ncol; c++) /* buckets before c are complete */
    while (next[c] < colptr[c + 1]) {
      int64_t i = next[c], x = key[i], d = x >> 32;
      while (d != c) { /* x belongs to the unfilled part of bucket d: swap it there */
        int64_t y = key[next[d]];
        key[next[d]++] = x;
        x = y;
        d = x >> 32;
      }
      key[i] = x;
      next[c] = i + 1;
    }
  free(next);
  int64_t p = 0, lo = 0;
  for (int64_t c = 0; c < ncol; c++) {
    int64_t hi = colptr[c + 1], start = p;
    sort_keys(key + lo, hi - lo);
    colptr[c] = start;
    for (int64_t k = lo; k < hi; k++) {
      int64_t r = key[k] & INT32_MAX;
      if (p > start && key[p - 1] == r) continue;
      key[p++] = r;
    }
    lo = hi;
  }
  colptr[ncol] = p;
  int64_t *rowind = key ? key : malloc(sizeof(int64_t)); /* no pairs at all: one slot */
  if (key && p < pb->cap) {
    int64_t *shrunk = realloc(key, (size_t)(p ? p : 1) * sizeof(int64_t));
    if (shrunk) rowind = shrunk; /* else the larger block stays */
  }
  pb->pairs = NULL;
  pb->n = pb->cap = 0;
  if (!rowind) {
    free(colptr);
    return KS_ERR_MEMORY;
  }
  out->nrow = nrow;
  out->ncol = ncol;
  out->nnz = p;
  out->colptr = colptr;
  out->rowind = rowind;
  return 0;
}

/* Build the CSR view of the pattern. */
int ks_csc_build_rows(ks_csc *a) {
  a->rowptr = calloc((size_t)a->nrow + 1, sizeof(int64_t));
  a->colind = malloc((size_t)(a->nnz ? a->nnz : 1) * sizeof(int64_t));
  int64_t *next = malloc((size_t)(a->nrow ? a->nrow : 1) * sizeof(int64_t));
  if (!a->rowptr || !a->colind || !next) {
    free(next);
    return KS_ERR_MEMORY;
  }
  for (int64_t k = 0; k < a->nnz; k++) a->rowptr[a->rowind[k] + 1]++;
  for (int64_t r = 0; r < a->nrow; r++) a->rowptr[r + 1] += a->rowptr[r];
  memcpy(next, a->rowptr, (size_t)a->nrow * sizeof(int64_t));
  for (int64_t c = 0; c < a->ncol; c++)
    for (int64_t k = a->colptr[c]; k < a->colptr[c + 1]; k++) a->colind[next[a->rowind[k]]++] = c;
  free(next);
  return 0;
}

/* Position of (row, col), -1 if absent (binary search in the column). */
int64_t ks_csc_find(const ks_csc *a, int64_t row, int64_t col) {
  int64_t lo = a->colptr[col], hi = a->colptr[col + 1] - 1;
  while (lo <= hi) {
    int64_t mid = (lo + hi) / 2;
    if (a->rowind[mid] == row) return mid;
    if (a->rowind[mid] < row) lo = mid + 1; else hi = mid - 1;
  }
  return -1;
}

/* Copy the pattern into the caller's index arrays (unless they are a's) and borrow them. */
void ks_csc_move_into(ks_csc *a, int64_t *colptr, int64_t *rowind) {
  if (colptr != a->colptr) memcpy(colptr, a->colptr, sizeof(int64_t) * (size_t)(a->ncol + 1));
  if (rowind != a->rowind) memcpy(rowind, a->rowind, sizeof(int64_t) * (size_t)a->nnz);
  if (!a->borrowed) {
    if (colptr != a->colptr) free(a->colptr);
    if (rowind != a->rowind) free(a->rowind);
  }
  a->colptr = colptr;
  a->rowind = rowind;
  a->borrowed = 1;
}

/* Free the arrays (borrowed index arrays stay with their owner). */
void ks_csc_free(ks_csc *a) {
  if (!a->borrowed) {
    free(a->colptr);
    free(a->rowind);
  }
  free(a->rowptr);
  free(a->colind);
  memset(a, 0, sizeof *a);
}
