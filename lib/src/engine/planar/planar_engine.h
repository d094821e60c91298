/* The planar engine (issue #4): the maximal-coordinate GGL DAE of a planar
 * scene (planar.h) with three coordinates per rigid body (x, y, θ in the
 * plane; v_x, v_y, ω) and two per particle, and only the in-plane constraint
 * rows of each joint (revolute 2, prismatic 2, fixed 3, distance 1, planar 0,
 * free 0). Stabilised index-2 form as the 3-D path (sim.c):
 *     F = [q̇ − v − φ_qᵀ μ ; M v̇ − f − Jᵀ λ ; J v ; φ],   J = φ_q (q̇ = v exactly),
 * on IDA with an analytic Newton matrix in a fixed CSC pattern and our KLU
 * solver. Dependent in-plane rows of loop blocks are dropped by an ordered
 * PUTD (tree rows first), as ks_rank_decide does for the 3-D rows.
 * ks_sim (sim/) takes it on the maximal path of a planar scene unless
 * ks_sim_options.no_planar; its state is mapped back to the model's maximal
 * q / v (positions with the constant offset along n, quaternion of the
 * rotation about n times the initial one), so columns and energies work
 * unchanged. Output frames take accelerations from the engine's own
 * acceleration-level solve at that state (ks_planar_engine_output_accelerations)
 * and, when the scene is flat (planar_loads.h), the 3-D joint loads from its
 * in-plane λ; otherwise the loads come from the 3-D solve (maximal_output.h), built then. */
#ifndef KANESIM_PLANAR_ENGINE_H
#define KANESIM_PLANAR_ENGINE_H

#include "kanesim/model.h"
#include "kanesim/sim.h"
#include "integrate/engine.h"
#include "model/maximal.h"
#include "model/maximal_output.h"
#include "model/planar.h"
#include "engine/planar/planar_rows.h"
#include "linalg/sparse.h"

typedef struct ks_planar_engine ks_planar_engine;

/* Create at the model's consistent initial state (t = 0) for the plane pl
 * (from ks_planar_detect) as *out (ops and data, engine.h; its integrator is
 * the caller's, created after it and freed before it); kin: the model's
 * maximal equations (the caller's, kept), for output frames in maximal
 * coordinates. Returns 0 or an error (in err). */
int ks_planar_engine_create(const ks_model *m, const ks_plane *pl, ks_maximal *kin, const ks_sim_options *o,
                            ks_engine *out, ks_error *err);

/* Unknowns of the DAE (3 or 2 coordinates and speeds per body, 2 per active row). */
int64_t ks_planar_engine_size(const ks_planar_engine *pe);

/* In-plane rows, and those kept after the rank decision. */
void ks_planar_engine_rows(const ks_planar_engine *pe, int *nrow, int *nactive);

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
 * na, of the active rows) of the acceleration-level system at the state y with
 * every active row enforced; valid until the next engine call. Returns 0 or
 * KS_ERR_SINGULAR. */
int ks_planar_engine_output_accelerations(ks_planar_engine *pe, const double *y, const double **acc,
                                          const double **lam);

/* Whether the 3-D joint loads follow from the in-plane multipliers alone (planar_loads.h). */
int ks_planar_engine_loads_in_plane(const ks_planar_engine *pe);

#endif
