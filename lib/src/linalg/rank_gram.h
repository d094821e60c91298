/* Ordered rank decisions of a large, sparse loop block while the mechanism
 * moves, through the Cholesky factor of its rows' Gram matrix.
 *
 * With the rows b_i of a block normalised to unit length, the ordered PUTD
 * (KS_PUTD_PIVOT_ORDERED) calls row k dependent when the part of b_k
 * orthogonal to the earlier independent rows is at most tol. That part's
 * squared length is the k-th pivot d_k of the Cholesky factorisation of
 * G = B Bᵀ taken in the same order, with the columns of dependent rows left
 * out. G is as sparse as the mechanism (rows couple when they share a body),
 * so the factorisation costs O(fill) instead of the dense kernel's O(n² m):
 * the per-step monitor of rank_monitor.c can then watch blocks of thousands
 * of rows (`gen fourbars --n 40`, one block of 486 columns x 605 rows).
 * Squaring costs nothing at the monitor's tolerances (5e-2: pivots of 2.5e-3).
 *
 * The pattern of G, its elimination tree and the pattern of L are built once;
 * each decision only refills values (no allocation). */
#ifndef KANESIM_RANK_GRAM_H
#define KANESIM_RANK_GRAM_H

#include <stdint.h>

typedef struct {
  int n;              /* rows of the block */
  int64_t *Gp;        /* (n+1) upper triangle of G by columns, diagonal last in each column */
  int *Gi;            /* (nnz(G)) row indices */
  double *Gx;         /* (nnz(G)) values, filled by the caller or ks_rank_gram_fill */
  int *parent;        /* (n) elimination tree of G */
  int64_t *Lp;        /* (n+1) column starts of L (strictly lower part) */
  int *Li;            /* (nnz(L)) */
  double *Lx;         /* (nnz(L)) */
  int64_t *Lfill;     /* (n) next free slot of each column */
  double *Ldiag;      /* (n) diagonal of L; 0 for a dependent row */
  double *x;          /* (n) work */
  int *stack, *mark;  /* (n) work */
} ks_rank_gram;

/* Build G's pattern from the rows' bodies (row i touches bodies rb[2i], rb[2i+1],
 * -1 for none), its elimination tree and L's pattern. Returns 0 or KS_ERR_MEMORY. */
int ks_rank_gram_init(ks_rank_gram *g, int n, const int *rb);
/* Whether a per-step decision is affordable: L holds at most
 * KS_RANK_GRAM_MAX_FILL entries per row. The tree-first order that the ordered
 * decision needs leaves chains of loops (gen ladder) with a dense factor on the
 * closure rows: 114, 223, 441 entries per row at 50, 100, 200 rungs (O(N³) per
 * step: 0.78 s a step at 200 rungs), against 6.6 for a row of four-bars at any N. */
#define KS_RANK_GRAM_MAX_FILL 32
int ks_rank_gram_affordable(const ks_rank_gram *g);
/* Fill g->Gx from the rows' coefficients: G(i, j) is the sum, over the sides
 * si, sj (0 then 1) of rows i and j that are on the same body (not the
 * ground), of the dot products of those sides' w coefficients, side s of row
 * i at rv[(2 i + s) w .. (2 i + s + 1) w). bodies(ctx, i, b) gives row i's
 * bodies b[0], b[1] in the order of its sides (-1: the ground). */
void ks_rank_gram_fill(ks_rank_gram *g, const double *rv, int w,
                       void (*bodies)(const void *ctx, int i, int b[2]), const void *ctx);
/* Factor G (values in g->Gx) in row order; dependent[k] = 1 when row k's
 * remaining relative norm is at most tol. Returns the rank; -1 (and nothing
 * decided) when the factor is not affordable (never stored). */
int ks_rank_gram_decide(ks_rank_gram *g, double tol, int *dependent);
/* Free. */
void ks_rank_gram_free(ks_rank_gram *g);

#endif
