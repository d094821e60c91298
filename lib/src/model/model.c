/* Compiling a scene into a model: sizes, flat arrays, topology, rows, ranks
 * and the consistent initial state. */
#include "kanesim/model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/assembly.h"
#include "model/joint_rows.h"
#include "scene/scene_check.h"
#include "base/spatial.h"
#include "model/structure.h"
#include "model/topology.h"

/* "fx".."mz" */
const char *ks_comp_name(int comp) {
  static const char *names[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
  return comp >= 0 && comp < 6 ? names[comp] : "?";
}

/* Allocate n elements of size sz, zeroed; counts failures in *fail. */
static void *zalloc(size_t n, size_t sz, int *fail) {
  void *p = calloc(n ? n : 1, sz);
  if (!p) *fail = 1;
  return p;
}

/* Free a model and set the pointer to NULL. */
void ks_model_free(ks_model **pm) {
  if (!pm || !*pm) return;
  ks_model *m = *pm;
  void *arrays[] = {m->body_mass, m->body_inertia, m->body_invinertia, m->body_particle,
                    m->body_qadr, m->body_vadr, m->body_quatrow, m->body_tree_joint,
                    m->body_tree_parent, m->tree_order, m->joint_type, m->joint_parent,
                    m->joint_child, m->joint_ppos, m->joint_prot, m->joint_cpos, m->joint_crot,
                    m->joint_length, m->joint_rowadr, m->joint_nrow, m->joint_in_tree,
                    m->joint_reversed, m->joint_block, m->joint_nq, m->joint_nu, m->row_joint,
                    m->row_kind, m->row_axis, m->row_comp, m->row_active, m->active_row,
                    m->block_rowadr, m->block_rows, m->block_rank, m->force_type, m->force_joint,
                    m->force_value, m->force_body, m->force_point, m->force_spring, m->q0, m->v0};
  for (size_t i = 0; i < sizeof arrays / sizeof arrays[0]; i++) free(arrays[i]);
  free(m);
  *pm = NULL;
}

/* Inverse of a symmetric positive definite 3x3 matrix. */
static void inverse3(double inv[9], const double A[9]) {
  double c0 = A[4] * A[8] - A[5] * A[7], c1 = A[5] * A[6] - A[3] * A[8], c2 = A[3] * A[7] - A[4] * A[6];
  double det = A[0] * c0 + A[1] * c1 + A[2] * c2;
  inv[0] = c0 / det; inv[3] = c1 / det; inv[6] = c2 / det;
  inv[1] = (A[2] * A[7] - A[1] * A[8]) / det;
  inv[4] = (A[0] * A[8] - A[2] * A[6]) / det;
  inv[7] = (A[1] * A[6] - A[0] * A[7]) / det;
  inv[2] = (A[1] * A[5] - A[2] * A[4]) / det;
  inv[5] = (A[2] * A[3] - A[0] * A[5]) / det;
  inv[8] = (A[0] * A[4] - A[1] * A[3]) / det;
}

/* Copy bodies, joints and forces from the scene into flat arrays. */
static int copy_scene(ks_model *m, const ks_scene *s) {
  int fail = 0;
  int nb = s->nbody, nj = s->njoint, nf = s->nforce;
  m->body_mass = zalloc(nb, sizeof(double), &fail);
  m->body_inertia = zalloc(9 * (size_t)nb, sizeof(double), &fail);
  m->body_invinertia = zalloc(9 * (size_t)nb, sizeof(double), &fail);
  m->body_particle = zalloc(nb, sizeof(int), &fail);
  m->body_qadr = zalloc(nb, sizeof(int), &fail);
  m->body_vadr = zalloc(nb, sizeof(int), &fail);
  m->body_quatrow = zalloc(nb, sizeof(int), &fail);
  m->body_tree_joint = zalloc(nb, sizeof(int), &fail);
  m->body_tree_parent = zalloc(nb, sizeof(int), &fail);
  m->tree_order = zalloc(nb, sizeof(int), &fail);
  m->joint_type = zalloc(nj, sizeof(int), &fail);
  m->joint_parent = zalloc(nj, sizeof(int), &fail);
  m->joint_child = zalloc(nj, sizeof(int), &fail);
  m->joint_ppos = zalloc(3 * (size_t)nj, sizeof(double), &fail);
  m->joint_prot = zalloc(9 * (size_t)nj, sizeof(double), &fail);
  m->joint_cpos = zalloc(3 * (size_t)nj, sizeof(double), &fail);
  m->joint_crot = zalloc(9 * (size_t)nj, sizeof(double), &fail);
  m->joint_length = zalloc(nj, sizeof(double), &fail);
  m->joint_rowadr = zalloc(nj, sizeof(int), &fail);
  m->joint_nrow = zalloc(nj, sizeof(int), &fail);
  m->joint_in_tree = zalloc(nj, sizeof(int), &fail);
  m->joint_reversed = zalloc(nj, sizeof(int), &fail);
  m->joint_block = zalloc(nj, sizeof(int), &fail);
  m->joint_nq = zalloc(nj, sizeof(int), &fail);
  m->joint_nu = zalloc(nj, sizeof(int), &fail);
  m->force_type = zalloc(nf, sizeof(int), &fail);
  m->force_joint = zalloc(nf, sizeof(int), &fail);
  m->force_value = zalloc(nf, sizeof(double), &fail);
  m->force_body = zalloc(2 * (size_t)nf, sizeof(int), &fail);
  m->force_point = zalloc(6 * (size_t)nf, sizeof(double), &fail);
  m->force_spring = zalloc(3 * (size_t)nf, sizeof(double), &fail);
  if (fail) return KS_ERR_MEMORY;

  int nq = 0, nv = 0, nquat = 0;
  for (int b = 0; b < nb; b++) {
    const ks_scene_body *sb = &s->bodies[b];
    m->body_mass[b] = sb->mass;
    m->body_particle[b] = sb->is_particle;
    const double *I = sb->inertia;
    double T[9] = {I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2]};
    memcpy(m->body_inertia + 9 * b, T, sizeof T);
    if (!sb->is_particle) inverse3(m->body_invinertia + 9 * b, T);
    m->body_qadr[b] = nq;
    m->body_vadr[b] = nv;
    m->body_quatrow[b] = sb->is_particle ? -1 : nquat++;
    nq += sb->is_particle ? 3 : 7;
    nv += sb->is_particle ? 3 : 6;
  }
  m->nq = nq;
  m->nv = nv;
  m->nquat = nquat;
  int nrow = 0;
  for (int j = 0; j < nj; j++) {
    const ks_scene_joint *sj = &s->joints[j];
    m->joint_type[j] = sj->type;
    m->joint_parent[j] = sj->parent;
    m->joint_child[j] = sj->child;
    memcpy(m->joint_ppos + 3 * j, sj->parent_pos, 3 * sizeof(double));
    memcpy(m->joint_cpos + 3 * j, sj->child_pos, 3 * sizeof(double));
    ks_quat_to_mat(m->joint_prot + 9 * j, sj->parent_rot);
    ks_quat_to_mat(m->joint_crot + 9 * j, sj->child_rot);
    m->joint_length[j] = sj->has_length ? sj->length : -1;
    m->joint_nq[j] = sj->nq;
    m->joint_nu[j] = sj->nu;
    m->joint_rowadr[j] = nrow;
    m->joint_nrow[j] = ks_joint_type_ncon(sj->type);
    nrow += m->joint_nrow[j];
  }
  m->nrow = nrow;
  m->row_joint = zalloc(nrow, sizeof(int), &fail);
  m->row_kind = zalloc(nrow, sizeof(int), &fail);
  m->row_axis = zalloc(2 * (size_t)nrow, sizeof(int), &fail);
  m->row_comp = zalloc(nrow, sizeof(int), &fail);
  m->row_active = zalloc(nrow, sizeof(int), &fail);
  m->active_row = zalloc(nrow, sizeof(int), &fail);
  if (fail) return KS_ERR_MEMORY;
  for (int j = 0; j < nj; j++) {
    int kind[6], ax[6][2], comp[6], o = m->joint_rowadr[j];
    ks_joint_row_layout(m->joint_type[j], kind, ax, comp);
    for (int k = 0; k < m->joint_nrow[j]; k++) {
      m->row_joint[o + k] = j;
      m->row_kind[o + k] = kind[k];
      m->row_axis[2 * (o + k)] = ax[k][0];
      m->row_axis[2 * (o + k) + 1] = ax[k][1];
      m->row_comp[o + k] = comp[k];
    }
  }
  for (int k = 0; k < nf; k++) {
    const ks_scene_force *sf = &s->forces[k];
    m->force_type[k] = sf->type;
    m->force_joint[k] = sf->joint;
    m->force_value[k] = sf->value;
    m->force_body[2 * k] = sf->body1;
    m->force_body[2 * k + 1] = sf->body2;
    memcpy(m->force_point + 6 * k, sf->point1, 3 * sizeof(double));
    memcpy(m->force_point + 6 * k + 3, sf->point2, 3 * sizeof(double));
    m->force_spring[3 * k] = sf->stiffness;
    m->force_spring[3 * k + 1] = sf->damping;
    m->force_spring[3 * k + 2] = sf->has_rest_length ? sf->rest_length : -1;
  }
  return 0;
}

/* Rows of every loop block, tree joints first (CSR into block_rows). */
static int collect_block_rows(ks_model *m) {
  int fail = 0;
  m->block_rowadr = zalloc((size_t)m->nblock + 1, sizeof(int), &fail);
  m->block_rows = zalloc((size_t)m->nrow, sizeof(int), &fail);
  m->block_rank = zalloc((size_t)m->nblock, sizeof(int), &fail);
  if (fail) return KS_ERR_MEMORY;
  for (int j = 0; j < m->njoint; j++)
    if (m->joint_block[j] >= 0) m->block_rowadr[m->joint_block[j] + 1] += m->joint_nrow[j];
  for (int k = 0; k < m->nblock; k++) m->block_rowadr[k + 1] += m->block_rowadr[k];
  int *fill = zalloc((size_t)m->nblock, sizeof(int), &fail);
  if (fail) return KS_ERR_MEMORY;
  for (int pass = 1; pass >= 0; pass--) /* tree joints first, closures after */
    for (int j = 0; j < m->njoint; j++) {
      int k = m->joint_block[j];
      if (k < 0 || m->joint_in_tree[j] != pass) continue;
      for (int r = 0; r < m->joint_nrow[j]; r++)
        m->block_rows[m->block_rowadr[k] + fill[k]++] = m->joint_rowadr[j] + r;
    }
  free(fill);
  return 0;
}

/* Compile a validated scene into a model. */
int ks_model_compile(const ks_scene *s, ks_model **out, ks_error *err) {
  *out = NULL;
  /* the loader ran this already; scenes built in memory (ks_gen_chain_scene) get it here */
  int rc = ks_scene_check_numbers(s, NULL, NULL, err);
  if (rc) return rc;
  ks_model *m = calloc(1, sizeof *m);
  if (!m) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  m->scene = s;
  m->nbody = s->nbody;
  m->njoint = s->njoint;
  m->nforce = s->nforce;
  memcpy(m->gravity, s->gravity, sizeof m->gravity);
  rc = copy_scene(m, s);
  if (rc) {
    ks_model_free(&m);
    return ks_error_set(err, rc, "out of memory compiling the model");
  }
  m->length_scale = ks_scene_length_scale(s);
  rc = ks_topology_build(m, err);
  if (!rc && collect_block_rows(m)) rc = ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  if (!rc) rc = ks_assemble_initial_state(m, err);
  if (rc) {
    ks_model_free(&m);
    return rc;
  }
  ks_model_record_structure(m);
  *out = m;
  return 0;
}
