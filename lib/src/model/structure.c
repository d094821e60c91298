/* Structural facts of a compiled model (structure.h). */
#include "model/structure.h"

#include <stdio.h>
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
