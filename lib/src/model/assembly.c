/* Consistent initial state: tree kinematics, loop-block ranks, assembly, projection. */
#include "model/assembly.h"
#include "model/adjustment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/block_columns.h"
#include "linalg/block_rank.h"
#include "linalg/dense_limits.h"
#include "model/joint_rows.h"
#include "kanesim/putd.h"
#include "model/kinematics.h"
#include "model/maximal.h"
#include "model/projection.h"
#include "model/structure.h"
#include "base/spatial.h"
#include "base/tuning.h"

/* Relative rank tolerance of the loop-block decisions: rows whose remaining
 * norm falls below this fraction of their own norm are dependent. */
#define KS_RANK_TOL 1e-8

/* The dense/sparse threshold of the one-time decision (dense_limits.h; ks_tuning.rank_dense_limit where set). */
static double dense_limit(void) {
  double e = ks_tuning_from_env().rank_dense_limit;
  return isnan(e) ? KS_DENSE_ONCE_LIMIT : e;
}

/* Dependent rows of block k by sparse QR: A = Bᵀ of the block (n x nr, columns
 * in block order, ω columns divided by the length scale), SPQR with the fixed
 * order and an absolute threshold KS_RANK_TOL x the largest column norm. */
static int sparse_block_rank(ks_model *m, int k, int n, const int *col, const double *xpos,
                             const double *xmat, ks_error *err) {
  int r0 = m->block_rowadr[k], nr = m->block_rowadr[k + 1] - r0;
  int64_t *cp = malloc(sizeof(int64_t) * ((size_t)nr + 1));
  int64_t *ri = malloc(sizeof(int64_t) * (12 * (size_t)nr + 1));
  double *val = malloc(sizeof(double) * (12 * (size_t)nr + 1));
  int *dep = malloc(sizeof(int) * ((size_t)nr + 1));
  if (!cp || !ri || !val || !dep) {
    free(cp); free(ri); free(val); free(dep);
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
  int64_t nnz = 0;
  double maxnorm = 0;
  for (int i = 0; i < nr; i++) {
    int r = m->block_rows[r0 + i], j = m->row_joint[r];
    double phi, J[12], norm2 = 0;
    ks_row_eval(m, r, xpos, xmat, &phi, J, J + 6);
    cp[i] = nnz;
    /* the parent's and the child's entries, in increasing local column order */
    int bs[2] = {m->joint_parent[j], m->joint_child[j]};
    int order[2] = {0, 1};
    if (bs[0] >= 0 && bs[1] >= 0 && col[bs[1]] < col[bs[0]]) { order[0] = 1; order[1] = 0; }
    for (int t2 = 0; t2 < 2; t2++) {
      int t = order[t2], b = bs[t];
      if (b < 0) continue;
      int nb = m->body_particle[b] ? 3 : 6;
      for (int c = 0; c < nb; c++) {
        double x = J[6 * t + c] / (c >= 3 ? m->length_scale : 1.0);
        if (x == 0) continue;
        ri[nnz] = col[b] + c;
        val[nnz++] = x;
        norm2 += x * x;
      }
    }
    if (norm2 > maxnorm) maxnorm = norm2;
  }
  cp[nr] = nnz;
  /* COLAMD order first; a spanning tree never has dependent rows, so if that
   * order calls a tree row dependent, decide again with the tree rows first,
   * where only closure rows can be (ks_tree_row_order: along the tree, which
   * keeps the QR's fill small; in joint order a comb-shaped ladder tree of
   * 1000 rungs filled R until the compile took 100 s) */
  long rank = ks_block_rank_sparse(n, nr, cp, ri, val, KS_RANK_TOL * sqrt(maxnorm), 1, dep);
  int tree_dropped = 0;
  for (int i = 0; i < nr && rank >= 0; i++)
    if (dep[i] && m->joint_in_tree[m->row_joint[m->block_rows[r0 + i]]]) tree_dropped = 1;
  if (tree_dropped) {
    int *jr = malloc(sizeof(int) * ((size_t)nr + 1)), *order = NULL;
    for (int i = 0; jr && i < nr; i++) jr[i] = m->row_joint[m->block_rows[r0 + i]];
    if (jr) order = ks_tree_row_order(m, jr, nr);
    free(jr);
    rank = order ? ks_block_rank_sparse_order(n, nr, cp, ri, val, KS_RANK_TOL * sqrt(maxnorm), order, dep) : -1;
    free(order);
  }
  int rc = 0;
  if (rank < 0) {
    rc = ks_error_set(err, KS_ERR_MEMORY, "sparse QR of loop block %d failed (out of memory?)", k);
  } else {
    m->block_rank[k] = (int)rank;
    for (int i = 0; i < nr; i++)
      if (dep[i]) m->row_active[m->block_rows[r0 + i]] = 0;
  }
  free(cp); free(ri); free(val); free(dep);
  return rc;
}

/* Set body b's state from the world pose and twist of one of its joint frames. */
static void body_from_frame(ks_model *m, int b, const double s[3], const double Rs[9],
                            const double p[3], const double F[9], const double vf[3],
                            const double w[3]) {
  double R[9], off[3], t[3];
  double *q = m->q0 + m->body_qadr[b], *v = m->v0 + m->body_vadr[b];
  ks_mat3_mult(R, F, Rs);
  if (m->body_particle[b]) memcpy(R, (double[9]){1, 0, 0, 0, 1, 0, 0, 0, 1}, sizeof R);
  ks_mat3_mulvec(off, R, s);
  ks_vec3_sub(q, p, off);
  ks_vec3_cross(t, w, off);
  ks_vec3_sub(v, vf, t);
  if (!m->body_particle[b]) {
    ks_mat_to_quat(q + 3, R);
    ks_mat3_tmulvec(v + 3, R, w);
  }
}

/* Place body b from its tree joint and the already placed body on the other side. */
static void place_by_joint(ks_model *m, const ks_scene *s, int b) {
  int j = m->body_tree_joint[b];
  const ks_scene_joint *sj = &s->joints[j];
  int type = m->joint_type[j];
  double prel[3], Rrel[9], vrel[3], wrel[3];
  ks_joint_relative_pose(type, sj->q0, prel, Rrel);
  ks_joint_relative_twist(type, sj->q0, sj->u0, vrel, wrel);
  int known_side = m->joint_reversed[j] ? 1 : 0; /* the side already placed */
  double pk[3], Fk[9], vk[3], wk[3]; /* its frame's pose and twist */
  ks_joint_frame_q(m, m->q0, j, known_side, pk, Fk);
  ks_joint_frame_twist(m, m->q0, m->v0, j, known_side, vk, wk);
  /* p_C = p_P + F_P p_rel, F_C = F_P R_rel, w_C = w_P + F_P w_rel and
   * v_C = v_P + w_P x (F_P p_rel) + F_P v_rel, solved for the child frame
   * (sg = 1) or, the child known, for the parent frame (sg = -1, F_P = F_C R_relᵀ) */
  double sg = known_side ? -1.0 : 1.0, F[9], p[3], w[3], vf[3], t[3], Fprel[3], Fvrel[3], Fwrel[3];
  if (known_side) ks_mat3_mult(F, Fk, Rrel);
  else ks_mat3_mul(F, Fk, Rrel);
  const double *FP = known_side ? F : Fk;
  ks_mat3_mulvec(Fprel, FP, prel);
  ks_mat3_mulvec(Fwrel, FP, wrel);
  ks_mat3_mulvec(Fvrel, FP, vrel);
  for (int i = 0; i < 3; i++) {
    p[i] = pk[i] + sg * Fprel[i];
    w[i] = wk[i] + sg * Fwrel[i];
  }
  ks_vec3_cross(t, known_side ? w : wk, Fprel); /* w_P x (F_P p_rel) */
  for (int i = 0; i < 3; i++) vf[i] = vk[i] + sg * t[i] + sg * Fvrel[i];
  int side = !known_side; /* b's */
  body_from_frame(m, b, side ? m->joint_cpos + 3 * j : m->joint_ppos + 3 * j,
                  side ? m->joint_crot + 9 * j : m->joint_prot + 9 * j, p, F, vf, w);
}

/* The given states of the bodies, then the tree placement from q0/u0. */
static void tree_kinematics(ks_model *m) {
  const ks_scene *s = m->scene;
  for (int b = 0; b < m->nbody; b++) {
    const ks_scene_body *sb = &s->bodies[b];
    double *q = m->q0 + m->body_qadr[b], *v = m->v0 + m->body_vadr[b];
    memcpy(q, sb->position, 3 * sizeof(double));
    memcpy(v, sb->velocity, 3 * sizeof(double));
    if (!m->body_particle[b]) {
      double R[9];
      memcpy(q + 3, sb->rotation, 4 * sizeof(double));
      ks_quat_normalize(q + 3);
      ks_quat_to_mat(R, q + 3);
      ks_mat3_tmulvec(v + 3, R, sb->angular_velocity);
    }
  }
  for (int k = 0; k < m->nbody; k++) {
    int b = m->tree_order[k];
    if (m->body_tree_joint[b] >= 0) place_by_joint(m, s, b);
  }
}

/* Default lengths of distance joints and springs from the initial state. */
static void default_lengths(ks_model *m) {
  double *xpos = malloc(sizeof(double) * 3 * ((size_t)m->nbody + 1));
  double *xmat = malloc(sizeof(double) * 9 * ((size_t)m->nbody + 1));
  if (!xpos || !xmat) { free(xpos); free(xmat); return; }
  ks_body_poses(m, m->q0, xpos, xmat);
  for (int j = 0; j < m->njoint; j++) {
    if (m->joint_type[j] != KS_JOINT_DISTANCE || m->joint_length[j] > 0) continue;
    double pP[3], FP[9], pC[3], FC[9], d[3];
    ks_joint_frame(m, j, 0, xpos, xmat, pP, FP);
    ks_joint_frame(m, j, 1, xpos, xmat, pC, FC);
    ks_vec3_sub(d, pC, pP);
    m->joint_length[j] = ks_vec3_norm(d);
  }
  for (int k = 0; k < m->nforce; k++) {
    if (m->force_type[k] != KS_FORCE_SPRING || m->force_spring[3 * k + 2] >= 0) continue;
    double x[2][3];
    for (int side = 0; side < 2; side++) {
      int b = m->force_body[2 * k + side];
      const double *s = m->force_point + 6 * k + 3 * side;
      if (b < 0) {
        memcpy(x[side], s, 3 * sizeof(double));
      } else {
        ks_mat3_mulvec(x[side], xmat + 9 * b, s);
        ks_vec3_add(x[side], x[side], xpos + 3 * b);
      }
    }
    double d[3];
    ks_vec3_sub(d, x[1], x[0]);
    m->force_spring[3 * k + 2] = ks_vec3_norm(d);
  }
  free(xpos);
  free(xmat);
}

/* Decide the active rows from the loop-block ranks at configuration q. */
int ks_rank_decide(ks_model *m, const double *q, ks_error *err) {
  double *xpos = malloc(sizeof(double) * 3 * ((size_t)m->nbody + 1));
  double *xmat = malloc(sizeof(double) * 9 * ((size_t)m->nbody + 1));
  int *col = malloc(sizeof(int) * ((size_t)m->nbody + 1));
  if (!xpos || !xmat || !col) {
    free(xpos); free(xmat); free(col);
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
  ks_body_poses(m, q, xpos, xmat);
  for (int r = 0; r < m->nrow; r++) m->row_active[r] = 1;
  for (int b = 0; b < m->nbody; b++) col[b] = -1;
  int rc = 0;
  for (int k = 0; k < m->nblock && !rc; k++) {
    int r0 = m->block_rowadr[k], nr = m->block_rowadr[k + 1] - r0;
    const int *rows = m->block_rows + r0;
    int n = ks_block_columns(m, rows, nr, col);
    if ((double)n * nr > dense_limit()) {
      rc = sparse_block_rank(m, k, n, col, xpos, xmat, err);
      ks_block_columns_clear(m, rows, nr, col);
      continue;
    }
    double *A = calloc((size_t)n * (size_t)nr + 1, sizeof(double));
    size_t nw = ks_putd_workspace(n, nr), niw = ks_putd_iworkspace(n, nr);
    double *work = malloc(sizeof(double) * (nw + 1));
    int *iwork = malloc(sizeof(int) * (niw + 1));
    if (!A || !work || !iwork) {
      rc = ks_error_set(err, KS_ERR_MEMORY, "out of memory");
    } else {
      for (int i = 0; i < nr; i++) {
        int r = m->block_rows[r0 + i], j = m->row_joint[r];
        double phi, J[12];
        ks_row_eval(m, r, xpos, xmat, &phi, J, J + 6);
        for (int t = 0; t < 2; t++) {
          int b = t ? m->joint_child[j] : m->joint_parent[j];
          if (b < 0) continue;
          int nb = m->body_particle[b] ? 3 : 6;
          for (int c = 0; c < nb; c++)
            A[(size_t)i * n + col[b] + c] += J[6 * t + c] / (c >= 3 ? m->length_scale : 1.0);
        }
      }
      ks_putd f;
      ks_putd_options opt = {KS_PUTD_STABLE, KS_PUTD_PIVOT_ORDERED, KS_RANK_TOL};
      if (ks_putd_factor(&f, n, nr, A, n, &opt, work, iwork) < 0) {
        rc = ks_error_set(err, KS_ERR_ARGUMENT, "PUTD of loop block %d failed", k);
      } else {
        m->block_rank[k] = f.rank;
        for (int i = f.rank; i < nr; i++) m->row_active[m->block_rows[r0 + f.perm[i]]] = 0;
      }
    }
    free(A); free(work); free(iwork);
    ks_block_columns_clear(m, rows, nr, col);
  }
  m->nrow_active = 0;
  for (int r = 0; r < m->nrow; r++) {
    if (m->row_active[r]) {
      m->active_row[m->nrow_active] = r;
      m->row_active[r] = m->nrow_active++;
    } else {
      m->row_active[r] = -1;
    }
  }
  m->ndof = m->nv - m->nrow_active;
  free(xpos); free(xmat); free(col);
  return rc;
}

/* The active row with the largest |φ| (angular rows times the length scale). */
static int worst_row(const ks_model *m, ks_maximal *e) {
  ks_maximal_kinematics(e, m->q0, NULL);
  ks_maximal_rows(e);
  double worst = -1;
  int where = 0;
  for (int a = 0; a < m->nrow_active; a++) {
    int r = m->active_row[a];
    double s = m->row_kind[r] == KS_ROW_ANGULAR ? m->length_scale : 1.0;
    if (fabs(e->phi[a]) * s > worst) {
      worst = fabs(e->phi[a]) * s;
      where = r;
    }
  }
  return where;
}

/* Gauss-Newton assembly of the loop closures with minimum-norm steps, then the
 * minimum-change velocity projection (projection.c, shared with the restarts
 * after rank changes), the joints with "hold": true kept at their q0 / u0 (the
 * held rates are extra equations of each step: projection.c says why not a
 * weight); on failure the error names the held joint that leaves the loops no
 * freedom, else the worst joint. */
static int assemble(ks_model *m, ks_maximal *e, int use_hold, int *held_fixed, ks_error *err) {
  const ks_scene *s = m->scene;
  int held = -1;
  for (int j = 0; use_hold && j < m->njoint && held < 0; j++)
    if (s->joints[j].hold) held = j;
  *held_fixed = 0;
  if (m->nrow_active == 0) return 0;
  if (held < 0 && ks_project_state(e, m->q0, m->v0) == 0) return 0;
  int bad = -1, rc = held < 0 ? KS_ERR_ASSEMBLY : ks_project_state_held(e, m->q0, m->v0, &bad);
  if (rc == 0) return 0;
  if (rc == KS_ERR_MEMORY) return ks_error_set(err, rc, "%s: out of memory", s->source);
  *held_fixed = bad >= 0;
  if (bad >= 0)
    return ks_error_set(err, KS_ERR_ASSEMBLY,
                        "%s: joints[%d].hold (%s): cannot assemble with this joint held: the loop closures "
                        "and the other held joints already fix its %s, so its q0 / u0 cannot be kept",
                        s->source, bad, s->joints[bad].name, s->joints[bad].nu > 1 ? "coordinates" : "coordinate");
  if (held >= 0)
    return ks_error_set(err, KS_ERR_ASSEMBLY,
                        "%s: joints[%d].hold (%s): cannot assemble the loop closures with the held joints at "
                        "their q0 (Gauss-Newton with minimum-norm steps did not converge)",
                        s->source, held, s->joints[held].name);
  int j = m->row_joint[worst_row(m, e)];
  return ks_error_set(err, KS_ERR_ASSEMBLY,
                      "%s: joints[%d] (%s): cannot assemble the loop closures from the given q0 "
                      "(Gauss-Newton with minimum-norm steps did not converge)",
                      s->source, j, s->joints[j].name);
}

/* Assembly, then the rank decisions again, until they stay (three passes at
 * most); use_hold: keep the held joints' q0 / u0 (*held_fixed: refused because
 * the loops fix a held joint's rates). */
static int assemble_passes(ks_model *m, int use_hold, int *held_fixed, ks_error *err) {
  int rc = 0;
  *held_fixed = 0;
  for (int pass = 0; pass < 3; pass++) {
    ks_maximal e;
    rc = ks_maximal_init(&e, m);
    if (rc) {
      ks_maximal_free(&e);
      return ks_error_set(err, rc, "%s: cannot analyse the constraint matrix", m->scene->source);
    }
    rc = assemble(m, &e, use_hold, held_fixed, err);
    ks_maximal_free(&e);
    if (rc) {
      if (rc == KS_ERR_SINGULAR)
        rc = ks_error_set(err, KS_ERR_ASSEMBLY, "%s: singular velocity constraints at the start", m->scene->source);
      return rc;
    }
    int before = m->nrow_active;
    rc = ks_rank_decide(m, m->q0, err);
    if (rc) return rc;
    if (m->nrow_active == before) break;
  }
  return 0;
}

/* Consistent initial state. */
int ks_assemble_initial_state(ks_model *m, ks_error *err) {
  m->q0 = calloc((size_t)m->nq + 1, sizeof(double));
  m->v0 = calloc((size_t)m->nv + 1, sizeof(double));
  if (!m->q0 || !m->v0) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  tree_kinematics(m);
  default_lengths(m);
  int rc = ks_rank_decide(m, m->q0, err), held = 0, held_fixed = 0;
  if (rc) return rc;
  for (int j = 0; j < m->njoint; j++) held |= m->scene->joints[j].hold;
  rc = assemble_passes(m, held, &held_fixed, err);
  if (rc == KS_ERR_ASSEMBLY && held) {
    /* the rank decided where the loops are open can hide a mobility that exists
     * only where they close (Bricard's 6R: six rows of full rank off the loop,
     * one dependent on it), and Gauss-Newton from far off the loops may not
     * reach them with a joint held: close the loops with the least change
     * first, then bring the held joints back to their q0 / u0 along them; the
     * first refusal stands if that fails too */
    tree_kinematics(m);
    if ((rc = ks_rank_decide(m, m->q0, err))) return rc;
    ks_error first = {0};
    if (err) first = *err;
    rc = assemble_passes(m, 0, &held_fixed, err);
    if (!rc) rc = assemble_passes(m, 1, &held_fixed, err);
    if (rc && err) *err = first;
  }
  if (rc) return rc;
  ks_adjustment_measure(m);
  return 0;
}
