/* The parallel choices of the maximal engines (parallel.h): who owns each
 * unknown of the 3-D and planar Newton matrices, for the split plan, and the
 * vector type. */
#include "parallel.h"

#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_openmp.h>
#include <nvector/nvector_serial.h>

#include "split_solver.h"
#include "tuning.h"

/* 1 when the split solver should take a matrix of ny unknowns. */
int ks_parallel_split_wanted(int64_t ny, int threads) {
  int force = ks_tuning_from_env().split;
  if (force >= 0) return force;
  return threads >= 2 && ny >= KS_PARALLEL_MIN_UNKNOWNS;
}

/* The two bodies of joint j (-1: the ground) into owner[0..1]. */
static void joint_owners(const ks_model *m, int j, int *owner) {
  owner[0] = m->joint_parent[j];
  owner[1] = m->joint_child[j];
}

/* Plan from the owners (every unknown must have them) and make the solver;
 * frees owner; NULL on any failure. */
static SUNLinearSolver split_from_owners(SUNContext ctx, const ks_model *m, int64_t n, int *owner,
                                         const ks_csc *A, int threads) {
  int complete = 1;
  for (int64_t i = 0; i < 2 * n; i++) complete &= owner[i] >= -1;
  ks_split_plan plan;
  int rc = !complete || A->ncol != n || ks_split_plan_init(&plan, m, n, owner);
  free(owner);
  if (rc) return NULL;
  SUNLinearSolver S = ks_split_plan_cross(&plan, A->colptr, A->rowind) ? NULL : ks_split_solver_new(ctx, &plan, threads);
  ks_split_plan_free(&plan);
  return S;
}

/* The split solver of the 3-D Newton matrix. */
SUNLinearSolver ks_parallel_split_maximal(SUNContext ctx, const ks_maximal *e, const ks_csc *A, int threads) {
  const ks_model *m = e->m;
  int64_t n = e->ny;
  int *owner = malloc(sizeof(int) * (size_t)(2 * n + 1));
  if (!owner) return NULL;
  for (int64_t i = 0; i < 2 * n; i++) owner[i] = -2;
  for (int b = 0; b < m->nbody; b++) {
    int nq = m->body_particle[b] ? 3 : 7, nv = m->body_particle[b] ? 3 : 6;
    for (int k = 0; k < nq; k++) owner[2 * (m->body_qadr[b] + k)] = owner[2 * (m->body_qadr[b] + k) + 1] = b;
    for (int k = 0; k < nv; k++) {
      int64_t i = e->off_v + m->body_vadr[b] + k;
      owner[2 * i] = owner[2 * i + 1] = b;
    }
    if (!m->body_particle[b]) {
      int64_t i = e->off_mu + m->nrow_active + m->body_quatrow[b];
      owner[2 * i] = owner[2 * i + 1] = b;
    }
  }
  for (int a = 0; a < m->nrow_active; a++) {
    int j = m->row_joint[m->active_row[a]];
    joint_owners(m, j, owner + 2 * (e->off_lam + a));
    joint_owners(m, j, owner + 2 * (e->off_mu + a));
  }
  return split_from_owners(ctx, m, n, owner, A, threads);
}

/* The split solver of the planar Newton matrix. */
SUNLinearSolver ks_parallel_split_planar(SUNContext ctx, const ks_pmodel *p, const int *act, int na,
                                         const ks_csc *A, int threads) {
  const ks_model *m = p->m;
  int64_t np = p->np, n = 2 * np + 2 * (int64_t)na;
  int *owner = malloc(sizeof(int) * (size_t)(2 * n + 1));
  if (!owner) return NULL;
  for (int64_t i = 0; i < 2 * n; i++) owner[i] = -2;
  for (int b = 0; b < m->nbody; b++) {
    int nc = m->body_particle[b] ? 2 : 3;
    for (int k = 0; k < nc; k++)
      for (int half = 0; half < 2; half++) { /* coordinates, then speeds */
        int64_t i = p->padr[b] + k + half * np;
        owner[2 * i] = owner[2 * i + 1] = b;
      }
  }
  for (int a = 0; a < na; a++) {
    int j = p->rows[act[a]].joint;
    joint_owners(m, j, owner + 2 * (2 * np + a));
    joint_owners(m, j, owner + 2 * (2 * np + na + a));
  }
  return split_from_owners(ctx, m, n, owner, A, threads);
}

/* A state vector. */
N_Vector ks_parallel_vector(sunindextype n, int threads, SUNContext ctx) {
  int force = ks_tuning_from_env().omp_vectors;
  int openmp = force >= 0 ? force : n >= KS_PARALLEL_MIN_UNKNOWNS;
  if (threads > 1 && openmp) return N_VNew_OpenMP(n, threads, ctx);
  return N_VNew_Serial(n, ctx);
}
