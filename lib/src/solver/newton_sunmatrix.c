/* The Newton matrix as IDA's SUNMatrix (newton_sunmatrix.h). */
#include "solver/newton_sunmatrix.h"

#include <string.h>

#include <sunmatrix/sunmatrix_sparse.h>

/* IDA's "zero before the Jacobian call": our fills write every value. */
static int keep_pattern(SUNMatrix A) {
  (void)A;
  return SUNMAT_SUCCESS;
}

/* The matrix with the fixed pattern. */
SUNMatrix ks_newton_sunmatrix(const ks_csc *A, SUNContext ctx) {
  SUNMatrix J = SUNSparseMatrix(A->nrow, A->ncol, A->nnz > 0 ? A->nnz : 1, CSC_MAT, ctx);
  if (!J) return NULL;
  memcpy(SUNSparseMatrix_IndexPointers(J), A->colptr, sizeof(sunindextype) * (size_t)(A->ncol + 1));
  memcpy(SUNSparseMatrix_IndexValues(J), A->rowind, sizeof(sunindextype) * (size_t)A->nnz);
  memset(SUNSparseMatrix_Data(J), 0, sizeof(double) * (size_t)A->nnz);
  J->ops->zero = keep_pattern;
  return J;
}
