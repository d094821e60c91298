/* Loop closures eliminated at their lowest common ancestor (joint_elim.h). */
#include "engine/joint/joint_elim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A growable int array of the symbolic analysis (init only). */
typedef struct {
  int *v;
  int n, cap;
} ivec;

/* Append x; 0 or KS_ERR_MEMORY. */
static int ivec_push(ivec *a, int x) {
  if (a->n == a->cap) {
    int cap = a->cap ? 2 * a->cap : 64;
    int *v = realloc(a->v, sizeof(int) * (size_t)cap);
    if (!v) return KS_ERR_MEMORY;
    a->v = v;
    a->cap = cap;
  }
  a->v[a->n++] = x;
  return 0;
}

/* The state of the symbolic analysis at one node: slots and their rows. */
typedef struct {
  int *slot_row;  /* (nc) row in each slot, −1: free */
  int *row_slot;  /* (nc) slot of each row at this node, −1: not open here */
  int *free_slot; /* (nc) stack of freed slots */
  int nfree, nslot;
  int *gstamp, *gcount; /* (ngroup) ends of each closure merged at the node gstamp */
} symstate;

/* A slot for row k at the current node. */
static int slot_alloc(symstate *s, int k) {
  int sl = s->nfree ? s->free_slot[--s->nfree] : s->nslot++;
  s->slot_row[sl] = k;
  s->row_slot[k] = sl;
  return sl;
}

/* One more end of closure g merged at node i. */
static void group_bump(symstate *s, int g, int i) {
  if (s->gstamp[g] != i) {
    s->gstamp[g] = i;
    s->gcount[g] = 0;
  }
  s->gcount[g]++;
}

/* The dynamic lists of the analysis, copied into E at the end. */
typedef struct {
  ivec ev, map, front_row, front_slot, own_row, own_side, own_slot;
  ivec rec_group, rec_node, rec_slot_adr, rec_slot, rec_rest_adr, rec_rest_slot, rec_rest_row;
} symlists;

/* Record the elimination of closure g at node i (all its ends merged): its
 * slots, the rows open beside it, then free its slots. */
static int eliminate_symbolic(ks_jelim *E, symstate *s, symlists *y, int g, int i) {
  int r = y->rec_group.n, rc = 0;
  rc |= ivec_push(&y->rec_group, g);
  rc |= ivec_push(&y->rec_node, i);
  rc |= ivec_push(&y->ev, -1 - r);
  for (int a = E->group_adr[g]; a < E->group_adr[g + 1]; a++) rc |= ivec_push(&y->rec_slot, s->row_slot[E->group_row[a]]);
  for (int sl = 0; sl < s->nslot; sl++) {
    int k = s->slot_row[sl];
    if (k < 0 || E->row_group[k] == g) continue;
    rc |= ivec_push(&y->rec_rest_slot, sl);
    rc |= ivec_push(&y->rec_rest_row, k);
  }
  rc |= ivec_push(&y->rec_slot_adr, y->rec_slot.n);
  rc |= ivec_push(&y->rec_rest_adr, y->rec_rest_slot.n);
  for (int a = E->group_adr[g]; a < E->group_adr[g + 1]; a++) {
    int k = E->group_row[a], sl = s->row_slot[k];
    s->slot_row[sl] = -1;
    s->row_slot[k] = -1;
    s->free_slot[s->nfree++] = sl;
  }
  return rc;
}

/* Eliminate the closures among rows[0..n) whose ends are all merged at node i. */
static int eliminate_complete(ks_jelim *E, symstate *s, symlists *y, const int *rows, int n, int i) {
  for (int a = 0; a < n; a++) {
    int g = E->row_group[rows[a]];
    if (E->group_row[E->group_adr[g]] != rows[a]) continue; /* once per closure: at its first row */
    if (s->gstamp[g] == i && s->gcount[g] == 2 && s->row_slot[rows[a]] >= 0) {
      int rc = eliminate_symbolic(E, s, y, g, i);
      if (rc) return rc;
    }
  }
  return 0;
}

/* Copy an ivec into a fresh array (at least one element). */
static int *ivec_take(ivec *a) {
  int *v = malloc(sizeof(int) * (size_t)(a->n + 1));
  if (v && a->n) memcpy(v, a->v, sizeof(int) * (size_t)a->n);
  free(a->v);
  memset(a, 0, sizeof *a);
  return v;
}

/* Closures and their ends: rows grouped by cut joint (row_group[k]: row k's closure). */
static int build_groups(ks_jelim *E, int *gend) {
  const ks_model *m = E->T->m;
  const ks_jloops *L = E->L;
  int *jg = malloc(sizeof(int) * (size_t)(m->njoint + 1));
  if (!jg) return KS_ERR_MEMORY;
  for (int j = 0; j < m->njoint; j++) jg[j] = -1;
  E->ngroup = 0;
  for (int k = 0; k < E->nc; k++) {
    int j = m->row_joint[L->row[k]];
    if (jg[j] < 0) {
      jg[j] = E->ngroup;
      gend[2 * E->ngroup] = m->joint_parent[j] >= 0 ? E->T->body_node[m->joint_parent[j]] : -1;
      gend[2 * E->ngroup + 1] = m->joint_child[j] >= 0 ? E->T->body_node[m->joint_child[j]] : -1;
      E->ngroup++;
    }
    E->row_group[k] = jg[j];
    E->group_adr[jg[j] + 1]++;
  }
  for (int g = 0; g < E->ngroup; g++) E->group_adr[g + 1] += E->group_adr[g];
  int *fill = calloc((size_t)E->ngroup + 1, sizeof(int));
  if (!fill) {
    free(jg);
    return KS_ERR_MEMORY;
  }
  for (int k = 0; k < E->nc; k++) {
    int g = E->row_group[k];
    E->group_row[E->group_adr[g] + fill[g]++] = k;
  }
  free(fill);
  free(jg);
  return 0;
}

/* The symbolic program: for every node (leaves first, then the virtual root),
 * the rows of its body, the merges of its children with the slots their open
 * rows take, the eliminations, and its frontier. Each node's lists are ranges
 * [beg, end) of the shared arrays. */
static int analyse(ks_jelim *E, const int *gend) {
  int n = E->n, nc = E->nc, rc = 0;
  symstate s = {0};
  symlists y;
  memset(&y, 0, sizeof y);
  s.slot_row = malloc(sizeof(int) * (size_t)(nc + 1));
  s.row_slot = malloc(sizeof(int) * (size_t)(nc + 1));
  s.free_slot = malloc(sizeof(int) * (size_t)(nc + 1));
  s.gstamp = malloc(sizeof(int) * (size_t)(E->ngroup + 1));
  s.gcount = calloc((size_t)E->ngroup + 1, sizeof(int));
  /* each closure's ends by node, so that a node finds its own rows without a scan */
  int *end_adr = calloc((size_t)n + 3, sizeof(int)), *end_list = malloc(sizeof(int) * (size_t)(2 * E->ngroup + 1));
  if (!s.slot_row || !s.row_slot || !s.free_slot || !s.gstamp || !s.gcount || !end_adr || !end_list) {
    rc = KS_ERR_MEMORY;
    goto done;
  }
  for (int e = 0; e < 2 * E->ngroup; e++) end_adr[(gend[e] >= 0 ? gend[e] : n) + 2]++;
  for (int i = 0; i <= n; i++) end_adr[i + 2] += end_adr[i + 1];
  for (int e = 0; e < 2 * E->ngroup; e++) end_list[end_adr[(gend[e] >= 0 ? gend[e] : n) + 1]++] = e;
  for (int k = 0; k < nc; k++) s.slot_row[k] = s.row_slot[k] = -1;
  for (int g = 0; g < E->ngroup; g++) s.gstamp[g] = -2;
  for (int step = 0; step <= n && !rc; step++) {
    int i = step < n ? n - 1 - step : n; /* n − 1 .. 0, then the virtual root */
    s.nslot = s.nfree = 0;
    E->ev_beg[i] = y.ev.n;
    E->own_beg[i] = y.own_row.n;
    /* rows with an end at this node's body (the virtual root: the ground's ends, no rows) */
    for (int a = end_adr[i]; a < end_adr[i + 1] && !rc; a++) {
      int g = end_list[a] / 2, side = end_list[a] % 2;
      group_bump(&s, g, i);
      if (i == n) continue;
      for (int b = E->group_adr[g]; b < E->group_adr[g + 1]; b++) {
        int k = E->group_row[b];
        rc |= ivec_push(&y.own_row, k);
        rc |= ivec_push(&y.own_side, side);
        rc |= ivec_push(&y.own_slot, slot_alloc(&s, k));
      }
    }
    E->own_end[i] = y.own_row.n;
    if (!rc && i < n && E->own_end[i] > E->own_beg[i]) /* (a null list takes no offset) */
      rc = eliminate_complete(E, &s, &y, y.own_row.v + E->own_beg[i], E->own_end[i] - E->own_beg[i], i);
    for (int a = E->child_adr[i]; a < E->child_adr[i + 1] && !rc; a++) {
      int c = E->child[a];
      rc |= ivec_push(&y.ev, c);
      for (int p = E->front_beg[c]; p < E->front_end[c]; p++) {
        int k = y.front_row.v[p];
        y.map.v[p] = s.row_slot[k] >= 0 ? s.row_slot[k] : slot_alloc(&s, k);
        if (E->group_row[E->group_adr[E->row_group[k]]] == k) group_bump(&s, E->row_group[k], i);
      }
      if (!rc && E->front_end[c] > E->front_beg[c])
        rc = eliminate_complete(E, &s, &y, y.front_row.v + E->front_beg[c], E->front_end[c] - E->front_beg[c], i);
    }
    E->ev_end[i] = y.ev.n;
    /* the frontier: the rows still open, in slot order */
    E->front_beg[i] = y.front_row.n;
    for (int sl = 0; sl < s.nslot && !rc; sl++) {
      int k = s.slot_row[sl];
      if (k < 0) continue;
      rc |= ivec_push(&y.front_row, k);
      rc |= ivec_push(&y.front_slot, sl);
      rc |= ivec_push(&y.map, -1);
      s.row_slot[k] = -1;
      s.slot_row[sl] = -1;
    }
    E->front_end[i] = y.front_row.n;
    E->nslot[i] = s.nslot;
    if (s.nslot > E->wmax) E->wmax = s.nslot;
    if (i == n && E->front_end[i] != E->front_beg[i]) rc = KS_ERR_UNSUPPORTED; /* every closure ends somewhere */
  }
  if (rc) goto done;
  E->nrec = y.rec_group.n;
  rc |= ivec_push(&y.rec_slot_adr, 0); /* the records' ranges were pushed at their ends: shift in a 0 */
  rc |= ivec_push(&y.rec_rest_adr, 0);
  if (rc) goto done;
  memmove(y.rec_slot_adr.v + 1, y.rec_slot_adr.v, sizeof(int) * (size_t)E->nrec);
  memmove(y.rec_rest_adr.v + 1, y.rec_rest_adr.v, sizeof(int) * (size_t)E->nrec);
  y.rec_slot_adr.v[0] = y.rec_rest_adr.v[0] = 0;
  E->ev = ivec_take(&y.ev);
  E->own_row = ivec_take(&y.own_row);
  E->own_side = ivec_take(&y.own_side);
  E->own_slot = ivec_take(&y.own_slot);
  E->front_row = ivec_take(&y.front_row);
  E->front_slot = ivec_take(&y.front_slot);
  E->map = ivec_take(&y.map);
  E->rec_group = ivec_take(&y.rec_group);
  E->rec_node = ivec_take(&y.rec_node);
  E->rec_slot = ivec_take(&y.rec_slot);
  E->rec_rest_slot = ivec_take(&y.rec_rest_slot);
  E->rec_rest_row = ivec_take(&y.rec_rest_row);
  E->rec_slot_adr = ivec_take(&y.rec_slot_adr);
  E->rec_rest_adr = ivec_take(&y.rec_rest_adr);
  if (!E->ev || !E->own_row || !E->own_side || !E->own_slot || !E->front_row || !E->front_slot || !E->map ||
      !E->rec_group || !E->rec_node || !E->rec_slot || !E->rec_rest_slot || !E->rec_rest_row || !E->rec_slot_adr ||
      !E->rec_rest_adr)
    rc = KS_ERR_MEMORY;
done:
  free(s.slot_row); free(s.row_slot); free(s.free_slot); free(s.gstamp); free(s.gcount);
  free(end_adr); free(end_list);
  free(y.ev.v); free(y.map.v); free(y.front_row.v); free(y.front_slot.v); free(y.own_row.v); free(y.own_side.v);
  free(y.own_slot.v); free(y.rec_group.v); free(y.rec_node.v); free(y.rec_slot_adr.v); free(y.rec_slot.v);
  free(y.rec_rest_adr.v); free(y.rec_rest_slot.v); free(y.rec_rest_row.v);
  return rc;
}

/* Set up: closures, children lists, the symbolic program and the numeric storage. */
int ks_jelim_init(ks_jelim *E, ks_jtree *T, ks_jloops *L) {
  memset(E, 0, sizeof *E);
  E->T = T;
  E->L = L;
  E->n = T->n;
  E->nc = L->nc;
  E->d = T->planar ? 3 : 6; /* the tree's mode now: the blocks are stored at its size */
  E->s2 = E->d * E->d;
  int n = E->n, nc = E->nc, rc = 0;
  size_t n1 = (size_t)n + 1, nc1 = (size_t)nc + 1;
  E->group_adr = calloc(nc1 + 1, sizeof(int));
  E->group_row = malloc(sizeof(int) * nc1);
  E->row_group = malloc(sizeof(int) * nc1);
  E->child_adr = calloc(n1 + 1, sizeof(int));
  E->child = malloc(sizeof(int) * n1);
  E->own_beg = malloc(sizeof(int) * n1);
  E->own_end = malloc(sizeof(int) * n1);
  E->ev_beg = malloc(sizeof(int) * n1);
  E->ev_end = malloc(sizeof(int) * n1);
  E->front_beg = malloc(sizeof(int) * n1);
  E->front_end = malloc(sizeof(int) * n1);
  E->nslot = calloc(n1, sizeof(int));
  int *gend = malloc(sizeof(int) * 2 * nc1);
  if (!E->group_adr || !E->group_row || !E->row_group || !E->child_adr || !E->child || !E->own_beg ||
      !E->own_end || !E->ev_beg || !E->ev_end || !E->front_beg || !E->front_end || !E->nslot || !gend) {
    free(gend);
    return KS_ERR_MEMORY;
  }
  rc = build_groups(E, gend);
  /* children in tree order; the tree roots are the virtual root's */
  for (int i = 0; i < n; i++) E->child_adr[(T->node_parent[i] >= 0 ? T->node_parent[i] : n) + 1]++;
  for (int i = 0; i <= n; i++) E->child_adr[i + 1] += E->child_adr[i];
  int *fill = calloc(n1, sizeof(int));
  if (!fill) rc = KS_ERR_MEMORY;
  for (int i = 0; i < n && !rc; i++) {
    int p = T->node_parent[i] >= 0 ? T->node_parent[i] : n;
    E->child[E->child_adr[p] + fill[p]++] = i;
  }
  free(fill);
  if (!rc) rc = analyse(E, gend);
  free(gend);
  if (rc) return rc;
  /* numeric storage sized by the program */
  E->rec_off = malloc(sizeof(size_t) * ((size_t)E->nrec + 1));
  E->node_off = malloc(sizeof(size_t) * n1);
  if (!E->rec_off || !E->node_off) return KS_ERR_MEMORY;
  size_t off = 0;
  for (int r = 0; r < E->nrec; r++) {
    size_t m = (size_t)(E->rec_slot_adr[r + 1] - E->rec_slot_adr[r]), nr = (size_t)(E->rec_rest_adr[r + 1] - E->rec_rest_adr[r]);
    E->rec_off[r] = off;
    off += m * m + m * nr + 6 * m;
  }
  E->rec_off[E->nrec] = off;
  E->rec_data = malloc(sizeof(double) * (off + 1));
  off = 0;
  for (int i = 0; i < n; i++) {
    size_t w = (size_t)(E->front_end[i] - E->front_beg[i]);
    if ((int)w > E->wfront) E->wfront = (int)w;
    E->node_off[i] = off;
    off += 12 * w + w * w;
  }
  E->node_off[n] = off;
  E->node_data = malloc(sizeof(double) * (off + 1));
  size_t w1 = (size_t)E->wmax + 1;
  E->rec_g = calloc(nc1, sizeof(double));
  E->Ia = calloc((size_t)E->s2 * n1, sizeof(double));
  E->U = calloc((size_t)E->s2 * n1, sizeof(double));
  E->Dinv = calloc((size_t)E->s2 * n1, sizeof(double));
  E->dpar = calloc(3 * n1, sizeof(double));
  E->ppush = calloc(6 * n1, sizeof(double));
  E->epush = calloc((size_t)E->front_end[n] + 1, sizeof(double));
  E->ut = calloc((size_t)T->nu + 1, sizeof(double));
  E->acc = calloc(6 * n1, sizeof(double));
  E->s0 = calloc(nc1, sizeof(double));
  E->rho = calloc(nc1, sizeof(double));
  E->Sf = calloc((size_t)E->s2 * n1, sizeof(double));
  E->own_coef = calloc(6 * ((size_t)E->own_end[n] + 1), sizeof(double));
  E->inertia = 1;
  E->armature = 0;
  E->Kw = calloc(6 * w1, sizeof(double));
  E->Ew = calloc(w1 * w1, sizeof(double));
  E->ew = calloc(w1, sizeof(double));
  if (!E->rec_data || !E->node_data || !E->rec_g || !E->Ia || !E->U || !E->Dinv || !E->dpar || !E->ppush ||
      !E->epush || !E->ut || !E->acc || !E->s0 || !E->rho || !E->Sf || !E->own_coef || !E->Kw || !E->Ew || !E->ew)
    return KS_ERR_MEMORY;
  return 0;
}

/* Free everything. */
void ks_jelim_free(ks_jelim *E) {
  void *p[] = {E->group_adr, E->group_row, E->row_group, E->child_adr, E->child, E->own_beg, E->own_end,
               E->own_row, E->own_side, E->own_slot, E->ev_beg, E->ev_end, E->ev, E->front_beg, E->front_end,
               E->front_row, E->front_slot, E->map, E->nslot, E->rec_group, E->rec_node, E->rec_slot_adr,
               E->rec_slot, E->rec_rest_adr, E->rec_rest_slot, E->rec_rest_row, E->rec_off, E->rec_data,
               E->rec_g, E->node_off, E->node_data, E->Ia, E->U, E->Dinv, E->dpar, E->ppush, E->epush, E->ut,
               E->acc, E->s0, E->rho, E->Sf, E->own_coef, E->Kw, E->Ew, E->ew};
  for (size_t k = 0; k < sizeof p / sizeof p[0]; k++) free(p[k]);
  memset(E, 0, sizeof *E);
}

/* ------------------------------------------------------------ spatial helpers (d = 6 or 3) */

/* Force f (d) at a child's mass centre moved to its parent's, d = child − parent. */
static inline void force_shift_add(int dim, double *out, const double *f, const double *dp) {
  if (dim == 6) {
    out[0] += f[0] + dp[1] * f[5] - dp[2] * f[4];
    out[1] += f[1] + dp[2] * f[3] - dp[0] * f[5];
    out[2] += f[2] + dp[0] * f[4] - dp[1] * f[3];
    out[3] += f[3];
    out[4] += f[4];
    out[5] += f[5];
  } else {
    out[0] += f[0] + dp[0] * f[2] - dp[1] * f[1];
    out[1] += f[1];
    out[2] += f[2];
  }
}

/* Motion a (d) of a parent's mass centre carried to its child's: a_lin += α × d. */
static inline void motion_shift(int dim, double *out, const double *a, const double *dp) {
  if (dim == 6) {
    out[0] = a[0];
    out[1] = a[1];
    out[2] = a[2];
    out[3] = a[3] + a[1] * dp[2] - a[2] * dp[1];
    out[4] = a[4] + a[2] * dp[0] - a[0] * dp[2];
    out[5] = a[5] + a[0] * dp[1] - a[1] * dp[0];
  } else {
    out[0] = a[0];
    out[1] = a[1] - a[0] * dp[1];
    out[2] = a[2] + a[0] * dp[0];
  }
}

/* Node i's motion subspace (d x nu, column k at d k) at the factorisation. */
static const double *subspace(const ks_jelim *E, int i) { return E->Sf + E->s2 * i; }

/* Row k's coefficients on the body at its end `side`, as a d-vector force. */
static void row_coefficients(const ks_jelim *E, int k, int side, double *out) {
  const double *W = E->L->W + 12 * k + 6 * side;
  if (E->d == 6) {
    memcpy(out, W, 6 * sizeof(double));
    return;
  }
  const double *nn = E->T->pl.n, *e1 = E->T->pl.e1, *e2 = E->T->pl.e2;
  out[0] = W[0] * nn[0] + W[1] * nn[1] + W[2] * nn[2];
  out[1] = W[3] * e1[0] + W[4] * e1[1] + W[5] * e1[2];
  out[2] = W[3] * e2[0] + W[4] * e2[1] + W[5] * e2[2];
}

/* Ainv = pseudo-inverse of the symmetric positive semidefinite m x m block A
 * (m <= 6) on the rows Cholesky with symmetric pivoting keeps: a pivot at or
 * below KS_JELIM_DEPENDENT x s0 of its row ends the factorisation, the rows left
 * are dependent (zero rows and columns of Ainv). rho: each row's pivot over s0
 * (0 for the rows left). Returns the dependent rows. */
static int pivoted_inverse(const double *A, int m, const double *s0, double *Ainv, double *rho) {
  double Wk[36], sub[36], inv[36];
  int used[6] = {0}, perm[6], rank = 0;
  memcpy(Wk, A, sizeof(double) * (size_t)(m * m));
  for (int a = 0; a < m; a++) rho[a] = 0;
  for (int step = 0; step < m; step++) {
    int p = -1;
    for (int a = 0; a < m; a++)
      if (!used[a] && (p < 0 || Wk[a * m + a] > Wk[p * m + p])) p = a;
    double piv = Wk[p * m + p];
    rho[p] = s0[p] > 0 ? fmax(piv, 0) / s0[p] : 0;
    if (!(piv > KS_JELIM_DEPENDENT * s0[p]) || !isfinite(piv)) break;
    used[p] = 1;
    perm[rank++] = p;
    for (int a = 0; a < m; a++)
      for (int b = 0; b < m; b++)
        if (!used[a] && !used[b]) Wk[a * m + b] -= Wk[a * m + p] * Wk[p * m + b] / piv;
  }
  memset(Ainv, 0, sizeof(double) * (size_t)(m * m));
  for (int a = 0; a < rank; a++)
    for (int b = 0; b < rank; b++) sub[a * rank + b] = 0.5 * (A[perm[a] * m + perm[b]] + A[perm[b] * m + perm[a]]);
  if (rank && ks_jtree_spd_inverse(inv, sub, rank)) return m; /* not positive definite after all: drop the closure */
  for (int a = 0; a < rank; a++)
    for (int b = 0; b < rank; b++) Ainv[perm[a] * m + perm[b]] = inv[a * rank + b];
  return m - rank;
}

/* ------------------------------------------------------------ factorisation */

/* Eliminate record r at the node whose articulated inertia is IA (NULL: the
 * virtual root, which does not move): factor the closure's block, keep its
 * factors, update IA, the open rows' K and E, and clear its slots. */
static void eliminate(ks_jelim *E, int r, double *IA) {
  int d = E->d, wm = E->wmax;
  int g = E->rec_group[r];
  const int *G = E->rec_slot + E->rec_slot_adr[r], *R = E->rec_rest_slot + E->rec_rest_adr[r];
  int m = E->rec_slot_adr[r + 1] - E->rec_slot_adr[r], nr = E->rec_rest_adr[r + 1] - E->rec_rest_adr[r];
  double *Einv = E->rec_data + E->rec_off[r], *ER = Einv + m * m, *Kg = ER + (size_t)m * nr;
  double A[36], s0[6], X[6 * 64], rho[6], dmax = 0;
  for (int a = 0; a < m; a++) {
    s0[a] = E->s0[E->group_row[E->group_adr[g] + a]];
    for (int b = 0; b < m; b++) A[a * m + b] = E->Ew[G[a] * wm + G[b]];
    dmax = fmax(dmax, A[a * m + a]);
  }
  if (!(E->inertia > 0)) /* no mobilities in this metric: relative to the block */
    for (int a = 0; a < m; a++) s0[a] = dmax;
  E->ndependent += pivoted_inverse(A, m, s0, Einv, rho);
  for (int a = 0; a < m; a++) {
    int k = E->group_row[E->group_adr[g] + a];
    E->rho[k] = rho[a];
    E->rho_min = fmin(E->rho_min, rho[a]);
  }
  for (int a = 0; a < m; a++)
    for (int j = 0; j < nr; j++) ER[a * nr + j] = E->Ew[G[a] * wm + R[j]];
  if (IA) {
    double KE[36];
    for (int a = 0; a < m; a++) memcpy(Kg + 6 * a, E->Kw + 6 * G[a], 6 * sizeof(double));
    for (int a = 0; a < m; a++)
      for (int c = 0; c < d; c++) {
        double s = 0;
        for (int b = 0; b < m; b++) s += Kg[6 * b + c] * Einv[b * m + a];
        KE[6 * a + c] = s;
      }
    for (int c = 0; c < d; c++)
      for (int e = 0; e < d; e++) {
        double s = 0;
        for (int a = 0; a < m; a++) s += KE[6 * a + c] * Kg[6 * a + e];
        IA[d * c + e] += s;
      }
    for (int j = 0; j < nr; j++) {
      double *Kj = E->Kw + 6 * R[j];
      for (int a = 0; a < m; a++) {
        double x = ER[a * nr + j];
        for (int c = 0; c < d; c++) Kj[c] -= KE[6 * a + c] * x;
      }
    }
  }
  /* E_RR −= E_Rk E_kk⁻¹ E_kR, by blocks of 64 rest columns (X = E_kk⁻¹ E_kR) */
  for (int j0 = 0; j0 < nr; j0 += 64) {
    int nj = nr - j0 < 64 ? nr - j0 : 64;
    for (int a = 0; a < m; a++)
      for (int j = 0; j < nj; j++) {
        double s = 0;
        for (int b = 0; b < m; b++) s += Einv[a * m + b] * ER[b * nr + j0 + j];
        X[a * 64 + j] = s;
      }
    for (int i = 0; i < nr; i++) {
      double *Ei = E->Ew + R[i] * wm;
      for (int j = 0; j < nj; j++) {
        double s = 0;
        for (int a = 0; a < m; a++) s += ER[a * nr + i] * X[a * 64 + j];
        Ei[R[j0 + j]] -= s;
      }
    }
  }
  for (int a = 0; a < m; a++) { /* the slots are free again: zero, as a new row expects */
    memset(E->Kw + 6 * G[a], 0, 6 * sizeof(double));
    for (int b = 0; b < E->nslot[E->rec_node[r]]; b++) E->Ew[G[a] * wm + b] = E->Ew[b * wm + G[a]] = 0;
  }
}

/* Node i's spatial (or planar) inertia at its mass centre (d x d row-major). */
static void body_inertia(const ks_jelim *E, int i, double *IA) {
  if (E->d == 6) {
    ks_jtree_body_inertia(E->T, i, IA);
    if (E->inertia != 1)
      for (int a = 0; a < 36; a++) IA[a] *= E->inertia;
    return;
  }
  double mass = E->T->m->body_mass[E->T->node_body[i]];
  memset(IA, 0, 9 * sizeof(double));
  IA[0] = E->inertia * E->T->pl.Inn[i];
  IA[4] = IA[8] = E->inertia * mass;
}

/* joint_eliminate for a joint of one speed (the common case): scalar pivot. */
static int joint_eliminate_one(ks_jelim *E, int i, const double *IA) {
  int d = E->d, wm = E->wmax;
  int f0 = E->front_beg[i], w = E->front_end[i] - f0;
  const double *S = subspace(E, i);
  double *U = E->U + E->s2 * i, *Dinv = E->Dinv + E->s2 * i, *Ia = E->Ia + E->s2 * i;
  double *Kp = E->node_data + E->node_off[i], *Ep = Kp + 6 * (size_t)w, *SK = Ep + (size_t)w * w;
  double D = E->armature;
  for (int r = 0; r < d; r++) {
    double s = 0;
    for (int c = 0; c < d; c++) s += IA[d * r + c] * S[c];
    U[r] = s;
    D += S[r] * s;
  }
  if (!(D > 0) || !isfinite(D)) return KS_ERR_SINGULAR;
  double di = 1.0 / D;
  Dinv[0] = di;
  for (int r = 0; r < d; r++)
    for (int c = 0; c < d; c++) Ia[d * r + c] = IA[d * r + c] - U[r] * U[c] * di;
  for (int p = 0; p < w; p++) {
    const double *Kc = E->Kw + 6 * E->front_slot[f0 + p];
    double s = 0;
    for (int r = 0; r < d; r++) s += S[r] * Kc[r];
    SK[p] = s;
    for (int r = 0; r < d; r++) Kp[6 * p + r] = Kc[r] - U[r] * di * s;
  }
  for (int p = 0; p < w; p++) {
    const double *Er = E->Ew + (size_t)E->front_slot[f0 + p] * wm;
    for (int q = 0; q < w; q++) Ep[p * w + q] = Er[E->front_slot[f0 + q]] + SK[p] * di * SK[q];
  }
  return 0;
}

/* Node i's joint: U = IA S, D⁻¹, and what it pushes to its parent: IA − U D⁻¹ Uᵀ,
 * K − U D⁻¹ Sᵀ K, E + Kᵀ S D⁻¹ Sᵀ K over its frontier. 0 or KS_ERR_SINGULAR. */
static int joint_eliminate(ks_jelim *E, int i, const double *IA) {
  int d = E->d, nu = E->T->node_nu[i], wm = E->wmax;
  int f0 = E->front_beg[i], w = E->front_end[i] - f0;
  const double *S = subspace(E, i);
  double *U = E->U + E->s2 * i, *Dinv = E->Dinv + E->s2 * i, *Ia = E->Ia + E->s2 * i, D[36];
  double *Kp = E->node_data + E->node_off[i], *Ep = Kp + 6 * (size_t)w, *SK = Ep + (size_t)w * w;
  if (nu == 1) return joint_eliminate_one(E, i, IA);
  for (int k = 0; k < nu; k++)
    for (int r = 0; r < d; r++) {
      double s = 0;
      for (int c = 0; c < d; c++) s += IA[d * r + c] * S[d * k + c];
      U[d * k + r] = s;
    }
  for (int k = 0; k < nu; k++)
    for (int l = 0; l < nu; l++) {
      double s = 0;
      for (int r = 0; r < d; r++) s += S[d * k + r] * U[d * l + r];
      D[nu * k + l] = s;
    }
  for (int k = 0; k < nu; k++) {
    for (int l = 0; l < k; l++) D[nu * k + l] = D[nu * l + k] = 0.5 * (D[nu * k + l] + D[nu * l + k]);
    D[nu * k + k] += E->armature;
  }
  if (nu > 0 && ks_jtree_spd_inverse(Dinv, D, nu)) return KS_ERR_SINGULAR;
  double UD[36]; /* U D⁻¹ (d x nu, column l at d l) */
  for (int l = 0; l < nu; l++)
    for (int r = 0; r < d; r++) {
      double s = 0;
      for (int k = 0; k < nu; k++) s += U[d * k + r] * Dinv[nu * k + l];
      UD[d * l + r] = s;
    }
  for (int r = 0; r < d; r++)
    for (int c = 0; c < d; c++) {
      double s = 0;
      for (int l = 0; l < nu; l++) s += UD[d * l + r] * U[d * l + c];
      Ia[d * r + c] = IA[d * r + c] - s;
    }
  for (int p = 0; p < w; p++) {
    const double *Kc = E->Kw + 6 * E->front_slot[f0 + p];
    for (int k = 0; k < nu; k++) {
      double s = 0;
      for (int r = 0; r < d; r++) s += S[d * k + r] * Kc[r];
      SK[k * w + p] = s;
    }
    for (int r = 0; r < d; r++) {
      double s = 0;
      for (int l = 0; l < nu; l++) s += UD[d * l + r] * SK[l * w + p];
      Kp[6 * p + r] = Kc[r] - s;
    }
  }
  for (int p = 0; p < w; p++)
    for (int q = 0; q < w; q++) {
      double s = E->Ew[E->front_slot[f0 + p] * wm + E->front_slot[f0 + q]];
      for (int k = 0; k < nu; k++)
        for (int l = 0; l < nu; l++) s += SK[k * w + p] * Dinv[nu * k + l] * SK[l * w + q];
      Ep[p * w + q] = s;
    }
  return 0;
}

/* Factor: the sweep from the leaves in, then the virtual root. */
int ks_jelim_factor(ks_jelim *E) {
  ks_jtree *T = E->T;
  int n = E->n, wm = E->wmax;
  int d = E->d;
  if ((T->planar ? 3 : 6) != d) return KS_ERR_UNSUPPORTED; /* the tree changed mode after ks_jelim_init */
  E->ndependent = 0;
  E->rho_min = 1;
  if (E->inertia > 0) ks_jloops_free_mobility(E->L, E->s0); /* the identity metric has none */
  for (int k = 0; k < E->nc; k++) E->rho[k] = 1;
  for (int i = 0; i < n; i++) {
    int p = T->node_parent[i], nsub = d * T->node_nu[i];
    memcpy(E->Sf + E->s2 * i, d == 6 ? T->S + 36 * i : T->pl.S + 9 * i, sizeof(double) * (size_t)nsub);
    for (int a = 0; a < 3; a++) {
      double ri = d == 6 ? T->xr[3 * i + a] : (a < 2 ? T->pl.r[2 * i + a] : 0);
      double rp = p < 0 ? 0 : d == 6 ? T->xr[3 * p + a] : (a < 2 ? T->pl.r[2 * p + a] : 0);
      E->dpar[3 * i + a] = p < 0 ? 0 : ri - rp;
    }
  }
  for (int step = 0; step <= n; step++) {
    int i = step < n ? n - 1 - step : n, ns = E->nslot[i];
    double IA[36];
    memset(E->Kw, 0, sizeof(double) * 6 * (size_t)ns);
    for (int a = 0; a < ns; a++) memset(E->Ew + (size_t)a * wm, 0, sizeof(double) * (size_t)ns);
    if (i < n) body_inertia(E, i, IA);
    for (int a = E->own_beg[i]; a < E->own_end[i]; a++) {
      row_coefficients(E, E->own_row[a], E->own_side[a], E->own_coef + 6 * a);
      memcpy(E->Kw + 6 * E->own_slot[a], E->own_coef + 6 * a, 6 * sizeof(double));
    }
    for (int a = E->ev_beg[i]; a < E->ev_end[i]; a++) {
      int ev = E->ev[a];
      if (ev < 0) {
        eliminate(E, -1 - ev, i < n ? IA : NULL);
        continue;
      }
      int c = ev, f0 = E->front_beg[c], w = E->front_end[c] - f0;
      const double *Kp = E->node_data + E->node_off[c], *Ep = Kp + 6 * (size_t)w, *dp = E->dpar + 3 * c;
      if (i < n) {
        if (d == 6) ks_jtree_inertia_shift_add(IA, E->Ia + E->s2 * c, dp);
        else ks_jtree_planar_shift_add(IA, E->Ia + E->s2 * c, dp);
        for (int p = 0; p < w; p++) force_shift_add(d, E->Kw + 6 * E->map[f0 + p], Kp + 6 * p, dp);
      }
      for (int p = 0; p < w; p++) {
        double *Er = E->Ew + (size_t)E->map[f0 + p] * wm;
        for (int q = 0; q < w; q++) Er[E->map[f0 + q]] += Ep[p * w + q];
      }
    }
    if (i < n && joint_eliminate(E, i, IA)) return KS_ERR_SINGULAR;
  }
  E->nfactor++;
  return 0;
}

/* ------------------------------------------------------------ solve */

/* Solve: bias forces and row terms inward (replaying the program), then the
 * accelerations outward with the multipliers by back substitution. */
void ks_jelim_solve(ks_jelim *E, const double *tau, const double *c, double *x, double *lam) {
  ks_jtree *T = E->T;
  int n = E->n, d = E->d;
  for (int step = 0; step <= n; step++) {
    int i = step < n ? n - 1 - step : n;
    double p[6] = {0, 0, 0, 0, 0, 0};
    memset(E->ew, 0, sizeof(double) * (size_t)E->nslot[i]);
    for (int a = E->ev_beg[i]; a < E->ev_end[i]; a++) {
      int ev = E->ev[a];
      if (ev >= 0) {
        int f0 = E->front_beg[ev], w = E->front_end[ev] - f0;
        if (i < n) force_shift_add(d, p, E->ppush + 6 * ev, E->dpar + 3 * ev);
        for (int q = 0; q < w; q++) E->ew[E->map[f0 + q]] += E->epush[f0 + q];
        continue;
      }
      int r = -1 - ev, g = E->rec_group[r];
      const int *G = E->rec_slot + E->rec_slot_adr[r], *R = E->rec_rest_slot + E->rec_rest_adr[r];
      int m = E->rec_slot_adr[r + 1] - E->rec_slot_adr[r], nr = E->rec_rest_adr[r + 1] - E->rec_rest_adr[r];
      const double *Einv = E->rec_data + E->rec_off[r], *ER = Einv + m * m, *Kg = ER + (size_t)m * nr;
      double rhs[6], *gv = E->rec_g + E->group_adr[g];
      for (int a2 = 0; a2 < m; a2++) rhs[a2] = c[E->group_row[E->group_adr[g] + a2]] - E->ew[G[a2]];
      for (int a2 = 0; a2 < m; a2++) {
        double s = 0;
        for (int b = 0; b < m; b++) s += Einv[a2 * m + b] * rhs[b];
        gv[a2] = s;
      }
      if (i < n)
        for (int a2 = 0; a2 < m; a2++)
          for (int q = 0; q < d; q++) p[q] -= Kg[6 * a2 + q] * gv[a2];
      for (int j = 0; j < nr; j++) {
        double s = 0;
        for (int a2 = 0; a2 < m; a2++) s += ER[a2 * nr + j] * gv[a2];
        E->ew[R[j]] += s;
      }
      for (int a2 = 0; a2 < m; a2++) E->ew[G[a2]] = 0;
    }
    if (i == n) break;
    int nu = T->node_nu[i], o = T->node_uadr[i], f0 = E->front_beg[i], w = E->front_end[i] - f0;
    const double *S = subspace(E, i), *U = E->U + E->s2 * i, *Dinv = E->Dinv + E->s2 * i;
    const double *SK = E->node_data + E->node_off[i] + 6 * (size_t)w + (size_t)w * w;
    double y[6];
    for (int k = 0; k < nu; k++) {
      double s = tau[o + k];
      for (int q = 0; q < d; q++) s -= S[d * k + q] * p[q];
      E->ut[o + k] = s;
    }
    for (int k = 0; k < nu; k++) {
      double s = 0;
      for (int l = 0; l < nu; l++) s += Dinv[nu * k + l] * E->ut[o + l];
      y[k] = s;
    }
    double *pp = E->ppush + 6 * i;
    for (int q = 0; q < d; q++) {
      double s = p[q];
      for (int k = 0; k < nu; k++) s += U[d * k + q] * y[k];
      pp[q] = s;
    }
    for (int q = 0; q < w; q++) {
      double s = E->ew[E->front_slot[f0 + q]];
      for (int k = 0; k < nu; k++) s += SK[k * w + q] * y[k];
      E->epush[f0 + q] = s;
    }
  }
  /* outward: the virtual root's multipliers, then node by node */
  for (int step = -1; step < n; step++) {
    int i = step < 0 ? n : step;
    double *a = E->acc + 6 * (i < n ? i : 0);
    if (i < n) {
      int pi = T->node_parent[i], nu = T->node_nu[i], o = T->node_uadr[i], f0 = E->front_beg[i];
      int w = E->front_end[i] - f0;
      const double *S = subspace(E, i), *U = E->U + E->s2 * i, *Dinv = E->Dinv + E->s2 * i;
      const double *SK = E->node_data + E->node_off[i] + 6 * (size_t)w + (size_t)w * w;
      double y[6], xi[6];
      if (pi >= 0) motion_shift(d, a, E->acc + 6 * pi, E->dpar + 3 * i);
      else memset(a, 0, 6 * sizeof(double));
      for (int k = 0; k < nu; k++) {
        double s = E->ut[o + k];
        for (int q = 0; q < d; q++) s -= U[d * k + q] * a[q];
        for (int q = 0; q < w; q++) s += SK[k * w + q] * lam[E->front_row[f0 + q]];
        y[k] = s;
      }
      for (int k = 0; k < nu; k++) {
        double s = 0;
        for (int l = 0; l < nu; l++) s += Dinv[nu * k + l] * y[l];
        xi[k] = s;
      }
      for (int k = 0; k < nu; k++) {
        x[o + k] = xi[k];
        for (int q = 0; q < d; q++) a[q] += S[d * k + q] * xi[k];
      }
    }
    for (int e = E->ev_end[i] - 1; e >= E->ev_beg[i]; e--) {
      if (E->ev[e] >= 0) continue;
      int r = -1 - E->ev[e], g = E->rec_group[r];
      const int *Rrow = E->rec_rest_row + E->rec_rest_adr[r];
      int m = E->rec_slot_adr[r + 1] - E->rec_slot_adr[r], nr = E->rec_rest_adr[r + 1] - E->rec_rest_adr[r];
      const double *Einv = E->rec_data + E->rec_off[r], *ER = Einv + m * m, *Kg = ER + (size_t)m * nr;
      const double *gv = E->rec_g + E->group_adr[g];
      double t[6];
      for (int a2 = 0; a2 < m; a2++) {
        double s = 0;
        if (i < n)
          for (int q = 0; q < d; q++) s += Kg[6 * a2 + q] * a[q];
        for (int j = 0; j < nr; j++) s += ER[a2 * nr + j] * lam[Rrow[j]];
        t[a2] = s;
      }
      for (int a2 = 0; a2 < m; a2++) {
        double s = gv[a2];
        for (int b = 0; b < m; b++) s -= Einv[a2 * m + b] * t[b];
        lam[E->group_row[E->group_adr[g] + a2]] = s;
      }
    }
  }
  E->nsolve++;
}

/* The metric of the next factorisations (joint_elim.h). */
void ks_jelim_set_metric(ks_jelim *E, double inertia, double armature) {
  E->inertia = inertia;
  E->armature = armature;
}

/* J_c v: the bodies' motion for speeds v outward (the factorisation's
 * subspaces), each own row's coefficients on its body's motion. */
void ks_jelim_rows_times(ks_jelim *E, const double *v, double *out) {
  ks_jtree *T = E->T;
  int d = E->d;
  memset(out, 0, sizeof(double) * (size_t)E->nc);
  for (int i = 0; i < E->n; i++) {
    int pi = T->node_parent[i], nu = T->node_nu[i], o = T->node_uadr[i];
    double *a = E->acc + 6 * i;
    const double *S = subspace(E, i);
    if (pi >= 0) motion_shift(d, a, E->acc + 6 * pi, E->dpar + 3 * i);
    else memset(a, 0, 6 * sizeof(double));
    for (int k = 0; k < nu; k++)
      for (int q = 0; q < d; q++) a[q] += S[d * k + q] * v[o + k];
    for (int e = E->own_beg[i]; e < E->own_end[i]; e++) {
      const double *w = E->own_coef + 6 * e;
      double s = 0;
      for (int q = 0; q < d; q++) s += w[q] * a[q];
      out[E->own_row[e]] += s;
    }
  }
}
