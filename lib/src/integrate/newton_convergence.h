/* IDA's Newton iteration with our own convergence test.
 *
 * IDA's test accepts the first correction of a step when ss x |δ| ≤ epcon,
 * with ss = rate / (1 - rate) remembered from earlier steps.  On our nearly
 * linear GGL systems a fresh Newton matrix gives rates of 1e-3 and below, so
 * ss stays tiny and a first correction of the size of the local error is
 * accepted even when the matrix has gone stale since (new cj, moved state):
 * the velocity rows J u = 0 were then left at ~rtol |u| (gen chain --n 5,
 * rtol 1e-10: 1.9e-9 m/s at 13 m/s, the same for epcon 0.33 ... 0.001), and
 * the error test saw that Newton error as truncation error.  Here ss is
 * floored at 0.1 (KS_SS_FLOOR for experiments) on the first iteration, so a
 * first correction is accepted only when a tenth of it is within the Newton
 * tolerance; later iterations use the measured rate as IDA does.  Measured
 * (bench_precision, 9 cases x rtol 1e-3 ... 1e-11, maximal path): 4-24 %
 * fewer steps, errors alike; the chain above 1.1e-10 m/s.  Floors 0.3 and 1
 * took more Newton-matrix refreshes on the flyball governor (up to 2x CPU).
 *
 * An engine may add an absolute floor per unknown (ks_newton_convergence_set_floor,
 * sim.c's attainable-accuracy floor): near a singular configuration round-off
 * in the corrections of unknowns that are zero on the solution (the couplers'
 * rates of gen fourbars --n 40: 1e-11 rad/s, 8-16 x atol at rtol 1e-10)
 * never falls below their tolerance. */
#ifndef KS_NEWTON_TEST_H
#define KS_NEWTON_TEST_H

#include <ida/ida.h>
#include <sundials/sundials_nonlinearsolver.h>

typedef struct {
  SUNNonlinearSolver nls; /* SUNDIALS' Newton iteration, owned */
  double oldnrm;          /* |δ| of the first iteration of this solve */
  double ss;              /* rate / (1 - rate) of the last iterations measured */
  double ss_floor;        /* smallest ss the first iteration uses */
  N_Vector floor;         /* absolute floor per unknown added to 1/ewt (the engine's), or NULL */
  N_Vector w;             /* the test's weights 1 / (1/ewt + floor) for the current solve */
} ks_newton_convergence;

/* Attach a Newton iteration with this convergence test to ida (y: a template vector). */
int ks_newton_convergence_attach(ks_newton_convergence *t, void *ida, N_Vector y, SUNContext ctx);

/* From now on the test's weights are 1 / (1/ewt + floor) (floor: the caller's, kept). */
int ks_newton_convergence_set_floor(ks_newton_convergence *t, N_Vector floor);

/* The Newton matrix was just refreshed: no rate is known for it yet. */
void ks_newton_convergence_matrix_updated(ks_newton_convergence *t);

/* Free the iteration (after IDAFree). */
void ks_newton_convergence_free(ks_newton_convergence *t);

#endif
