/* Simulation of a compiled model: the maximal-coordinate GGL DAE integrated
 * by SUNDIALS IDA with KLU, output rows at requested times, statistics. */
#ifndef KANESIM_SIM_H
#define KANESIM_SIM_H

#include <stdio.h>

#include "kanesim/export.h"
#include "kanesim/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Formulations (CONTRACT.md --formulation). */
typedef enum {
  KS_FORMULATION_AUTO = 0,    /* the joint-coordinate path where it applies, else maximal */
  KS_FORMULATION_MAXIMAL = 1, /* maximal coordinates, sparse GGL on IDA + KLU */
  KS_FORMULATION_JOINT = 2,   /* joint coordinates, O(N) recursions */
  KS_FORMULATION_REDUCED = 3  /* joint coordinates, the loop closures eliminated at their lowest common
                                 ancestor: O(N) with many loops (the paper's reduction, per closure) */
} ks_formulation;

/* Integrators (CONTRACT.md --integrator). */
typedef enum {
  KS_INTEGRATOR_AUTO = 0, /* bdf for now: erk is not faster yet on the measured scenes; the reason
                             (ks_integrator_choose) says whether a stiffness estimate finds the scene stiff */
  KS_INTEGRATOR_BDF = 1,  /* SUNDIALS IDA's variable-order BDF on the index-2 DAE, every path */
  KS_INTEGRATOR_ERK = 2   /* SUNDIALS ARKODE's explicit Runge-Kutta (ERKStep) on the joint-coordinate
                             path's ODE, projected onto the loop closures after each step */
} ks_integrator;

/* Options of a run. */
typedef struct {
  double rtol;      /* relative tolerance (default 1e-6) */
  double atol;      /* absolute tolerance of coordinates and speeds (default 1e-8) */
  int threads;      /* OpenMP threads (default 1) */
  int reactions;    /* 1: output rows carry joint loads */
  int fd_jacobian;  /* 1: Newton matrix by coloured finite differences (fallback and oracle);
                       0: analytic (default; KS_FD_JACOBIAN=1 in the environment flips it) */
  long max_steps;   /* 0: no limit */
  double t_stop;    /* > 0: IDA never steps past it (the end time) */
  int formulation;  /* ks_formulation */
  int ordering;     /* KLU ordering of the maximal Newton matrix: 0 auto (COLAMD, the fastest
                       measured, bench/results/ordering.md), 1 metis, 2 amd, 3 colamd, 4 natural */
  volatile int *cancel; /* when set and nonzero (e.g. by a signal handler), advance stops */
  int no_planar;    /* 1: never use planar mode (3 coordinates per body) on the maximal path */
  int integrator;   /* ks_integrator (default auto); erk only on the joint-coordinate path
                       (ks_sim_create fails with KS_ERR_UNSUPPORTED otherwise) */
  int poses;        /* 1: output rows carry each body's orientation BODY.qw .. BODY.qz after BODY.z */
  int energy;       /* 1: output rows end with the kinetic and potential energy T, V */
} ks_sim_options;

/* The Newton matrix's direct solver (KLU, or the split solver on two
 * threads) on the maximal path; zero on the joint path. */
typedef struct {
  long analyses, factors, refactors, rejected, solves; /* rejected: refactorisations redone in full */
  double analyse_s, factor_s, refactor_s, solve_s;     /* wall seconds in each */
  long long lu_nnz;                                    /* entries of L + U of the last factorisation */
} ks_linsol_stats;

/* Integrator statistics. */
typedef struct {
  long steps, res_evals, jac_evals, lin_setups, newton_iters, newton_fails, error_test_fails;
  long accel_solves, colours;
  long rank_checks, rank_switches; /* loop-block rank re-decisions, rows switched off/on */
  long tolerance_relaxations;      /* restarts with a 100x looser multiplier tolerance */
  double wall_s;
  double max_position_violation, max_velocity_violation; /* over all steps, every row */
  double t;
  int formulation;  /* the one in use: KS_FORMULATION_MAXIMAL, _JOINT or _REDUCED */
  int planar;       /* 1: the maximal path ran in planar mode (issue #4) */
  long long unknowns, newton_nnz; /* the integrated DAE's unknowns; entries of its Newton matrix (0: matrix-free) */
  int ordering;     /* the Newton matrix's KLU ordering (the option's values; -1: none or KLU's own) */
  ks_linsol_stats linsol;
  int integrator;   /* the one that ran: KS_INTEGRATOR_BDF or KS_INTEGRATOR_ERK */
  long singular_projections; /* erk with loop closures: projections (after steps, at output rows) that found a
                                closure row's conditioning below 1e-3, a singular configuration whose passage
                                the explicit path may not follow (it can leave the motion's branch there) */
} ks_sim_stats;

/* The formulation `auto` picks for model m, and why (one line) into why. */
KANESIM_API int ks_formulation_choose(const ks_model *m, char *why, int nwhy);
/* "auto", "maximal", "joint". */
KANESIM_API const char *ks_formulation_name(int f);
/* The integrator `auto` picks for model m under options o (its formulation,
 * rtol and t_stop; NULL: defaults), and why (one line) into why:
 * KS_INTEGRATOR_BDF or KS_INTEGRATOR_ERK. */
KANESIM_API int ks_integrator_choose(const ks_model *m, const ks_sim_options *o, char *why, int nwhy);
/* "auto", "bdf", "erk". */
KANESIM_API const char *ks_integrator_name(int i);
/* The ordering option's value for "auto", "metis", "amd", "colamd", "natural"; -1 otherwise. */
KANESIM_API int ks_ordering_parse_name(const char *name);

typedef struct ks_sim ks_sim;

/* Default options. */
KANESIM_API void ks_sim_options_default(ks_sim_options *o);

/* Create a simulation at the model's consistent initial state (t = 0). */
KANESIM_API int ks_sim_create(const ks_model *m, const ks_sim_options *o, ks_sim **out, ks_error *err);

/* Integrate to tout (>= the current time, <= options.t_stop when set: else
 * KS_ERR_ARGUMENT) and put the state there. On failure the error names the
 * time, the integrator's flag in words and the body or joint most involved. */
KANESIM_API int ks_sim_advance(ks_sim *s, double tout, ks_error *err);

/* Current time. */
KANESIM_API double ks_sim_time(const ks_sim *s);

/* Number of output columns (t first) and the name of column i. */
KANESIM_API int ks_sim_ncolumns(const ks_sim *s);
KANESIM_API const char *ks_sim_column_name(const ks_sim *s, int i);
/* The index of the column called name (e.g. "pin4.Fy"), -1 if there is none. */
KANESIM_API int ks_sim_column_index(const ks_sim *s, const char *name);

/* The output row at the current state (ks_sim_ncolumns values). */
KANESIM_API int ks_sim_output_row(ks_sim *s, double *row, ks_error *err);
/* The same into a caller buffer of n values: KS_ERR_ARGUMENT (row untouched)
 * when n < ks_sim_ncolumns. */
KANESIM_API int ks_sim_output_row_n(ks_sim *s, double *row, int n, ks_error *err);

/* The output rows of a run to t_end every dt (what `kanesim run` writes):
 * times k dt for k = 0, 1, .. while below t_end, then t_end itself (a k dt
 * within 1e-12 of t_end, relative, is t_end). Their number into *nrows; 0, or
 * KS_ERR_ARGUMENT for dt <= 0, t_end < 0 or more rows than a double counts
 * exactly. */
KANESIM_API int ks_output_count(double t_end, double dt, long *nrows, ks_error *err);
/* Time of output row k (0 <= k < nrows) of that run. */
KANESIM_API double ks_output_time(long k, long nrows, double t_end, double dt);

/* Body b's pose at the current state: mass-centre position x (world, m) and
 * orientation quat = [w, x, y, z] (body axes -> world; [1, 0, 0, 0] for a
 * particle). b from ks_scene_body_index. */
KANESIM_API void ks_sim_body_pose(const ks_sim *s, int b, double x[3], double quat[4]);

/* Joint j's load at the current state, as its Fx..Mz columns report it: the
 * force F (N) and moment M (N m, about the child joint-frame origin) the
 * parent exerts on the child, world axes. Needs options.reactions (else
 * KS_ERR_ARGUMENT); j from ks_scene_joint_index; KS_ERR_ARGUMENT when out of
 * range; the errors of ks_sim_output_row otherwise. */
KANESIM_API int ks_sim_joint_load(ks_sim *s, int j, double F[3], double M[3], ks_error *err);

/* Maximal state at the current time: q (nq), v (nv). */
KANESIM_API const double *ks_sim_q(const ks_sim *s);
KANESIM_API const double *ks_sim_v(const ks_sim *s);

/* World position x of the point at offset (body axes, from the mass centre)
 * on body b at the current state (a particle: its position). */
KANESIM_API void ks_sim_body_point(const ks_sim *s, int b, const double offset[3], double x[3]);

/* Kinetic and potential energy at the current state. */
KANESIM_API void ks_sim_energy(ks_sim *s, double *kinetic, double *potential);

/* Statistics so far. */
KANESIM_API void ks_sim_get_stats(const ks_sim *s, ks_sim_stats *st);

/* Profiling: the median wall seconds of reps (at most 64) evaluations of the
 * integrated equations' residual and of their Newton matrix at the current
 * integrator state (-1 where the engine has no such evaluation: the joint
 * path's matrix-free Newton). Uses the integrator's own work vectors, so it
 * allocates nothing; call it between advances. Returns 0. */
KANESIM_API int ks_sim_time_evaluations(ks_sim *s, int reps, double *residual_s, double *newton_s);

/* The structure report `kanesim check` prints, as key=value lines to f:
 * bodies, joints, coordinates, constraints, redundant, dof, loop_blocks,
 * loop_closures, formulation and formulation_reason (auto's choice),
 * integrator and integrator_reason (auto's at the default tolerances), planar
 * (and planar_reason when 0), when the assembly moved a coordinate
 * assembly_q, assembly_q_unit, assembly_q_at (m->assembly_q: amount, unit,
 * column name) and the same three assembly_u* for a rate, one
 * redundant_row=JOINT.COMPONENT per dependent row. Returns 0 or KS_ERR_IO on
 * a write error. */
KANESIM_API int ks_model_report(const ks_model *m, FILE *f);

/* The same report for a simulation of m with options o (NULL: exactly
 * ks_model_report): formulation and integrator are the ones such a
 * simulation runs (the options' choice, the reason then "chosen in the
 * options (auto would pick ...)"; auto's under o's tolerances and t_stop),
 * and after them threads, rtol and atol of o. */
KANESIM_API int ks_model_report_options(const ks_model *m, const ks_sim_options *o, FILE *f);

/* The name of an ordering option value ("auto", "metis", ...; "-" for -1). */
KANESIM_API const char *ks_ordering_option_name(int ordering);

/* Free and set to NULL. */
KANESIM_API void ks_sim_free(ks_sim **s);

#ifdef __cplusplus
}
#endif

#endif
