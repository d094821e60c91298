/* Spanning tree (of small elimination width) and loop blocks of the body-joint graph. */
#include "model/topology.h"

#include <stdlib.h>
#include <string.h>

#include "model/tree_width.h"

/* Adjacency of the graph: vertex 0 is the ground, vertex b+1 body b. */
typedef struct {
  int nv;
  int *adr;  /* (nv+1) */
  int *nbr;  /* (2 njoint) neighbour vertex */
  int *edge; /* (2 njoint) joint index */
} graph;

/* Build the adjacency lists of all joints. */
static int graph_build(const ks_model *m, graph *g) {
  g->nv = m->nbody + 1;
  g->adr = calloc((size_t)g->nv + 1, sizeof(int));
  g->nbr = malloc(sizeof(int) * (size_t)(2 * m->njoint + 1));
  g->edge = malloc(sizeof(int) * (size_t)(2 * m->njoint + 1));
  int *fill = calloc((size_t)g->nv, sizeof(int));
  if (!g->adr || !g->nbr || !g->edge || !fill) {
    free(fill);
    return KS_ERR_MEMORY;
  }
  for (int j = 0; j < m->njoint; j++) {
    g->adr[m->joint_parent[j] + 2]++;
    g->adr[m->joint_child[j] + 2]++;
  }
  for (int v = 0; v < g->nv; v++) g->adr[v + 1] += g->adr[v];
  for (int j = 0; j < m->njoint; j++) {
    int a = m->joint_parent[j] + 1, b = m->joint_child[j] + 1;
    int ka = g->adr[a] + fill[a]++, kb = g->adr[b] + fill[b]++;
    g->nbr[ka] = b; g->edge[ka] = j;
    g->nbr[kb] = a; g->edge[kb] = j;
  }
  free(fill);
  return 0;
}

/* Free the adjacency lists. */
static void graph_free(graph *g) {
  free(g->adr);
  free(g->nbr);
  free(g->edge);
}

/* The next ground edge (from *cursor in the ground's adjacency) to a body not
 * yet seen, over a joint that may be in the tree: its slot, or -1. */
static int next_ground_edge(const ks_model *m, const graph *g, const char *seen, int *cursor) {
  for (; *cursor < g->adr[1]; (*cursor)++)
    if (!seen[g->nbr[*cursor]] && m->joint_type[g->edge[*cursor]] != KS_JOINT_DISTANCE) return (*cursor)++;
  return -1;
}

/* Breadth-first spanning forest from the ground, then from each body left.
 * ground_all: the ground expands all its edges at once (the default tree);
 * else one (its lowest-index joint to an unseen body), and the next one only
 * when the queue empties with bodies still unreached (the candidate tree). */
static int spanning_tree(ks_model *m, const graph *g, int ground_all) {
  int *queue = malloc(sizeof(int) * (size_t)g->nv);
  char *seen = calloc((size_t)g->nv, 1);
  if (!queue || !seen) {
    free(queue);
    free(seen);
    return KS_ERR_MEMORY;
  }
  for (int b = 0; b < m->nbody; b++) {
    m->body_tree_joint[b] = -1;
    m->body_tree_parent[b] = -2;
  }
  for (int j = 0; j < m->njoint; j++) {
    m->joint_in_tree[j] = 0;
    m->joint_reversed[j] = 0;
  }
  int norder = 0, ground_cursor = g->adr[0];
  m->ntree = 0;
  for (int root = 0; root < g->nv; root++) {
    if (seen[root]) continue;
    int head = 0, tail = 0;
    queue[tail++] = root;
    seen[root] = 1;
    if (root > 0) m->tree_order[norder++] = root - 1; /* a floating root: placed by its given state */
    for (;;) {
      int v, kbeg, kend;
      if (head < tail) {
        v = queue[head++];
        kbeg = g->adr[v];
        kend = g->adr[v + 1];
        if (v == 0 && !ground_all) { /* the lazy ground's turn: its first edge only */
          kbeg = next_ground_edge(m, g, seen, &ground_cursor);
          if (kbeg < 0) continue;
          kend = kbeg + 1;
        }
      } else { /* the queue has run dry: the lazy ground adds its next edge to an unreached body */
        kbeg = root == 0 && !ground_all ? next_ground_edge(m, g, seen, &ground_cursor) : -1;
        if (kbeg < 0) break;
        v = 0;
        kend = kbeg + 1;
      }
      for (int k = kbeg; k < kend; k++) {
        int w = g->nbr[k], j = g->edge[k];
        if (seen[w] || m->joint_type[j] == KS_JOINT_DISTANCE) continue;
        seen[w] = 1;
        queue[tail++] = w;
        m->joint_in_tree[j] = 1;
        m->joint_reversed[j] = (m->joint_child[j] + 1 == v);
        m->body_tree_joint[w - 1] = j;
        m->body_tree_parent[w - 1] = v - 1;
        m->tree_order[norder++] = w - 1;
        if (root == 0) m->ntree++;
      }
    }
  }
  free(queue);
  free(seen);
  return 0;
}

/* Biconnected components (iterative Tarjan with an edge stack); components
 * with two or more joints are loop blocks. */
static int loop_blocks(ks_model *m, const graph *g) {
  int nv = g->nv, nj = m->njoint;
  int *disc = malloc(sizeof(int) * (size_t)nv), *low = malloc(sizeof(int) * (size_t)nv);
  int *it = malloc(sizeof(int) * (size_t)nv), *pedge = malloc(sizeof(int) * (size_t)nv);
  int *vstack = malloc(sizeof(int) * (size_t)nv), *estack = malloc(sizeof(int) * (size_t)(nj + 1));
  if (!disc || !low || !it || !pedge || !vstack || !estack) {
    free(disc); free(low); free(it); free(pedge); free(vstack); free(estack);
    return KS_ERR_MEMORY;
  }
  for (int v = 0; v < nv; v++) {
    disc[v] = -1;
    it[v] = g->adr[v];
    pedge[v] = -1;
  }
  for (int j = 0; j < nj; j++) m->joint_block[j] = -1;
  int time = 0, nblock = 0, ne = 0;
  for (int s = 0; s < nv; s++) {
    if (disc[s] >= 0) continue;
    int nvs = 0;
    vstack[nvs++] = s;
    disc[s] = low[s] = time++;
    while (nvs > 0) {
      int v = vstack[nvs - 1];
      if (it[v] < g->adr[v + 1]) {
        int k = it[v]++;
        int w = g->nbr[k], e = g->edge[k];
        if (e == pedge[v]) continue;
        if (disc[w] < 0) {
          estack[ne++] = e;
          pedge[w] = e;
          disc[w] = low[w] = time++;
          vstack[nvs++] = w;
        } else if (disc[w] < disc[v]) {
          estack[ne++] = e;
          if (disc[w] < low[v]) low[v] = disc[w];
        }
      } else {
        nvs--;
        if (nvs == 0) break;
        int u = vstack[nvs - 1];
        if (low[v] < low[u]) low[u] = low[v];
        if (low[v] >= disc[u]) {
          int start = ne;
          while (start > 0 && estack[start - 1] != pedge[v]) start--;
          start--; /* include the tree edge into v */
          if (ne - start >= 2) {
            for (int k = start; k < ne; k++) m->joint_block[estack[k]] = nblock;
            nblock++;
          }
          ne = start;
        }
      }
    }
  }
  m->nblock = nblock;
  free(disc); free(low); free(it); free(pedge); free(vstack); free(estack);
  return 0;
}

/* The breadth-first tree's width (rows) up to which it is kept without trying
 * the candidate (every scene of apps/scenes and tests/scenes keeps its tree:
 * test_tree_width). */
#define KEEP_TREE_WIDTH 8

/* The spanning tree: breadth-first from the ground, or, when its elimination
 * width exceeds KEEP_TREE_WIDTH rows and the lazy-ground tree's is smaller,
 * that one (the loop elimination's cost grows with the cube of the width). */
static int choose_tree(ks_model *m, const graph *g) {
  int rc = spanning_tree(m, g, 1);
  if (!rc) rc = ks_tree_width(m, &m->tree_width);
  if (rc || m->tree_width <= KEEP_TREE_WIDTH) return rc;
  int bfs_width = m->tree_width;
  rc = spanning_tree(m, g, 0);
  if (!rc) rc = ks_tree_width(m, &m->tree_width);
  if (rc || m->tree_width < bfs_width) return rc;
  m->tree_width = bfs_width;
  return spanning_tree(m, g, 1); /* the default again: rebuilt, as cheap as a copy */
}

/* Spanning tree, loop closures and loop blocks. */
int ks_topology_build(ks_model *m, ks_error *err) {
  graph g;
  memset(&g, 0, sizeof g);
  int rc = graph_build(m, &g);
  if (!rc) rc = choose_tree(m, &g);
  if (!rc) rc = loop_blocks(m, &g);
  graph_free(&g);
  if (rc) return ks_error_set(err, rc, "out of memory building the topology");
  return 0;
}
