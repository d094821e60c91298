/* The Newton matrix as IDA's SUNMatrix, for the maximal engines (3-D and
 * planar): the fixed CSC pattern is copied in once, and the matrix's zero
 * operation, which IDA calls before every Jacobian evaluation and which in
 * SUNDIALS' sparse matrix clears the values AND the pattern (three arrays of
 * nnz words: 170 MB at 10^4 rods of a 3-D chain, 4.5 % of a run's time by
 * perf), does nothing: every Newton-matrix fill of ours writes every value
 * of the pattern (newton_matrix.c, newton_analytic.c, planar_engine.c), so
 * there is nothing to clear and the pattern never needs copying again. */
#ifndef KANESIM_NEWTON_SUNMATRIX_H
#define KANESIM_NEWTON_SUNMATRIX_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_matrix.h>

#include "linalg/sparse.h"

/* A square CSC SUNMatrix with pattern A (values 0) whose zero operation
 * keeps everything as it is; NULL when out of memory. */
SUNMatrix ks_newton_sunmatrix(const ks_csc *A, SUNContext ctx);

#endif
