/* The two-way split of a Newton matrix's unknowns for the split solver: a
 * METIS bisection of the graph of bodies, the rows of the cut joints as the
 * separator, and an elimination order per half that leaves the unknowns next
 * to the cut for last (split_solver.h says why).
 *
 * The separator is a set of BODIES (one per cut joint or spring, for a chain
 * the body at the cut) with the rows of every joint that touches one: then
 * each half is the Newton matrix of a sub-mechanism (its bodies, the rows of
 * its own joints and of its joints to the ground: a subset of independent
 * rows), nonsingular like the whole. A separator of rows alone (the cut
 * joint's λ, μ) is smaller but not enough: the rows' second derivatives
 * couple one body's speeds to the other's coordinates, and moving single
 * unknowns across leaves a half with a quaternion-norm or joint row that has
 * no entry in its own columns (singular; measured on chains). */
#include "solver/split_solver.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include <metis.h>

#include "kanesim/status.h"
#include "solver/ordering.h"
#include "linalg/sparse.h"

/* Bisect the bodies with METIS (vertex weight 1, edge weight 1); part (nbody). */
static int bisect_bodies(const ks_csc *g, int nb, idx_t *part) {
  if (g->nnz > INT32_MAX || nb > INT32_MAX) return KS_ERR_ARGUMENT;
  idx_t *xadj = malloc(sizeof(idx_t) * ((size_t)nb + 1));
  idx_t *adj = malloc(sizeof(idx_t) * ((size_t)g->nnz + 1));
  if (!xadj || !adj) {
    free(xadj);
    free(adj);
    return KS_ERR_MEMORY;
  }
  for (int b = 0; b <= nb; b++) xadj[b] = (idx_t)g->colptr[b];
  for (int64_t k = 0; k < g->nnz; k++) adj[k] = (idx_t)g->rowind[k];
  idx_t nv = nb, ncon = 1, nparts = 2, cut = 0, options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 1; /* the same split on every run */
  int st = METIS_PartGraphRecursive(&nv, &ncon, xadj, adj, NULL, NULL, NULL, &nparts, NULL, NULL, options,
                                    &cut, part);
  free(xadj);
  free(adj);
  return st == METIS_OK ? 0 : st == METIS_ERROR_MEMORY ? KS_ERR_MEMORY : KS_ERR_ARGUMENT;
}

/* Every edge of g that joins the two halves gets one of its bodies moved to
 * the separator (part 2): the one in the larger half, to keep them even. */
static void cover_cut(const ks_csc *g, int nb, idx_t *part) {
  int64_t size[3] = {0, 0, 0};
  for (int b = 0; b < nb; b++) size[part[b]]++;
  for (int b = 0; b < nb; b++)
    for (int64_t k = g->colptr[b]; k < g->colptr[b + 1]; k++) {
      int c = (int)g->rowind[k];
      if (part[b] == 2 || part[c] == 2 || part[b] == part[c]) continue;
      int move = size[part[b]] >= size[part[c]] ? b : c;
      size[part[move]]--;
      size[2]++;
      part[move] = 2;
      if (move == b) break;
    }
}

/* Breadth-first distance (dist, nbody) of every half's body from the bodies
 * next to the separator, moving only within its half; INT_MAX where no such
 * path exists (and for the separator's bodies). */
static int distance_from_cut(const ks_csc *g, int nb, const idx_t *part, int *dist) {
  int *queue = malloc(sizeof(int) * ((size_t)nb + 1));
  if (!queue) return KS_ERR_MEMORY;
  int head = 0, tail = 0;
  for (int b = 0; b < nb; b++) {
    dist[b] = INT_MAX;
    if (part[b] == 2) continue;
    for (int64_t k = g->colptr[b]; k < g->colptr[b + 1]; k++)
      if (part[g->rowind[k]] == 2) {
        dist[b] = 0;
        queue[tail++] = b;
        break;
      }
  }
  while (head < tail) {
    int b = queue[head++];
    for (int64_t k = g->colptr[b]; k < g->colptr[b + 1]; k++) {
      int c = (int)g->rowind[k];
      if (part[c] == part[b] && dist[c] == INT_MAX) {
        dist[c] = dist[b] + 1;
        queue[tail++] = c;
      }
    }
  }
  free(queue);
  return 0;
}

/* The bodies in elimination order (order, nbody): half 0 then half 1, each
 * from the farthest from the separator to the nearest (ties by index), then
 * the separator's. */
static int order_bodies(int nb, const idx_t *part, const int *dist, int *order) {
  int dmax = 0;
  for (int b = 0; b < nb; b++)
    if (dist[b] != INT_MAX && dist[b] > dmax) dmax = dist[b];
  /* buckets: key 0 = unreachable, key 1 + (dmax - d) for distance d */
  int nkey = dmax + 2;
  int *start = calloc((size_t)nkey + 1, sizeof(int));
  if (!start) return KS_ERR_MEMORY;
  int k = 0;
  for (int h = 0; h < 3; h++) {
    memset(start, 0, sizeof(int) * ((size_t)nkey + 1));
    for (int b = 0; b < nb; b++)
      if (part[b] == h) start[(dist[b] == INT_MAX ? 0 : 1 + dmax - dist[b]) + 1]++;
    for (int key = 0; key < nkey; key++) start[key + 1] += start[key];
    for (int b = 0; b < nb; b++)
      if (part[b] == h) order[k + start[dist[b] == INT_MAX ? 0 : 1 + dmax - dist[b]]++] = b;
    k += start[nkey - 1];
  }
  free(start);
  return 0;
}

/* Half and order of every unknown from its owners and the body split. */
static int place_unknowns(ks_split_plan *sp, const ks_model *m, const int *owner, const idx_t *part,
                          const int *body_order) {
  int nb = m->nbody;
  int64_t n = sp->n;
  int *pos = malloc(sizeof(int) * ((size_t)nb + 1));
  int64_t *key = malloc(sizeof(int64_t) * ((size_t)n + 1));
  int64_t *start = calloc(2 * (size_t)nb + 3, sizeof(int64_t));
  if (!pos || !key || !start) {
    free(pos);
    free(key);
    free(start);
    return KS_ERR_MEMORY;
  }
  for (int k = 0; k < nb; k++) pos[body_order[k]] = k;
  for (int64_t i = 0; i < n; i++) {
    int a = owner[2 * i], b = owner[2 * i + 1];
    int pa = a < 0 ? -1 : (int)part[a], pb = b < 0 ? -1 : (int)part[b];
    /* a half takes what touches only its bodies and the ground; the rest (a
     * separator body's own unknowns, rows of joints that touch one) is the separator */
    sp->part[i] = (signed char)(pa < 0 && pb < 0 ? 0 : pa < 0 ? pb : pb < 0 || pa == pb ? pa : 2);
    int later = a < 0 ? (b < 0 ? -1 : pos[b]) : b < 0 ? pos[a] : pos[a] > pos[b] ? pos[a] : pos[b];
    /* key 0: ground only; then per body position its own unknowns, then the rows it closes */
    key[i] = later < 0 ? 0 : 1 + 2 * (int64_t)later + (a != b);
    start[key[i] + 1]++;
  }
  for (int64_t k = 0; k <= 2 * (int64_t)nb; k++) start[k + 1] += start[k];
  for (int64_t i = 0; i < n; i++) sp->order[start[key[i]]++] = i;
  free(pos);
  free(key);
  free(start);
  return 0;
}

/* The plan (split_solver.h). */
int ks_split_plan_init(ks_split_plan *sp, const ks_model *m, int64_t n, const int *owner) {
  memset(sp, 0, sizeof *sp);
  int nb = m->nbody;
  if (nb < 4) return KS_ERR_ARGUMENT;
  for (int64_t i = 0; i < 2 * n; i++)
    if (owner[i] < -1 || owner[i] >= nb) return KS_ERR_ARGUMENT;
  ks_csc g = {0};
  int rc = ks_body_graph(m, &g);
  idx_t *part = rc ? NULL : malloc(sizeof(idx_t) * ((size_t)nb + 1));
  int *dist = rc ? NULL : malloc(sizeof(int) * ((size_t)nb + 1));
  int *body_order = rc ? NULL : malloc(sizeof(int) * ((size_t)nb + 1));
  sp->n = n;
  sp->part = malloc((size_t)n + 1);
  sp->order = malloc(sizeof(int64_t) * ((size_t)n + 1));
  if (!rc && (!part || !dist || !body_order || !sp->part || !sp->order)) rc = KS_ERR_MEMORY;
  if (!rc) rc = bisect_bodies(&g, nb, part);
  if (!rc) cover_cut(&g, nb, part);
  if (!rc) rc = distance_from_cut(&g, nb, part, dist);
  if (!rc) rc = order_bodies(nb, part, dist, body_order);
  if (!rc) rc = place_unknowns(sp, m, owner, part, body_order);
  if (!rc)
    for (int b = 0; b < nb; b++) sp->separator_bodies += part[b] == 2;
  free(part);
  free(dist);
  free(body_order);
  ks_csc_free(&g);
  if (rc) ks_split_plan_free(sp);
  return rc;
}

/* Entries coupling the halves directly. */
int64_t ks_split_plan_cross(const ks_split_plan *sp, const int64_t *cp, const int64_t *ri) {
  int64_t cross = 0;
  for (int64_t j = 0; j < sp->n; j++)
    for (int64_t e = cp[j]; e < cp[j + 1]; e++) {
      int pi = sp->part[ri[e]], pj = sp->part[j];
      cross += pi < 2 && pj < 2 && pi != pj;
    }
  return cross;
}

/* Free the arrays. */
void ks_split_plan_free(ks_split_plan *sp) {
  free(sp->part);
  free(sp->order);
  sp->part = NULL;
  sp->order = NULL;
  sp->n = 0;
}
