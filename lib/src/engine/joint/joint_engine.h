/* The joint-coordinate engine (DESIGN.md §2b, issue #6): Kane's equations in
 * the coordinates of the spanning-tree joints, O(N) recursions for the
 * residual and the Newton solves, on IDA with a custom SUNLinearSolver.
 * Loop closures: the active rows of the cut joints as GGL constraint rows on the
 * tree coordinates (joint_loops.h). It shares the model, the output columns and
 * the conventions of the maximal engine; ks_sim (sim.c) dispatches to it when the formulation is "joint"
 * (or "auto" picks it). */
#ifndef KANESIM_JOINT_ENGINE_H
#define KANESIM_JOINT_ENGINE_H

#include "kanesim/model.h"
#include "kanesim/sim.h"
#include "model/output_frame.h"

typedef struct ks_joint_engine ks_joint_engine;

/* Whether the engine can simulate model m (trees, loop closures as constraint
 * rows, particles as floating roots); when not, why (one line, no "error:"
 * prefix, e.g. "1200 loop-closure rows: the dense ... closure Jacobian is too
 * large") into why. */
int ks_joint_engine_supports(const ks_model *m, char *why, int nwhy);

/* Create at the model's consistent initial state (m->q0, m->v0, t = 0).
 * Returns 0, KS_ERR_UNSUPPORTED (with the reason in err) or another error. */
int ks_joint_engine_create(const ks_model *m, const ks_sim_options *o, ks_joint_engine **out,
                           ks_error *err);

/* Integrate to tout; on failure err names the time, the IDA flag and the joint. */
int ks_joint_engine_advance(ks_joint_engine *je, double tout, ks_error *err);

/* The output quantities at the current time into f (model/output_frame.h):
 * each joint's coordinates, rates and accelerations (tree joints from the tree
 * coordinates, closure joints from the bodies' maximal state), each body's
 * mass centre and, when f->load is set, each joint's load on the child (world
 * axes, moment about the child joint-frame origin); sim/output.c makes the row. */
int ks_joint_engine_output_frame(ks_joint_engine *je, ks_output_frame *f, ks_error *err);

/* The current state in maximal coordinates (q: nq, v: nv, as ks_model lays them out). */
void ks_joint_engine_maximal_state(ks_joint_engine *je, double *q, double *v);

/* Statistics so far (same meaning as ks_sim_stats). */
void ks_joint_engine_stats(const ks_joint_engine *je, ks_sim_stats *st);

/* Current time (of the state output_frame and maximal_state report). */
double ks_joint_engine_time(const ks_joint_engine *je);

/* Newton matrix: a ks_jnewton_mode of joint_linsol.h (default KS_JNEWTON_RECURSIVE,
 * the O(N) approximate one; KS_JNEWTON_DENSE_FD the exact dense one, small N only).
 * The environment variable KS_JOINT_NEWTON=recursive|every|dense sets it at create
 * (experiments). Returns 0, KS_ERR_ARGUMENT or KS_ERR_MEMORY. */
int ks_joint_engine_set_newton(ks_joint_engine *je, int mode);

/* The engine's integrator (ida_driver.h). */
struct ks_ida_driver *ks_joint_engine_driver(ks_joint_engine *je);

/* Free and set to NULL. */
void ks_joint_engine_free(ks_joint_engine **je);

#endif
