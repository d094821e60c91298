/* The saddle-point system of the maximal coordinates,
 *     [ W   Jᵀ ] [x]   [f]
 *     [ J   0  ] [y] = [g],
 * with W block-diagonal per body (the mass matrix, or the metric of least
 * change) and J the active constraint rows. Pattern and KLU symbolic analysis
 * once; numeric factorisation per call. Used for consistent accelerations and
 * multipliers, velocity projection and position assembly. */
#ifndef KANESIM_KKT_H
#define KANESIM_KKT_H

#include <klu.h>

#include "kanesim/model.h"
#include "linalg/sparse.h"

typedef enum { KS_KKT_MASS = 0, KS_KKT_METRIC = 1 } ks_kkt_weight;

typedef struct {
  int64_t n;          /* nv + nrow_active */
  ks_csc A;
  double *val;        /* (A.nnz) */
  int32_t *pos_j;     /* (nrow_active x 12) position of J(a, speed) (A.nnz < 2^31) */
  int32_t *pos_jt;    /* (nrow_active x 12) position of Jᵀ(speed, a) */
  int32_t *pos_w;     /* (nbody x 12) diagonal of the v block and the 3x3 omega block (row-major) */
  int32_t *pos_d;     /* (nrow_active) diagonal of the multiplier block (zero unless a row is off) */
  klu_l_common common;
  klu_l_symbolic *sym;
  klu_l_numeric *num;
} ks_kkt;

/* Build the pattern and analyse it. */
int ks_kkt_init(ks_kkt *k, const ks_model *m);
/* Fill with the active-row Jacobian rowJ (nrow_active x 12) and factor. */
int ks_kkt_factor(ks_kkt *k, const ks_model *m, const double *rowJ, ks_kkt_weight w);
/* The same with some rows switched off (row_on[a] == 0: that row's J must be
 * zero; it gets 1 on the diagonal, so y_a = rhs_a). row_on NULL: all on.
 * A zeroed ks_kkt is built (ks_kkt_init) on its first factorisation. */
int ks_kkt_factor_rows(ks_kkt *k, const ks_model *m, const double *rowJ, ks_kkt_weight w,
                       const int *row_on);
/* Solve in place: rhs (n) becomes [x; y]. */
int ks_kkt_solve(ks_kkt *k, double *rhs);
/* Free everything. */
void ks_kkt_free(ks_kkt *k);

#endif
