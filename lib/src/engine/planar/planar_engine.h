/* The planar engine (issue #4): the maximal-coordinate GGL DAE of a planar
 * scene (planar.h) with three coordinates per rigid body (x, y, θ in the
 * plane; v_x, v_y, ω) and two per particle, and only the in-plane constraint
 * rows of each joint (revolute 2, prismatic 2, fixed 3, distance 1, planar 0,
 * free 0). Stabilised index-2 form as the 3-D path (sim.c):
 *     F = [q̇ − v − φ_qᵀ μ ; M v̇ − f − Jᵀ λ ; J v ; φ],   J = φ_q (q̇ = v exactly),
 * on IDA with an analytic Newton matrix in a fixed CSC pattern and our KLU
 * solver. Dependent in-plane rows of loop blocks are dropped by an ordered
 * PUTD (tree rows first), as ks_rank_decide does for the 3-D rows.
 * ks_sim (sim.c) dispatches to it on the maximal path of a planar scene unless
 * ks_sim_options.no_planar; its state is mapped back to the model's maximal
 * q / v (positions with the constant offset along n, quaternion of the
 * rotation about n times the initial one), so ks_sim's columns and energies
 * work unchanged. Output rows take accelerations from the engine's own
 * acceleration-level solve at that state (ks_planar_engine_output_accelerations)
 * and, when the scene is flat (planar_loads.h), the 3-D joint loads from its
 * in-plane λ; otherwise the loads come from output.c's 3-D solve, built then. */
#ifndef KANESIM_PLANAR_ENGINE_H
#define KANESIM_PLANAR_ENGINE_H

#include "kanesim/model.h"
#include "kanesim/sim.h"
#include "model/maximal.h"
#include "model/planar.h"
#include "engine/planar/planar_rows.h"
#include "linalg/sparse.h"

typedef struct ks_planar_engine ks_planar_engine;

/* Create at the model's consistent initial state (t = 0) for the plane pl
 * (from ks_planar_detect). Returns 0 or an error (in err). */
int ks_planar_engine_create(const ks_model *m, const ks_plane *pl, const ks_sim_options *o,
                            ks_planar_engine **out, ks_error *err);

/* Integrate to tout; on failure err names the time, the IDA flag and the body or joint. */
int ks_planar_engine_advance(ks_planar_engine *pe, double tout, ks_error *err);

/* The state at the current time in maximal coordinates (q: nq, v: nv). */
void ks_planar_engine_maximal_state(const ks_planar_engine *pe, double *q, double *v);

/* Current time. */
double ks_planar_engine_time(const ks_planar_engine *pe);

/* Statistics so far (same meaning as ks_sim_stats). */
void ks_planar_engine_stats(const ks_planar_engine *pe, ks_sim_stats *st);

/* Unknowns of the DAE (3 or 2 coordinates and speeds per body, 2 per active row). */
int64_t ks_planar_engine_size(const ks_planar_engine *pe);

/* In-plane rows, and those kept after the rank decision. */
void ks_planar_engine_rows(const ks_planar_engine *pe, int *nrow, int *nactive);

/* IDA's current y and ẏ (ks_planar_engine_size each; for tests). */
const double *ks_planar_engine_y(const ks_planar_engine *pe);
const double *ks_planar_engine_yp(const ks_planar_engine *pe);

/* Residual F(t, y, ẏ) (for tests and the finite-difference check). */
void ks_planar_engine_residual(ks_planar_engine *pe, double t, const double *y, const double *yp,
                               double *F);

/* The Newton matrix ∂F/∂y + cj ∂F/∂ẏ at (t, y, ẏ): its pattern *A (owned by the
 * engine) and values val (A->nnz). */
void ks_planar_engine_newton(ks_planar_engine *pe, double t, double cj, const double *y,
                             const double *yp, const ks_csc **A, double *val);

/* The Newton-matrix pattern (fixed for the run). */
const ks_csc *ks_planar_engine_pattern(const ks_planar_engine *pe);

/* Accelerations (*acc: np, planar speeds' derivatives) and multipliers (*lam:
 * na, of the active rows) of the acceleration-level system at the output
 * state with every active row enforced; valid until the next engine call.
 * Returns 0 or KS_ERR_SINGULAR. */
int ks_planar_engine_output_accelerations(ks_planar_engine *pe, const double **acc, const double **lam);

/* The output quantities of planar mode at the current state: the maximal
 * accelerations vdot (nv) from the planar acceleration-level system and, when
 * load is set (njoint x 6), the joint loads from the in-plane multipliers (only
 * where ks_planar_engine_loads_in_plane), with the joint frames' poses at the
 * maximal coordinates q (kin: the model's maximal equations, for its pose
 * arrays). Returns 0 or KS_ERR_SINGULAR. */
int ks_planar_engine_output(ks_planar_engine *pe, const double *q, ks_maximal *kin, double *vdot, double *load);

/* Whether the 3-D joint loads follow from the in-plane multipliers alone (planar_loads.h). */
int ks_planar_engine_loads_in_plane(const ks_planar_engine *pe);

/* The engine's integrator (ida_driver.h). */
struct ks_ida_driver *ks_planar_engine_driver(ks_planar_engine *pe);

/* Free and set to NULL. */
void ks_planar_engine_free(ks_planar_engine **pe);

#endif
