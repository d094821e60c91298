/* Orderings for KLU: on a pattern, METIS nested dissection through KLU's
 * user-ordering hook and KLU's own AMD and COLAMD; with the model, METIS, AMD
 * and the natural order of the bodies, expanded to the unknowns and handed
 * to KLU as a given order (see ordering.h). */
#include "solver/ordering.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include <amd.h>
#include <metis.h>
#include <sunlinsol/sunlinsol_klu.h>

#include "kanesim/status.h"
#include "linalg/sparse.h"

static const char *const order_names[] = {"auto", "metis", "amd", "colamd", "natural"};
#define NORDER ((int)(sizeof order_names / sizeof order_names[0]))

/* Name to enum. */
int ks_ordering_parse(const char *name) {
  if (!name) return -1;
  for (int k = 0; k < NORDER; k++)
    if (!strcmp(name, order_names[k])) return k;
  return -1;
}

/* Enum to name. */
const char *ks_ordering_name(int ordering) {
  return ordering >= 0 && ordering < NORDER ? order_names[ordering] : "?";
}

/* AUTO on a bare pattern: COLAMD, the only pattern-level ordering that
 * survives the zero multiplier diagonals (bench/results/ordering.md). */
int ks_ordering_resolve(int ordering) { return ordering == KS_ORDER_AUTO ? KS_ORDER_COLAMD : ordering; }

/* AUTO for a model: the fastest refactorisation measured for its topology
 * (bench/results/ordering.md). COLAMD on chains (no loop) and on ladders (one
 * loop block of N loops), N = 10² .. 10⁵, by 1.4 - 1.7 x over the body-level
 * AMD and natural orders and 4 - 5 x over body-level METIS; unmeasured
 * topologies get the same. */
int ks_ordering_resolve_model(int ordering, const ks_model *m) {
  (void)m;
  if (ordering != KS_ORDER_AUTO) return ordering;
  /* Trees took the natural body order while COLAMD's refactorisations were
   * rejected for a pivot ratio below 1e-13 (every setup a full factorisation,
   * a chain of 1000 rods 2.66 s natural vs 4.41 s COLAMD over 0.1 s). With the
   * KLU solver's pivot-growth test (klu_solver.c) COLAMD keeps its
   * refactorisations, and is as fast or faster on trees too
   * (bench/results/scaling.md, CPU per step, same run: chain 10^3 0.95 x,
   * 10^4 0.88 x natural; rope 10^4 0.99 x) with 16 - 24 % fewer entries in L + U;
   * on ladders and four-bars 1.4 - 1.8 x faster than natural. So COLAMD
   * everywhere. */
  return KS_ORDER_COLAMD;
}

/* The graph of A + Aᵀ without the diagonal in METIS' form (each edge in both
 * lists, no duplicates). 0, KS_ERR_ARGUMENT when it does not fit idx_t, or
 * KS_ERR_MEMORY. */
static int sym_graph(int64_t n, const int64_t *Ap, const int64_t *Ai, idx_t **xadj_out, idx_t **adj_out) {
  *xadj_out = NULL;
  *adj_out = NULL;
  if (n < 0 || n >= (int64_t)IDX_MAX) return KS_ERR_ARGUMENT;
  int64_t *deg = calloc((size_t)n + 1, sizeof(int64_t));
  if (!deg) return KS_ERR_MEMORY;
  for (int64_t j = 0; j < n; j++)
    for (int64_t p = Ap[j]; p < Ap[j + 1]; p++) {
      int64_t i = Ai[p];
      if (i < 0 || i >= n) {
        free(deg);
        return KS_ERR_ARGUMENT;
      }
      if (i != j) {
        deg[i]++;
        deg[j]++;
      }
    }
  int64_t total = 0;
  for (int64_t i = 0; i < n; i++) total += deg[i];
  if (total >= (int64_t)IDX_MAX) { /* METIS' 32-bit edge offsets would overflow */
    free(deg);
    return KS_ERR_ARGUMENT;
  }
  idx_t *xadj = malloc(sizeof(idx_t) * ((size_t)n + 1));
  idx_t *adj = malloc(sizeof(idx_t) * ((size_t)total + 1));
  idx_t *mark = malloc(sizeof(idx_t) * ((size_t)n + 1));
  if (!xadj || !adj || !mark) {
    free(deg);
    free(xadj);
    free(adj);
    free(mark);
    return KS_ERR_MEMORY;
  }
  /* deg becomes the fill position of each list */
  xadj[0] = 0;
  for (int64_t i = 0; i < n; i++) xadj[i + 1] = xadj[i] + (idx_t)deg[i];
  for (int64_t i = 0; i < n; i++) deg[i] = xadj[i];
  for (int64_t j = 0; j < n; j++)
    for (int64_t p = Ap[j]; p < Ap[j + 1]; p++) {
      int64_t i = Ai[p];
      if (i == j) continue;
      adj[deg[i]++] = (idx_t)j;
      adj[deg[j]++] = (idx_t)i;
    }
  /* drop duplicates (an entry present as both (i, j) and (j, i)), compacting in place */
  for (int64_t i = 0; i < n; i++) mark[i] = -1;
  idx_t out = 0;
  for (int64_t i = 0; i < n; i++) {
    idx_t start = xadj[i], end = xadj[i + 1];
    xadj[i] = out;
    for (idx_t p = start; p < end; p++) {
      idx_t k = adj[p];
      if (mark[k] == (idx_t)i) continue;
      mark[k] = (idx_t)i;
      adj[out++] = k;
    }
  }
  xadj[n] = out;
  free(deg);
  free(mark);
  *xadj_out = xadj;
  *adj_out = adj;
  return 0;
}

/* Nonzeros of the Cholesky factor of the graph's matrix in the order perm,
 * diagonal included, by the elimination tree (Liu, with path compression) and
 * row-subtree traversal; -1 when the count passes budget (the walk costs
 * O(nnz(L)) and a bad order can have a huge L). */
static double cholesky_lnz(int64_t n, const idx_t *xadj, const idx_t *adj, const int64_t *perm,
                           int64_t budget) {
  int64_t *work = malloc(sizeof(int64_t) * 3 * ((size_t)n + 1)); /* iperm, parent, anc: n each */
  if (!work) return -1;
  int64_t *iperm = work, *parent = work + n + 1, *anc = work + 2 * (n + 1);
  for (int64_t k = 0; k < n; k++) iperm[perm[k]] = k;
  for (int64_t k = 0; k < n; k++) {
    parent[k] = -1;
    anc[k] = -1;
    int64_t old = perm[k];
    for (idx_t p = xadj[old]; p < xadj[old + 1]; p++) {
      int64_t i = iperm[adj[p]];
      while (i != -1 && i < k) {
        int64_t next = anc[i];
        anc[i] = k;
        if (next == -1) parent[i] = k;
        i = next;
      }
    }
  }
  int64_t *mark = anc; /* reused */
  for (int64_t k = 0; k < n; k++) mark[k] = -1;
  int64_t count = n;
  for (int64_t k = 0; k < n && count <= budget; k++) {
    mark[k] = k;
    int64_t old = perm[k];
    for (idx_t p = xadj[old]; p < xadj[old + 1]; p++) {
      int64_t i = iperm[adj[p]];
      if (i > k) continue;
      for (; mark[i] != k; i = parent[i]) { /* L(k, i) != 0 along the path to k */
        mark[i] = k;
        count++;
      }
    }
  }
  free(work);
  return count <= budget ? (double)count : -1;
}

/* Visits the fill count may spend: enough for any reasonable order. */
static int64_t lnz_budget(int64_t n, int64_t nnz) { return 32 * (nnz + n) + 1000; }

/* METIS ordering of a pattern. */
int ks_ordering_metis(int64_t n, const int64_t *Ap, const int64_t *Ai, int64_t *perm, double *lnz) {
  if (n < 0 || !Ap || !Ai || !perm) return KS_ERR_ARGUMENT;
  if (lnz) *lnz = (double)n;
  if (n == 0) return 0;
  idx_t *xadj, *adj;
  int rc = sym_graph(n, Ap, Ai, &xadj, &adj);
  if (rc) return rc;
  if (xadj[n] == 0) { /* no off-diagonal entry: METIS_NodeND fails on an edgeless graph */
    for (int64_t k = 0; k < n; k++) perm[k] = k;
  } else {
    idx_t nv = (idx_t)n, options[METIS_NOPTIONS];
    idx_t *mperm = malloc(sizeof(idx_t) * (size_t)n), *miperm = malloc(sizeof(idx_t) * (size_t)n);
    if (!mperm || !miperm) {
      rc = KS_ERR_MEMORY;
    } else {
      METIS_SetDefaultOptions(options);
      options[METIS_OPTION_NUMBERING] = 0;
      /* METIS: A'[i] = A[perm[i]] (ometis.c), KLU's Perm[k] = old index */
      int mrc = METIS_NodeND(&nv, xadj, adj, NULL, options, mperm, miperm);
      if (mrc == METIS_OK)
        for (int64_t k = 0; k < n; k++) perm[k] = mperm[k];
      else
        rc = mrc == METIS_ERROR_MEMORY ? KS_ERR_MEMORY : KS_ERR_ARGUMENT;
    }
    free(mperm);
    free(miperm);
  }
  if (!rc && lnz) *lnz = cholesky_lnz(n, xadj, adj, perm, lnz_budget(n, Ap[n]));
  free(xadj);
  free(adj);
  return rc;
}

/* KLU callback: METIS. */
SuiteSparse_long ks_ordering_metis_klu(SuiteSparse_long n, SuiteSparse_long *Ap, SuiteSparse_long *Ai,
                                       SuiteSparse_long *Perm, klu_l_common *Common) {
  double lnz;
  if (ks_ordering_metis(n, Ap, Ai, Perm, &lnz)) return 0;
  return lnz > 0 ? (SuiteSparse_long)lnz : -1;
}

/* KLU callback: the order in Common->user_data, else the identity. */
SuiteSparse_long ks_ordering_given_klu(SuiteSparse_long n, SuiteSparse_long *Ap, SuiteSparse_long *Ai,
                                       SuiteSparse_long *Perm, klu_l_common *Common) {
  if (n <= 0 || !Ap || !Ai || !Perm) return 0;
  const ks_matrix_order *o = Common ? Common->user_data : NULL;
  if (o && o->n == n && o->perm)
    memcpy(Perm, o->perm, sizeof(SuiteSparse_long) * (size_t)n);
  else
    for (SuiteSparse_long k = 0; k < n; k++) Perm[k] = k;
  idx_t *xadj, *adj;
  if (sym_graph(n, Ap, Ai, &xadj, &adj)) return -1; /* no estimate; the order stands */
  double lnz = cholesky_lnz(n, xadj, adj, Perm, lnz_budget(n, Ap[n]));
  free(xadj);
  free(adj);
  return lnz > 0 ? (SuiteSparse_long)lnz : -1;
}

/* A 32-bit KLU block pattern (n x n, nnz = Ap[n]) widened to int64 for the
 * pattern-level routines above; 0 or KS_ERR_MEMORY (both set to NULL). */
static int widen_pattern(int n, const int *Ap, const int *Ai, int64_t **Ap64, int64_t **Ai64) {
  *Ap64 = malloc(sizeof(int64_t) * ((size_t)n + 1));
  *Ai64 = malloc(sizeof(int64_t) * ((size_t)Ap[n] + 1));
  if (!*Ap64 || !*Ai64) {
    free(*Ap64);
    free(*Ai64);
    *Ap64 = *Ai64 = NULL;
    return KS_ERR_MEMORY;
  }
  for (int k = 0; k <= n; k++) (*Ap64)[k] = Ap[k];
  for (int p = 0; p < Ap[n]; p++) (*Ai64)[p] = Ai[p];
  return 0;
}

/* A 64-bit KLU ordering callback order64 run on a widened copy of a 32-bit
 * block (Common's user_data passed on): its order narrowed into Perm and its
 * return (0 failed, else the estimate of nnz(L)) as an int, -1 for none or
 * one too large. */
static int order_widened(int n, int *Ap, int *Ai, int *Perm, klu_common *Common,
                         SuiteSparse_long (*order64)(SuiteSparse_long, SuiteSparse_long *, SuiteSparse_long *,
                                                     SuiteSparse_long *, klu_l_common *)) {
  if (n <= 0 || !Ap || !Ai || !Perm) return 0;
  int64_t *Ap64, *Ai64, *perm = malloc(sizeof(int64_t) * ((size_t)n + 1));
  if (!perm || widen_pattern(n, Ap, Ai, &Ap64, &Ai64)) {
    free(perm);
    return 0;
  }
  klu_l_common c64;
  c64.user_data = Common ? Common->user_data : NULL;
  SuiteSparse_long lnz = order64(n, Ap64, Ai64, perm, &c64);
  if (lnz != 0)
    for (int k = 0; k < n; k++) Perm[k] = (int)perm[k];
  free(Ap64);
  free(Ai64);
  free(perm);
  if (lnz == 0) return 0;
  return lnz > 0 && lnz < INT_MAX ? (int)lnz : -1;
}

/* KLU (32-bit) callback: METIS, as ks_ordering_metis_klu on a widened copy of
 * the block (analysis only; METIS' own graph is larger than the copy). */
int ks_ordering_metis_klu32(int n, int *Ap, int *Ai, int *Perm, klu_common *Common) {
  return order_widened(n, Ap, Ai, Perm, Common, ks_ordering_metis_klu);
}

/* KLU (32-bit) callback: the order in Common->user_data, else the identity
 * (as ks_ordering_given_klu, on a widened copy of the block). */
int ks_ordering_given_klu32(int n, int *Ap, int *Ai, int *Perm, klu_common *Common) {
  return order_widened(n, Ap, Ai, Perm, Common, ks_ordering_given_klu);
}

/* Settings of a klu_l_common onto a klu_common (ordering callbacks to their
 * 32-bit twins). */
int ks_ordering_klu32_settings(klu_common *c32, const klu_l_common *c64) {
  klu_defaults(c32);
  c32->tol = c64->tol;
  c32->memgrow = c64->memgrow;
  c32->initmem_amd = c64->initmem_amd;
  c32->initmem = c64->initmem;
  c32->maxwork = c64->maxwork;
  c32->btf = (int)c64->btf;
  c32->ordering = (int)c64->ordering;
  c32->scale = (int)c64->scale;
  c32->halt_if_singular = (int)c64->halt_if_singular;
  c32->user_data = c64->user_data;
  if (!c64->user_order) c32->user_order = NULL;
  else if (c64->user_order == ks_ordering_metis_klu) c32->user_order = ks_ordering_metis_klu32;
  else if (c64->user_order == ks_ordering_given_klu) c32->user_order = ks_ordering_given_klu32;
  else return KS_ERR_ARGUMENT;
  return 0;
}

/* The graph of bodies (joints and springs between two bodies) as a CSC
 * pattern, both directions, no diagonal. */
int ks_body_graph(const ks_model *m, ks_csc *g) {
  ks_pattern_builder pb = {0};
  int rc = 0;
  for (int j = 0; j < m->njoint && !rc; j++) {
    int a = m->joint_parent[j], b = m->joint_child[j];
    if (a < 0 || b < 0 || a == b) continue;
    rc = ks_pattern_add(&pb, a, b);
    if (!rc) rc = ks_pattern_add(&pb, b, a);
  }
  for (int k = 0; k < m->nforce && !rc; k++) {
    if (m->force_type[k] != KS_FORCE_SPRING) continue;
    int a = m->force_body[2 * k], b = m->force_body[2 * k + 1];
    if (a < 0 || b < 0 || a == b) continue;
    rc = ks_pattern_add(&pb, a, b);
    if (!rc) rc = ks_pattern_add(&pb, b, a);
  }
  if (rc) {
    free(pb.pairs);
    return rc;
  }
  return ks_pattern_finish(&pb, m->nbody, m->nbody, g);
}

/* The order of the bodies. */
int ks_body_order(const ks_model *m, int ordering, int *order) {
  int nb = m->nbody;
  ordering = ks_ordering_resolve_model(ordering, m);
  if (ordering == KS_ORDER_NATURAL) {
    char *seen = calloc((size_t)nb + 1, 1);
    if (!seen) return KS_ERR_MEMORY;
    int ok = 1;
    for (int k = 0; k < nb && ok; k++) {
      int b = m->tree_order[k];
      ok = b >= 0 && b < nb && !seen[b];
      if (ok) seen[b] = 1;
    }
    free(seen);
    for (int k = 0; k < nb; k++) order[k] = ok ? m->tree_order[k] : k;
    return 0;
  }
  if (ordering != KS_ORDER_METIS && ordering != KS_ORDER_AMD) return KS_ERR_ARGUMENT;
  if (nb == 0) return 0;
  ks_csc g = {0};
  int rc = ks_body_graph(m, &g);
  int64_t *perm = rc ? NULL : malloc(sizeof(int64_t) * (size_t)nb);
  if (!rc && !perm) rc = KS_ERR_MEMORY;
  if (!rc && ordering == KS_ORDER_METIS) {
    rc = ks_ordering_metis(nb, g.colptr, g.rowind, perm, NULL);
  } else if (!rc) {
    double info[AMD_INFO];
    SuiteSparse_long st = amd_l_order(nb, g.colptr, g.rowind, perm, NULL, info);
    rc = st == AMD_OK || st == AMD_OK_BUT_JUMBLED ? 0 : st == AMD_OUT_OF_MEMORY ? KS_ERR_MEMORY : KS_ERR_ARGUMENT;
  }
  if (!rc)
    for (int k = 0; k < nb; k++) order[k] = (int)perm[k];
  free(perm);
  ks_csc_free(&g);
  return rc;
}

/* The active rows bucketed by the position of the later body of their joint:
 * position k's rows are rows[start[k + 1] .. start[k + 2]), rows of joints with
 * both ends on the ground rows[0 .. start[1]). */
static int rows_by_body(const ks_model *m, const int *order, int64_t **start_out, int64_t **rows_out) {
  int nb = m->nbody;
  int64_t *start = calloc((size_t)nb + 3, sizeof(int64_t));
  int64_t *rows = malloc(sizeof(int64_t) * ((size_t)m->nrow_active + 1));
  int *pos = malloc(sizeof(int) * ((size_t)nb + 1));
  if (!start || !rows || !pos) {
    free(start);
    free(rows);
    free(pos);
    return KS_ERR_MEMORY;
  }
  for (int k = 0; k < nb; k++) pos[order[k]] = k;
  for (int pass = 0; pass < 2; pass++) {
    for (int a = 0; a < m->nrow_active; a++) {
      int j = m->row_joint[m->active_row[a]];
      int pp = m->joint_parent[j] < 0 ? -1 : pos[m->joint_parent[j]];
      int pc = m->joint_child[j] < 0 ? -1 : pos[m->joint_child[j]];
      int key = (pp > pc ? pp : pc) + 1; /* 0: the ground */
      if (pass == 0) start[key + 2]++;
      else rows[start[key + 1]++] = a;
    }
    if (pass == 0)
      for (int k = 0; k <= nb + 1; k++) start[k + 1] += start[k];
  }
  free(pos);
  *start_out = start;
  *rows_out = rows;
  return 0;
}

/* A body-by-body order of n unknowns (AUTO resolved for m; COLAMD: none,
 * o->perm = NULL): first the unknowns of the rows of joints with both ends on
 * the ground, then per body in the bodies' order its own unknowns (body_unknowns
 * writes them to out and returns how many) and those of the active rows it
 * closes, the rows whose joint's later body it is (row_unknowns, on the rows'
 * active indices rows[0 .. nr)). */
static int body_by_body(ks_matrix_order *o, const ks_model *m, int ordering, int64_t n,
                        int64_t (*body_unknowns)(const void *ctx, int b, int64_t *out),
                        int64_t (*row_unknowns)(const void *ctx, const int64_t *rows, int64_t nr, int64_t *out),
                        const void *ctx) {
  o->n = n;
  o->perm = NULL;
  if (ks_ordering_resolve_model(ordering, m) == KS_ORDER_COLAMD) return 0;
  int64_t *start = NULL, *rows = NULL;
  int *order = malloc(sizeof(int) * ((size_t)m->nbody + 1));
  int rc = order ? ks_body_order(m, ordering, order) : KS_ERR_MEMORY;
  if (!rc) rc = rows_by_body(m, order, &start, &rows);
  if (!rc) {
    o->perm = malloc(sizeof(int64_t) * ((size_t)n + 1));
    if (!o->perm) rc = KS_ERR_MEMORY;
  }
  int64_t k = 0;
  for (int t = -1; t < m->nbody && !rc; t++) {
    if (t >= 0) k += body_unknowns(ctx, order[t], o->perm + k);
    k += row_unknowns(ctx, rows + start[t + 1], start[t + 2] - start[t + 1], o->perm + k);
  }
  if (!rc && k != n) rc = KS_ERR_ARGUMENT; /* the matrix's layout changed under us */
  free(order);
  free(start);
  free(rows);
  if (rc) ks_matrix_order_free(o);
  return rc;
}

/* Body b's unknowns in the Newton matrix (ks_maximal e): its q, its v, its quaternion row. */
static int64_t newton_body(const void *ctx, int b, int64_t *out) {
  const ks_maximal *e = ctx;
  const ks_model *m = e->m;
  int nq = m->body_particle[b] ? 3 : 7, nv = m->body_particle[b] ? 3 : 6;
  int64_t k = 0;
  for (int i = 0; i < nq; i++) out[k++] = m->body_qadr[b] + i;
  for (int i = 0; i < nv; i++) out[k++] = e->off_v + m->body_vadr[b] + i;
  if (!m->body_particle[b]) out[k++] = e->off_mu + m->nrow_active + m->body_quatrow[b];
  return k;
}

/* The Newton matrix's unknowns of nr active rows: their λ, then their μ. */
static int64_t newton_rows(const void *ctx, const int64_t *rows, int64_t nr, int64_t *out) {
  const ks_maximal *e = ctx;
  for (int64_t r = 0; r < nr; r++) out[r] = e->off_lam + rows[r];
  for (int64_t r = 0; r < nr; r++) out[nr + r] = e->off_mu + rows[r];
  return 2 * nr;
}

/* Newton matrix: body by body. */
int ks_newton_order_init(ks_matrix_order *o, const ks_maximal *e, int ordering) {
  return body_by_body(o, e->m, ordering, e->ny, newton_body, newton_rows, e);
}

/* Body b's unknowns in the KKT matrix (model ctx): its speeds. */
static int64_t kkt_body(const void *ctx, int b, int64_t *out) {
  const ks_model *m = ctx;
  int nv = m->body_particle[b] ? 3 : 6;
  for (int i = 0; i < nv; i++) out[i] = m->body_vadr[b] + i;
  return nv;
}

/* The KKT matrix's unknowns of nr active rows: their multipliers. */
static int64_t kkt_rows(const void *ctx, const int64_t *rows, int64_t nr, int64_t *out) {
  const ks_model *m = ctx;
  for (int64_t r = 0; r < nr; r++) out[r] = m->nv + rows[r];
  return nr;
}

/* KKT matrix: body by body. */
int ks_kkt_order_init(ks_matrix_order *o, const ks_model *m, int ordering) {
  return body_by_body(o, m, ordering, (int64_t)m->nv + m->nrow_active, kkt_body, kkt_rows, m);
}

/* Free. */
void ks_matrix_order_free(ks_matrix_order *o) {
  free(o->perm);
  o->perm = NULL;
  o->n = 0;
}

/* Set the ordering fields. */
int ks_ordering_apply_klu_given(klu_l_common *Common, int ordering, const ks_matrix_order *o) {
  if (!Common) return KS_ERR_ARGUMENT;
  int ord = ks_ordering_resolve(ordering);
  if (ord < KS_ORDER_METIS || ord > KS_ORDER_NATURAL) return KS_ERR_ARGUMENT;
  if ((o && o->perm) || ord == KS_ORDER_NATURAL) {
    Common->ordering = 3;
    Common->user_order = ks_ordering_given_klu;
    Common->user_data = (void *)(o && o->perm ? o : NULL);
    Common->btf = 0;
    return 0;
  }
  Common->ordering = ord == KS_ORDER_METIS ? 3 : ord == KS_ORDER_AMD ? 0 : 1;
  Common->user_order = ord == KS_ORDER_METIS ? ks_ordering_metis_klu : NULL;
  return 0;
}

/* Without a given order. */
int ks_ordering_apply_klu(klu_l_common *Common, int ordering) {
  return ks_ordering_apply_klu_given(Common, ordering, NULL);
}

/* Hook for ks_klu_solver_new. */
void ks_ordering_configure_klu(klu_l_common *Common, void *data) {
  const ks_ordering_choice *ch = data;
  ks_ordering_apply_klu_given(Common, ch ? ch->ordering : KS_ORDER_AUTO, ch ? ch->order : NULL);
}

/* On SUNDIALS' KLU solver. */
int ks_ordering_apply_sunklu_given(SUNLinearSolver LS, int ordering, const ks_matrix_order *o) {
  if (!LS) return KS_ERR_ARGUMENT;
  sun_klu_common *c = SUNLinSol_KLUGetCommon(LS);
  return c ? ks_ordering_apply_klu_given(c, ordering, o) : KS_ERR_ARGUMENT;
}

/* The same without a given order. */
int ks_ordering_apply_sunklu(SUNLinearSolver LS, int ordering) {
  return ks_ordering_apply_sunklu_given(LS, ordering, NULL);
}
