/* The IDA Newton matrix ∂F/∂y + c_j ∂F/∂ẏ of the maximal GGL residual:
 * its fixed sparsity pattern (built once from bodies, joints and springs),
 * a column colouring of that pattern, and its values by coloured finite
 * differences of the residual plus the exact c_j ∂F/∂ẏ blocks. */
#ifndef KANESIM_NEWTON_MATRIX_H
#define KANESIM_NEWTON_MATRIX_H

#include "model/maximal.h"
#include "linalg/sparse.h"

typedef struct {
  ks_csc A;            /* ny x ny pattern (CSC only: its CSR view is freed after the colouring) */
  int ncolour;
  int64_t *colour_adr; /* (ncolour + 1) */
  int64_t *colour_col; /* (ny) columns of each colour */
  int64_t *pos_dyp;    /* (nq + 3 nbody + 9 nbody) positions of the ∂F/∂ẏ entries */
  double *ytmp, *ftmp; /* (ny) */
  double *yscale;      /* (ny) typical magnitude of each unknown for the difference step */
} ks_newton_matrix;

/* Pattern, colouring and workspaces. */
int ks_newton_matrix_init(ks_newton_matrix *nm, const ks_maximal *e);
/* Values into val (A.nnz): coloured differences of F around (t, y, yp) with
 * F0 = F(t, y, yp) given, plus cj ∂F/∂ẏ. */
void ks_newton_matrix_fill(ks_newton_matrix *nm, ks_maximal *e, double t, double cj, const double *y,
                           const double *yp, const double *F0, double *val);
/* Free. */
void ks_newton_matrix_free(ks_newton_matrix *nm);

#endif
