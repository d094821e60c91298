/* Structural facts of a compiled model (structure.h). */
#include "model/structure.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/planar.h"

/* A closure row. */
int ks_model_closure_row(const ks_model *m, int r) {
  return m->row_active[r] >= 0 && !m->joint_in_tree[m->row_joint[r]];
}

/* Whether the joint-coordinate engine with the closures eliminated
 * (formulation reduced) can simulate m: the joint path without the dense cap. */
int ks_model_reduced_path(const ks_model *m, char *why, size_t nwhy) {
  const ks_scene *sc = m->scene;
  why[0] = 0;
  if (m->nbody < 1) {
    snprintf(why, nwhy, "scene has no bodies");
    return 0;
  }
  for (int b = 0; b < m->nbody; b++)
    if (m->body_particle[b] && m->body_tree_joint[b] >= 0) {
      snprintf(why, nwhy, "body '%s' is a particle placed by tree joint '%s' (its rotations would carry no inertia)",
               sc->bodies[b].name, sc->joints[m->body_tree_joint[b]].name);
      return 0;
    }
  return 1;
}

/* Whether the joint-coordinate engine can simulate m with its dense closure rows; why not into why. */
static int joint_path(const ks_model *m, char *why, size_t nwhy) {
  if (!ks_model_reduced_path(m, why, nwhy)) return 0;
  int nc = m->nclosure_row;
  if ((double)nc * m->nv > KS_JOINT_MAX_DENSE) {
    snprintf(why, nwhy, "%d loop-closure rows: the dense %d x %d closure Jacobian is too large (cap %.0e entries)", nc,
             nc, m->nv, KS_JOINT_MAX_DENSE);
    return 0;
  }
  return 1;
}

/* Record. */
void ks_model_record_structure(ks_model *m) {
  m->nclosure_row = 0;
  for (int r = 0; r < m->nrow; r++) m->nclosure_row += ks_model_closure_row(m, r);
  ks_plane pl;
  memset(&pl, 0, sizeof pl);
  m->planar = ks_planar_detect(m, &pl, m->planar_why, (int)sizeof m->planar_why);
  if (m->planar) {
    memcpy(m->plane, pl.n, sizeof pl.n);
    memcpy(m->plane + 3, pl.e1, sizeof pl.e1);
    memcpy(m->plane + 6, pl.e2, sizeof pl.e2);
  }
  m->joint_path = joint_path(m, m->joint_path_why, sizeof m->joint_path_why);
}

/* The lowest common ancestor of bodies a and b (−1: the ground) in the
 * spanning tree, by depths (dep) and tree parents. */
static int tree_lca(const ks_model *m, const int *dep, int a, int b) {
  while (a >= 0 && b >= 0 && a != b) {
    if (dep[a] >= dep[b]) a = m->body_tree_parent[a];
    else b = m->body_tree_parent[b];
  }
  return a == b ? a : -1;
}

/* Rows of joints joint[0..n) in the order the loop elimination takes them
 * (joint_elim.h): a tree joint's rows at the body it places, leaves first
 * (reverse tree_order: deeper bodies before shallower ones), each closure's
 * just before the rows of the tree joint of its lowest common ancestor, so
 * after every tree row of that ancestor's subtree; the ground's closures last.
 * Keys 2 (nbody − 1 − pos) + 1 for a tree joint, 2 (nbody − 1 − pos) for a
 * closure; a stable counting sort. malloc'd order, NULL when out of memory. */
int *ks_tree_row_order(const ks_model *m, const int *joint, int n) {
  int nb = m->nbody;
  int *order = malloc(sizeof(int) * (size_t)(n + 1)), *pos = malloc(sizeof(int) * (size_t)(nb + 1));
  int *dep = malloc(sizeof(int) * (size_t)(nb + 1)), *key = malloc(sizeof(int) * (size_t)(n + 1));
  int *cnt = calloc(2 * (size_t)nb + 3, sizeof(int));
  if (!order || !pos || !dep || !key || !cnt) {
    free(order); free(pos); free(dep); free(key); free(cnt);
    return NULL;
  }
  for (int k = 0; k < nb; k++) {
    int b = m->tree_order[k], p = m->body_tree_parent[b];
    pos[b] = k;
    dep[b] = p >= 0 ? dep[p] + 1 : 0; /* tree_order: a parent before its children */
  }
  for (int i = 0; i < n; i++) {
    int j = joint[i];
    if (m->joint_in_tree[j]) {
      int b = m->joint_reversed[j] ? m->joint_parent[j] : m->joint_child[j];
      key[i] = 2 * (nb - 1 - pos[b]) + 1;
    } else {
      int l = tree_lca(m, dep, m->joint_parent[j], m->joint_child[j]);
      key[i] = l >= 0 ? 2 * (nb - 1 - pos[l]) : 2 * nb;
    }
  }
  for (int i = 0; i < n; i++) cnt[key[i] + 1]++;
  for (int k = 0; k <= 2 * nb; k++) cnt[k + 1] += cnt[k];
  for (int i = 0; i < n; i++) order[cnt[key[i]]++] = i;
  free(pos); free(dep); free(key); free(cnt);
  return order;
}
