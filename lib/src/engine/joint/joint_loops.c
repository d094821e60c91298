/* Loop-closure rows on the tree coordinates: values, velocities, loads and the
 * dense Jacobian J_c, from the maximal path's row primitives (joint_rows.c). */
#include "engine/joint/joint_loops.h"

#include <stdlib.h>
#include <string.h>

#include "model/joint_load.h"
#include "model/joint_rows.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "model/structure.h"
#include "base/spatial.h"

/* Number of active closure rows (the compile's record). */
int ks_jloops_count(const ks_model *m) { return m->nclosure_row; }

/* Set up the row list, the bodies they touch and the workspaces (the dense J_c when dense). */
static int jloops_setup(ks_jloops *L, ks_jtree *T, int dense) {
  const ks_model *m = T->m;
  memset(L, 0, sizeof *L);
  L->m = m;
  L->T = T;
  L->nc = ks_jloops_count(m);
  size_t nc = (size_t)L->nc + 1, nb = (size_t)m->nbody + 1;
  L->row = malloc(sizeof(int) * nc);
  L->cbody = malloc(sizeof(int) * nb);
  L->xpos = calloc(3 * nb, sizeof(double));
  L->xmat = calloc(9 * nb, sizeof(double));
  L->xvel = calloc(3 * nb, sizeof(double));
  L->xomw = calloc(3 * nb, sizeof(double));
  L->phi = calloc(nc, sizeof(double));
  L->W = calloc(12 * nc, sizeof(double));
  L->Jc = calloc(dense ? nc * ((size_t)T->nu + 1) : 1, sizeof(double));
  L->gen = calloc(6 * nb, sizeof(double));
  L->gamma = calloc((size_t)m->nrow_active + 1, sizeof(double));
  int *seen = calloc(nb, sizeof(int));
  if (!L->row || !L->cbody || !L->xpos || !L->xmat || !L->xvel || !L->xomw || !L->phi || !L->W || !L->Jc ||
      !L->gen || !L->gamma || !seen) {
    free(seen);
    return KS_ERR_MEMORY;
  }
  int k = 0;
  for (int r = 0; r < m->nrow; r++)
    if (ks_model_closure_row(m, r)) L->row[k++] = r;
  for (int j = 0; j < m->njoint; j++) {
    if (m->joint_in_tree[j]) continue;
    int bs[2] = {m->joint_parent[j], m->joint_child[j]};
    for (int s = 0; s < 2; s++)
      if (bs[s] >= 0 && !seen[bs[s]]) {
        seen[bs[s]] = 1;
        L->cbody[L->ncbody++] = bs[s];
      }
  }
  free(seen);
  return 0;
}

/* Set up with the dense J_c. */
int ks_jloops_init(ks_jloops *L, ks_jtree *T) { return jloops_setup(L, T, 1); }

/* Set up without it (ks_jloops_jacobian must not be called). */
int ks_jloops_init_rows(ks_jloops *L, ks_jtree *T) { return jloops_setup(L, T, 0); }

/* Free the workspaces. */
void ks_jloops_free(ks_jloops *L) {
  free(L->row); free(L->cbody); free(L->xpos); free(L->xmat); free(L->xvel); free(L->xomw);
  free(L->phi); free(L->W); free(L->Jc); free(L->gen); free(L->gamma);
  memset(L, 0, sizeof *L);
}

/* Copy body b's pose from the tree into the body-indexed arrays. */
static void copy_pose(ks_jloops *L, int b) {
  const ks_jtree *T = L->T;
  int i = T->body_node[b];
  memcpy(L->xpos + 3 * b, T->xr + 3 * i, 3 * sizeof(double));
  memcpy(L->xmat + 9 * b, T->xR + 9 * i, 9 * sizeof(double));
}

/* Row values and wrench coefficients (ω body coefficients turned to world axes). */
void ks_jloops_rows(ks_jloops *L) {
  const ks_model *m = L->m;
  for (int k = 0; k < L->ncbody; k++) copy_pose(L, L->cbody[k]);
  for (int k = 0; k < L->nc; k++) {
    int r = L->row[k], j = m->row_joint[r];
    double J[12];
    ks_row_eval(m, r, L->xpos, L->xmat, L->phi + k, J, J + 6);
    double *W = L->W + 12 * k;
    for (int s = 0; s < 2; s++) {
      int b = s ? m->joint_child[j] : m->joint_parent[j];
      double *Ws = W + 6 * s;
      if (b < 0) {
        memset(Ws, 0, 6 * sizeof(double));
        continue;
      }
      ks_mat3_mulvec(Ws, L->xmat + 9 * b, J + 6 * s + 3);
      memcpy(Ws + 3, J + 6 * s, 3 * sizeof(double));
    }
  }
}

/* base + row k's wrench coefficients times its bodies' motion: node i's
 * angular part ang[3i..], linear part lin[3i..] (twists: J_c u; accelerations: J_c a). */
static double row_times_motion(const ks_jloops *L, int k, double base, const double *ang, const double *lin) {
  const ks_model *m = L->m;
  const ks_jtree *T = L->T;
  int j = m->row_joint[L->row[k]];
  const double *W = L->W + 12 * k;
  double v = base;
  for (int s = 0; s < 2; s++) {
    int b = s ? m->joint_child[j] : m->joint_parent[j];
    if (b < 0) continue;
    int i = T->body_node[b];
    v += ks_vec3_dot(W + 6 * s, ang + 3 * i) + ks_vec3_dot(W + 6 * s + 3, lin + 3 * i);
  }
  return v;
}

/* J_c u from the body twists. */
void ks_jloops_velocity(const ks_jloops *L, double *vel) {
  for (int k = 0; k < L->nc; k++) vel[k] = row_times_motion(L, k, 0, L->T->xw, L->T->xv);
}

/* Node wrenches g (6 per node) += J_cᵀ c: each row's coefficients times c[k] on its bodies. */
static void add_row_wrenches(const ks_jloops *L, const double *c, double *g) {
  const ks_model *m = L->m;
  const ks_jtree *T = L->T;
  for (int k = 0; k < L->nc; k++) {
    int j = m->row_joint[L->row[k]];
    const double *W = L->W + 12 * k;
    for (int s = 0; s < 2; s++) {
      int b = s ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      double *f = g + 6 * T->body_node[b];
      for (int a = 0; a < 6; a++) f[a] += c[k] * W[6 * s + a];
    }
  }
}

/* fext += J_cᵀ λ as body wrenches. */
void ks_jloops_add_forces(ks_jloops *L, const double *lam) { add_row_wrenches(L, lam, L->T->fext); }

/* tau += J_cᵀ c: the row wrenches summed over each subtree (moments moved to
 * the node's mass centre) and projected on the node's motion subspace. */
void ks_jloops_gen_force(ks_jloops *L, const double *c, double *tau) {
  ks_jtree *T = L->T;
  double *G = L->gen;
  memset(G, 0, sizeof(double) * 6 * (size_t)T->n);
  add_row_wrenches(L, c, G);
  for (int i = T->n - 1; i >= 0; i--) {
    const double *g = G + 6 * i, *S = T->S + 36 * i;
    double *ti = tau + T->node_uadr[i];
    for (int k = 0; k < T->node_nu[i]; k++) {
      const double *s = S + 6 * k;
      ti[k] += s[0] * g[0] + s[1] * g[1] + s[2] * g[2] + s[3] * g[3] + s[4] * g[4] + s[5] * g[5];
    }
    int pi = T->node_parent[i];
    if (pi < 0) continue;
    double *gp = G + 6 * pi, dr[3], t[3];
    for (int a = 0; a < 3; a++) dr[a] = T->xr[3 * i + a] - T->xr[3 * pi + a];
    ks_vec3_cross(t, dr, g + 3);
    for (int a = 0; a < 3; a++) {
      gp[a] += g[a] + t[a];
      gp[3 + a] += g[3 + a];
    }
  }
}

/* Dense J_c: each row's two body wrenches walked to the root through the
 * factorisation's subspaces Sf (mass centres xrf). */
void ks_jloops_jacobian(ks_jloops *L) {
  const ks_model *m = L->m;
  const ks_jtree *T = L->T;
  size_t nu = (size_t)T->nu;
  memset(L->Jc, 0, sizeof(double) * nu * (size_t)L->nc);
  for (int k = 0; k < L->nc; k++) {
    int j = m->row_joint[L->row[k]];
    const double *W = L->W + 12 * k;
    double *Jr = L->Jc + nu * (size_t)k;
    for (int s = 0; s < 2; s++) {
      int b = s ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      const double *xb = T->xrf + 3 * T->body_node[b], *ang = W + 6 * s, *lin = ang + 3;
      for (int i = T->body_node[b]; i >= 0; i = T->node_parent[i]) {
        const double *Sf = T->Sf + 36 * i;
        double arm[3], mo[3];
        for (int a = 0; a < 3; a++) arm[a] = xb[a] - T->xrf[3 * i + a];
        ks_vec3_cross(mo, arm, lin);
        for (int a = 0; a < 3; a++) mo[a] += ang[a];
        for (int c = 0; c < T->node_nu[i]; c++) {
          const double *sc = Sf + 6 * c;
          Jr[T->node_uadr[i] + c] += ks_vec3_dot(sc, mo) + ks_vec3_dot(sc + 3, lin);
        }
      }
    }
  }
}

/* Row accelerations: J [a; α] from the tree plus the maximal path's J̇ v
 * (ks_maximal_gamma on the tree's poses and twists). */
void ks_jloops_accel(ks_jloops *L, double *acc) {
  const ks_model *m = L->m;
  const ks_jtree *T = L->T;
  for (int b = 0; b < m->nbody; b++) {
    int i = T->body_node[b];
    copy_pose(L, b);
    memcpy(L->xvel + 3 * b, T->xv + 3 * i, 3 * sizeof(double));
    memcpy(L->xomw + 3 * b, T->xw + 3 * i, 3 * sizeof(double));
  }
  /* ks_maximal_gamma reads the model, the poses and twists and writes gamma:
   * a view on our arrays, no KKT workspace */
  ks_maximal e;
  memset(&e, 0, sizeof e);
  e.m = m;
  e.xpos = L->xpos;
  e.xmat = L->xmat;
  e.xvel = L->xvel;
  e.xomw = L->xomw;
  e.gamma = L->gamma;
  ks_maximal_gamma(&e);
  ks_jloops_rows(L);
  for (int k = 0; k < L->nc; k++) /* γ of the row plus J [α; a] */
    acc[k] = row_times_motion(L, k, L->gamma[m->row_active[L->row[k]]], T->xal, T->xa);
}

/* aᵀ I⁻¹ a for the symmetric inertia I (3x3 row-major) and a in the same axes,
 * by the adjugate; 0 when I is singular (a particle). */
static double inverse_inertia_norm(const double I[9], const double a[3]) {
  double c[9] = {I[4] * I[8] - I[5] * I[7], I[2] * I[7] - I[1] * I[8], I[1] * I[5] - I[2] * I[4],
                 I[5] * I[6] - I[3] * I[8], I[0] * I[8] - I[2] * I[6], I[2] * I[3] - I[0] * I[5],
                 I[3] * I[7] - I[4] * I[6], I[1] * I[6] - I[0] * I[7], I[0] * I[4] - I[1] * I[3]};
  double det = I[0] * c[0] + I[1] * c[3] + I[2] * c[6];
  if (!(det > 0)) return 0;
  double s = 0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) s += a[i] * c[3 * i + j] * a[j];
  return s / det;
}

/* Free-body mobility of each row: over its bodies, |lin|² / m + angᵀ I⁻¹ ang
 * (ang turned to body axes). */
void ks_jloops_free_mobility(const ks_jloops *L, double *s0) {
  const ks_model *m = L->m;
  for (int k = 0; k < L->nc; k++) {
    int j = m->row_joint[L->row[k]];
    const double *W = L->W + 12 * k;
    double s = 0;
    for (int t = 0; t < 2; t++) {
      int b = t ? m->joint_child[j] : m->joint_parent[j];
      if (b < 0) continue;
      const double *ang = W + 6 * t, *lin = ang + 3;
      if (m->body_mass[b] > 0) s += ks_vec3_dot(lin, lin) / m->body_mass[b];
      if (m->body_particle[b]) continue;
      double ab[3];
      ks_mat3_tmulvec(ab, L->xmat + 9 * b, ang);
      s += inverse_inertia_norm(m->body_inertia + 9 * b, ab);
    }
    s0[k] = s;
  }
}

/* Load of closure joint j on its child, as output.c's joint_load. */
void ks_jloops_joint_load(const ks_jloops *L, int j, const double *lam, double F[3], double M[3]) {
  const ks_model *m = L->m;
  int b = m->joint_child[j], side = b >= 0 ? 1 : 0;
  double f[3] = {0, 0, 0}, mw[3] = {0, 0, 0};
  for (int k = 0; k < L->nc; k++) {
    if (m->row_joint[L->row[k]] != j) continue;
    const double *Ws = L->W + 12 * k + 6 * side;
    for (int c = 0; c < 3; c++) {
      mw[c] += Ws[c] * lam[k];
      f[c] += Ws[3 + c] * lam[k];
    }
  }
  ks_joint_load_at_child(m, j, L->xpos, L->xmat, f, mw, F, M);
}
