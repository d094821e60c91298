/* The parallel choices of the engines (parallel.h): the split solver from the
 * owners of the unknowns, and the vector type. */
#include "solver/parallel.h"

#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_openmp.h>
#include <nvector/nvector_serial.h>

#include "solver/split_solver.h"
#include "base/tuning.h"

/* 1 when the split solver should take a matrix of ny unknowns. */
int ks_parallel_split_wanted(int64_t ny, int threads) {
  int force = ks_tuning_from_env().split;
  if (force >= 0) return force;
  return threads >= 2 && ny >= KS_PARALLEL_MIN_UNKNOWNS;
}

/* The two bodies of joint j (-1: the ground) into owner[0..1]. */
void ks_parallel_joint_owners(const ks_model *m, int j, int *owner) {
  owner[0] = m->joint_parent[j];
  owner[1] = m->joint_child[j];
}

/* Plan from the owners (every unknown must have them) and make the solver;
 * frees owner; NULL on any failure. */
SUNLinearSolver ks_parallel_split_owners(SUNContext ctx, const ks_model *m, int64_t n, int *owner, const ks_csc *A,
                                         int threads) {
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

/* A state vector. */
N_Vector ks_parallel_vector(sunindextype n, int threads, SUNContext ctx) {
  int force = ks_tuning_from_env().omp_vectors;
  int openmp = force >= 0 ? force : n >= KS_PARALLEL_MIN_UNKNOWNS;
  if (threads > 1 && openmp) return N_VNew_OpenMP(n, threads, ctx);
  return N_VNew_Serial(n, ctx);
}
