/* Experiment knobs: settings of the numerics that are not options of a run
 * (ks_sim_options) but were measured to choose the defaults, and stay
 * reachable for experiments through the environment. This file and
 * tuning.c are the only place the library reads the environment
 * (ks_tuning_from_env); every module takes its knobs from a ks_tuning.
 *
 *   variable              field               default   what it changes
 *   KS_FD_JACOBIAN        fd_jacobian         0         1: the maximal Newton matrix by coloured finite
 *                                                       differences (ks_sim_options.fd_jacobian's default)
 *   KS_ATOL_LAM           atol_lam            rtol      λ's absolute tolerance per unit force scale
 *   KS_ATOL_MU            atol_mu             1e6       μ's absolute tolerance per unit length scale
 *   KS_H_LAM              h_lam               1e-6      steps below h_lam x the run scale λ's weights by h (0: off)
 *   KS_NLCONV             nlconv              IDA's     IDASetNonlinConvCoef
 *   KS_DCJ                dcj                 IDA's     IDASetDeltaCjLSetup
 *   KS_NOSCALE            noscale             0         1: IDASetLinearSolutionScaling off
 *   KS_IDA_TEST           ida_test            0         1: IDA's own Newton convergence test (newton_convergence.h)
 *   KS_SS_FLOOR           ss_floor            0.1       the convergence test's floor on its rate estimate
 *   KS_TAU_OFF, KS_TAU_ON tau_off, tau_on     5e-2, 6e-2  the 3-D rank monitor's hysteresis band
 *   KS_RANK_HOLD          rank_hold           30        checks a switched loop row keeps its state (3-D, planar)
 *   KS_RANK_DENSE_LIMIT   rank_dense_limit    4e4       largest loop block (entries) a one-time dense PUTD takes (dense_limits.h)
 *   KS_KLU_INITMEM        klu_initmem         3         KLU's first L + U allocation in units of nnz(A)
 *   KS_KLU_INT32_LIMIT    klu_int32_limit     2^31 - 2  largest n, nnz or L + U estimate on KLU's 32-bit path
 *   KS_SPLIT              split               auto      1 / 0: the split solver always / never
 *   KS_OMP_VECTORS        omp_vectors         auto      1 / 0: OpenMP / serial IDA vectors on > 1 thread
 *   KS_JOINT_NEWTON       joint_newton        every     recursive | every | dense: the joint path's Newton matrix
 *   KS_JOINT_REFRESH      joint_refresh       1         steps a joint-path M(q) may be old
 *   KS_JOINT_ATOL_LAM     joint_atol_lam      1         factor on the joint path's λ tolerance
 *   KS_JOINT_NOISE_K      joint_noise_k       100       the joint path's noise-floor factor near singular loops
 *   KS_JOINT_RHO_LAM      joint_rho_lam       2.5e-3    conditioning below which λ's weights scale (joint_rank.h)
 *   KS_JOINT_SPRINGS      joint_springs       1         0: the joint Newton matrix leaves springs out
 *   KS_JOINT_HFULL        joint_hfull         0         1: the closure rows' full Hessian terms in Newton
 *   KS_JOINT_DENSE_DROP   joint_dense_drop    ""        blocks (lam_q, u_q, q_q, u_u) zeroed in the dense matrix
 *   KS_JOINT_PLANAR       joint_planar        1         0: the 3-D tree recursions on planar models too (joint_tree.h)
 *   KS_ERK_TABLE          erk_table           auto      an ARKODE_ERKTableID, or -2: Merson 4(5) (erk_driver.c)
 *   KS_ERK_ADAPT          erk_adapt           ARKODE's  ERKStepSetAdaptivityMethod's method (0 PID .. 5)
 */
#ifndef KANESIM_TUNING_H
#define KANESIM_TUNING_H

#include <stdint.h>

typedef struct ks_tuning {
  int fd_jacobian;
  double atol_lam;         /* NaN: rtol */
  double atol_mu, h_lam;
  double nlconv, dcj;      /* NaN: IDA's own */
  int noscale, ida_test;
  double ss_floor;
  double tau_off, tau_on;
  int rank_hold;
  double rank_dense_limit; /* NaN: KS_DENSE_ONCE_LIMIT (dense_limits.h) */
  double klu_initmem;
  int64_t klu_int32_limit;
  int split, omp_vectors;  /* -1: by size and threads; 0, 1: forced */
  int joint_newton;        /* -1: the default; 0 recursive, 1 every, 2 dense (ks_jnewton_mode's values, joint_linsol.h) */
  int joint_refresh;
  double joint_atol_lam, joint_noise_k, joint_rho_lam;
  int joint_springs, joint_hfull;
  char joint_dense_drop[64];
  int joint_planar;        /* 0: planar models on the 3-D recursions */
  int erk_table;           /* -1: ks_erk_default_table; -2: Merson 4(5); else an ARKODE_ERKTableID */
  int erk_adapt;           /* -1: ARKODE's default controller */
} ks_tuning;

/* The knobs: defaults, replaced by the KS_* variables set in the environment now. */
ks_tuning ks_tuning_from_env(void);

#endif
