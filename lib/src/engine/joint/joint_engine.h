/* The joint-coordinate engine (DESIGN.md §2b, issue #6): Kane's equations in
 * the coordinates of the spanning-tree joints, O(N) recursions for the
 * residual and the Newton solves, on IDA with a custom SUNLinearSolver.
 * Loop closures: the active rows of the cut joints as GGL constraint rows on the
 * tree coordinates (joint_loops.h). It shares the model, the output columns and
 * the conventions of the maximal engine, behind the engine interface
 * (engine.h); ks_sim (sim/) takes it when the formulation is "joint" (or
 * "auto" picks it). */
#ifndef KANESIM_JOINT_ENGINE_H
#define KANESIM_JOINT_ENGINE_H

#include "kanesim/model.h"
#include "kanesim/sim.h"
#include "integrate/engine.h"
#include "model/maximal.h"
#include "model/maximal_output.h"

typedef struct ks_joint_engine ks_joint_engine;

/* Whether the engine can simulate model m (trees, loop closures as constraint
 * rows, particles as floating roots); when not, why (one line, no "error:"
 * prefix, e.g. "1200 loop-closure rows: the dense ... closure Jacobian is too
 * large") into why. */
int ks_joint_engine_supports(const ks_model *m, char *why, int nwhy);

/* Create at the model's consistent initial state (m->q0, m->v0, t = 0) as
 * *out (ops and data, engine.h; its integrator is the caller's, created after
 * it and freed before it); kin: the model's maximal equations (the caller's,
 * kept) for the minimum-norm loads of scenes with dependent rows. Output
 * frames: each joint's coordinates, rates and accelerations (tree joints from
 * the tree coordinates, closure joints from the bodies' maximal state), each
 * body's mass centre and the joint loads from the tree's forward dynamics.
 * Returns 0, KS_ERR_UNSUPPORTED (with the reason in err) or another error. */
int ks_joint_engine_create(const ks_model *m, ks_maximal *kin, const ks_sim_options *o, ks_engine *out,
                           ks_error *err);

/* The fastest rate ω_max (1/s) of model m's spring-dampers on the tree's
 * inertia at the initial state, for the integrator choice (sim/): per spring,
 * the relative mobility G = J M⁻¹ Jᵀ (3x3) of its two points through the
 * articulated-body factorisation, the damped oscillator along the line (1/m =
 * dᵀ G d) and the tension's stiffness across it against G's largest
 * eigenvalue; loop closures left out (they only take mobility away: an upper
 * bound). *force: the force element of the fastest (-1: no springs). Returns
 * 0 or KS_ERR_MEMORY / KS_ERR_SINGULAR. */
int ks_joint_engine_fast_rate(const ks_model *m, double *omega, int *force);

/* The most closure rows the loop elimination keeps open at any node of m's
 * spanning tree (joint_elim.h's wmax: its cost grows with the cube), from the
 * symbolic analysis alone; 0 without closures, −1 when out of memory. */
int ks_joint_engine_elim_width(const ks_model *m);

/* Newton matrix: a ks_jnewton_mode of joint_linsol.h (default KS_JNEWTON_RECURSIVE_EVERY,
 * the O(N) approximate one at every iterate; KS_JNEWTON_DENSE_FD the exact dense one, small N only),
 * before the integrator is created. The environment variable
 * KS_JOINT_NEWTON=recursive|every|dense sets it at create (experiments).
 * Returns 0, KS_ERR_ARGUMENT or KS_ERR_MEMORY. */
int ks_joint_engine_set_newton(ks_joint_engine *je, int mode);

#endif
