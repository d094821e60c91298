/* The Newton matrix as IDA's SUNMatrix (solver/newton_sunmatrix.c): the
 * pattern of a 3 x 3 CSC matrix with an empty column is copied in, the
 * values start at zero, SUNMatZero (which IDA calls before every Jacobian
 * evaluation) keeps values and pattern, and the matrix works as a SUNDIALS
 * sparse matrix (SUNMatMatvec against the dense product by hand). */
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <nvector/nvector_serial.h>

#include "testutil.h"

#include "solver/newton_sunmatrix.h"

int main(void) {
  SUNContext ctx;
  if (SUNContext_Create(NULL, &ctx)) return 1;
  /* [[1 0 4] [0 0 5] [2 0 6]]: column 1 empty */
  int64_t colptr[4] = {0, 2, 2, 5}, rowind[5] = {0, 2, 0, 1, 2};
  ks_csc A = {3, 3, 5, colptr, rowind, NULL, NULL, 1};
  SUNMatrix J = ks_newton_sunmatrix(&A, ctx);
  CHECK(J != NULL, "not created");
  if (!J) return tu_result("newton_sunmatrix");
  sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
  double *val = SUNSparseMatrix_Data(J);
  int same = SUNSparseMatrix_NNZ(J) >= 5 && SUNSparseMatrix_Rows(J) == 3 && SUNSparseMatrix_Columns(J) == 3;
  for (int k = 0; k < 4; k++) same &= cp[k] == colptr[k];
  for (int k = 0; k < 5; k++) same &= ri[k] == rowind[k] && val[k] == 0.0;
  CHECK(same, "pattern not copied or values not zero");
  const double v[5] = {1, 2, 4, 5, 6};
  memcpy(val, v, sizeof v);
  CHECK(SUNMatZero(J) == SUNMAT_SUCCESS, "zero failed");
  int kept = 1;
  for (int k = 0; k < 4; k++) kept &= cp[k] == colptr[k];
  for (int k = 0; k < 5; k++) kept &= ri[k] == rowind[k] && val[k] == v[k];
  CHECK(kept, "SUNMatZero changed the values or the pattern");
  N_Vector x = N_VNew_Serial(3, ctx), y = N_VNew_Serial(3, ctx);
  double *xd = N_VGetArrayPointer(x), *yd = N_VGetArrayPointer(y);
  xd[0] = 1, xd[1] = 10, xd[2] = 100;
  CHECK(SUNMatMatvec(J, x, y) == SUNMAT_SUCCESS, "matvec failed");
  CHECK(yd[0] == 401 && yd[1] == 500 && yd[2] == 602, "A x = [%g %g %g], expected [401 500 602]", yd[0], yd[1], yd[2]);
  N_VDestroy(x);
  N_VDestroy(y);
  SUNMatDestroy(J);
  SUNContext_Free(&ctx);
  return tu_result("newton_sunmatrix");
}
