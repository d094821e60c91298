/* Pseudo-uptriangular decomposition (PUTD, paper section III).
 *
 * Input is A = Bᵀ (n x m, column-major, lda >= n): column k of A is
 * constraint row k of B (so a row-major B with row stride lda is exactly A).
 * Successive Householder reflections H(q) = I - 2 u uᵀ (kept implicit, one
 * vector per step) make H A = [R; 0], H = H(r)...H(1). With pivoting, the
 * columns are permuted and only the first `rank` are reflected: those are
 * the independent constraint rows, the others are dependent.
 *
 * The complement Hᵀ D₂ (n x (n - rank)) is an orthonormal basis of
 * {y : B y = 0}; Hᵀ D₁ (n x rank) spans the constrained directions.
 *
 * Independent of mechanics. All memory is the caller's: ks_putd_workspace
 * gives the number of doubles needed, so a small block can live on the stack.
 */
#ifndef KANESIM_PUTD_H
#define KANESIM_PUTD_H

#include <stddef.h>

#include "kanesim/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sign choice for the target vector w(q). */
typedef enum {
  KS_PUTD_STABLE = 0, /* pivot sign opposite to x_q: no cancellation in w - x (default) */
  KS_PUTD_SEED = 1    /* the paper's eq. (26): positive pivot; w = x gives H(q) = I */
} ks_putd_variant;

/* Column (constraint-row) selection. */
typedef enum {
  KS_PUTD_PIVOT_NONE = 0,   /* columns in the given order; no rank test beyond exact zero columns */
  KS_PUTD_PIVOT_NORM = 1,   /* classical column pivoting: largest remaining norm first */
  KS_PUTD_PIVOT_ORDERED = 2 /* keep the given order, defer a column whose remaining norm is below
                               tol x its original norm (dependent rows are the later ones) */
} ks_putd_pivot;

/* Options of a factorisation. */
typedef struct {
  ks_putd_variant variant;
  ks_putd_pivot pivot;
  double rank_tol; /* relative rank tolerance; <= 0 means 10 * max(n, m) * machine epsilon */
} ks_putd_options;

/* A factorisation. Arrays point into the caller's workspace. */
typedef struct {
  int n, m;        /* A is n x m */
  int rank;        /* numerical rank r */
  double *qr;      /* (n x m) column-major: R in the upper triangle of the first r columns
                      (R is r x r, plus R12 = r x (m - r) coupling to the dependent columns),
                      Householder vectors below */
  double *hv;      /* (n x r) column-major: unit Householder vector u(q) of each step, full length n
                      (zero where H(q) = I) */
  int *perm;       /* (m) perm[k] = original column placed at position k; perm[0..r-1] independent */
  ks_putd_variant variant;
} ks_putd;

/* Doubles of workspace ks_putd_factor needs for an n x m input. */
KANESIM_API size_t ks_putd_workspace(int n, int m);
/* Ints of integer workspace (the permutation and pivoting scratch). */
KANESIM_API size_t ks_putd_iworkspace(int n, int m);

/* Factor A (not modified). work/iwork as sized above. Returns 0, or < 0 on bad arguments. */
KANESIM_API int ks_putd_factor(ks_putd *f, int n, int m, const double *A, int lda,
                               const ks_putd_options *opt, double *work, int *iwork);

/* y := H x (apply all reflections, first to last). x and y may alias. Length n. */
KANESIM_API void ks_putd_apply_h(const ks_putd *f, double *y, const double *x);
/* y := Hᵀ x. x and y may alias. Length n. */
KANESIM_API void ks_putd_apply_ht(const ks_putd *f, double *y, const double *x);

/* The complement Hᵀ D₂ into C (n x (n - rank), column-major, ldc >= n). */
KANESIM_API void ks_putd_complement(const ks_putd *f, double *C, int ldc);
/* Hᵀ D₁ into C (n x rank, column-major, ldc >= n). */
KANESIM_API void ks_putd_range(const ks_putd *f, double *C, int ldc);
/* The explicit reflection H(q), q = 1..rank, into Hq (n x n, column-major). */
KANESIM_API void ks_putd_reflection(const ks_putd *f, int q, double *Hq);
/* R (rank x rank upper triangle, column-major, ldr >= rank; zero below the diagonal). */
KANESIM_API void ks_putd_r(const ks_putd *f, double *R, int ldr);

/* Multipliers of the independent columns by back substitution: the least-squares
 * solution of A λ = r over the first `rank` permuted columns, λ = R⁻¹ D₁ᵀ H r.
 * r has length n (not modified); lambda has length m in ORIGINAL column order,
 * zero for dependent columns. work: n doubles. */
KANESIM_API void ks_putd_multipliers(const ks_putd *f, double *lambda, const double *r, double *work);

/* Minimum-norm least-squares multipliers over all m columns (complete orthogonal
 * decomposition of [R11 R12]): the λ of smallest norm minimising ‖A λ − r‖.
 * lambda has length m in original order. work: ks_putd_minnorm_workspace doubles. */
KANESIM_API size_t ks_putd_minnorm_workspace(int n, int m);
KANESIM_API void ks_putd_minnorm_multipliers(const ks_putd *f, double *lambda, const double *r, double *work);

#ifdef __cplusplus
}
#endif

#endif
