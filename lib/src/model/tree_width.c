/* Elimination width of the spanning forest (tree_width.h).
 *
 * Vertex 0 is the virtual root (the ground), vertex b+1 body b. With the
 * children of every vertex in tree_order, the preorder numbers tin make each
 * subtree the interval [tin, tout). A closure between u and v is counted
 * once at each end (where the live sets start) and once at the node where its
 * ends meet: their lowest common ancestor l, at the step of the later of the
 * two children of l that hold its ends (l itself is step 0). There it is in
 * both the live set and the child's frontier (counted once), then it leaves.
 * So at a node, with `cross` the closure rows that meet at the step of child c:
 *   before = live + frontier(c) - cross,  live = before - cross.
 * The child of l towards an end is found with one jump pointer per vertex
 * (Myers' skew-binary ancestors): O(log depth) a closure. */
#include "model/tree_width.h"

#include <stdlib.h>

/* Work arrays, one entry a vertex (nbody + 1), with two to spare for the CSR kid_adr. */
typedef struct {
  int *par;     /* parent vertex (0 for the roots and for vertex 0 itself) */
  int *kid_adr; /* CSR into kids */
  int *kids;    /* children in tree_order */
  int *tin;     /* preorder number */
  int *tout;    /* one past the last preorder number of the subtree */
  int *depth;
  int *jump;    /* an ancestor, skew-binary distances up */
  int *start;   /* closure rows ending at the vertex; then its frontier */
  int *cross;   /* closure rows meeting at this vertex's step of its parent */
} sweep;

/* 1 when vertex y lies in the subtree of x. */
static int contains(const sweep *s, int x, int y) { return s->tin[x] <= s->tin[y] && s->tin[y] < s->tout[x]; }

/* The highest ancestor of a (a itself possible) whose subtree leaves out b;
 * a's subtree must leave out b. */
static int highest_apart(const sweep *s, int a, int b) {
  while (!contains(s, s->par[a], b)) a = contains(s, s->jump[a], b) ? s->par[a] : s->jump[a];
  return a;
}

/* Parents, children in tree_order, preorder intervals, depths and jump pointers. */
static void build_forest(const ks_model *m, sweep *s) {
  int nb = m->nbody;
  s->par[0] = 0;
  for (int b = 0; b < nb; b++) s->par[b + 1] = m->body_tree_parent[b] >= 0 ? m->body_tree_parent[b] + 1 : 0;
  for (int k = 0; k < nb; k++) s->kid_adr[s->par[m->tree_order[k] + 1] + 2]++;
  for (int v = 0; v <= nb; v++) s->kid_adr[v + 1] += s->kid_adr[v];
  for (int k = 0; k < nb; k++) { /* kid_adr[v + 1] counts the kids of v placed so far */
    int v = m->tree_order[k] + 1;
    s->kids[s->kid_adr[s->par[v] + 1]++] = v;
  }
  for (int v = 0; v <= nb; v++) s->tout[v] = 1; /* subtree sizes first */
  for (int k = nb - 1; k >= 0; k--) s->tout[s->par[m->tree_order[k] + 1]] += s->tout[m->tree_order[k] + 1];
  s->tin[0] = 0;
  s->tout[0] = nb + 1;
  s->depth[0] = 0;
  s->jump[0] = 0;
  for (int k = -1; k < nb; k++) { /* vertex 0, then tree_order: a parent before its children */
    int v = k < 0 ? 0 : m->tree_order[k] + 1, next = s->tin[v] + 1;
    for (int i = s->kid_adr[v]; i < s->kid_adr[v + 1]; i++) {
      int c = s->kids[i], p = v, jp = s->jump[p];
      s->tin[c] = next;
      next += s->tout[c];
      s->tout[c] = s->tin[c] + s->tout[c];
      s->depth[c] = s->depth[p] + 1;
      s->jump[c] = s->depth[p] - s->depth[jp] == s->depth[jp] - s->depth[s->jump[jp]] ? s->jump[jp] : p;
    }
  }
}

/* Rows of every closure at its two ends and at the step where its ends meet. */
static void place_closures(const ks_model *m, sweep *s) {
  for (int j = 0; j < m->njoint; j++) {
    int w = m->joint_nrow[j];
    if (m->joint_in_tree[j] || w == 0) continue;
    int u = m->joint_parent[j] + 1, v = m->joint_child[j] + 1;
    s->start[u] += w;
    s->start[v] += w;
    int step; /* the child of the common ancestor at whose merge the closure's ends meet */
    if (contains(s, u, v)) {
      step = highest_apart(s, v, u);
    } else if (contains(s, v, u)) {
      step = highest_apart(s, u, v);
    } else {
      int cu = highest_apart(s, u, v), cv = highest_apart(s, v, u);
      step = s->tin[cu] > s->tin[cv] ? cu : cv;
    }
    s->cross[step] += w;
  }
}

/* The largest live set of the tip-to-base sweep (frontiers into start). */
static int sweep_width(const ks_model *m, sweep *s) {
  int width = 0;
  for (int k = m->nbody - 1; k >= -1; k--) { /* reverse tree_order, then the virtual root */
    int v = k < 0 ? 0 : m->tree_order[k] + 1, live = s->start[v];
    if (live > width) width = live;
    for (int i = s->kid_adr[v]; i < s->kid_adr[v + 1]; i++) {
      int c = s->kids[i], before = live + s->start[c] - s->cross[c];
      if (before > width) width = before;
      live = before - s->cross[c];
    }
    s->start[v] = live;
  }
  return width;
}

/* Width of the tree in m, closures weighted by their rows. */
int ks_tree_width(const ks_model *m, int *width) {
  size_t nv = (size_t)m->nbody + 1;
  sweep s;
  int **arrays[] = {&s.par, &s.kid_adr, &s.kids, &s.tin, &s.tout, &s.depth, &s.jump, &s.start, &s.cross};
  int fail = 0;
  for (size_t i = 0; i < sizeof arrays / sizeof arrays[0]; i++) {
    *arrays[i] = calloc(nv + 2, sizeof(int));
    fail |= !*arrays[i];
  }
  if (!fail) {
    build_forest(m, &s);
    place_closures(m, &s);
    *width = sweep_width(m, &s);
  }
  for (size_t i = 0; i < sizeof arrays / sizeof arrays[0]; i++) free(*arrays[i]);
  return fail ? KS_ERR_MEMORY : 0;
}
