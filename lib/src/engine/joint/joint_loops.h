/* Loop-closure rows of the joint-coordinate engine (DESIGN.md §2b, issue #6
 * phase 2). The cut joints (not in the spanning tree, distance joints always)
 * keep the constraint rows of the maximal path (joint_rows.c) that the model's
 * loop-block PUTD left active (m->row_active); on the tree coordinates they are
 *   φ_c(q) = 0   and   J_c(q) u = 0,   J_c = (row Jacobian in body twists) x
 *                                            (tree partial velocities),
 * nc rows. Body twists are (ω, v at the mass centre) in world axes, so each row
 * is a pair of body wrenches: moment `ang` and force `lin` at the mass centre of
 * the joint's parent and of its child. J_c u, J_cᵀ λ and J_cᵀ μ are O(N + nc);
 * the dense J_c (nc x nu) is built at a Newton refresh only. */
#ifndef KANESIM_JOINT_LOOPS_H
#define KANESIM_JOINT_LOOPS_H

#include "engine/joint/joint_tree.h"

typedef struct {
  const ks_model *m;
  ks_jtree *T;
  int nc;              /* active closure rows */
  int *row;            /* (nc) model row index */
  int ncbody;          /* bodies that closure joints touch */
  int *cbody;          /* (ncbody) */
  double *xpos, *xmat; /* (nbody x 3), (nbody x 9) body-indexed poses (ks_row_eval's layout) */
  double *xvel, *xomw; /* (nbody x 3) mass-centre velocity, angular velocity, world */
  double *phi;         /* (nc) row values */
  double *W;           /* (nc x 12) per row: parent (ang world, lin), then child (ang, lin) */
  double *Jc;          /* (nc x nu) row-major dense J_c at the last ks_jloops_jacobian */
  double *gen;         /* (n x 6) scratch of ks_jloops_gen_force */
  double *gamma;       /* (nrow_active) J̇ v of the maximal rows (ks_jloops_bias) */
} ks_jloops;

/* Number of active closure rows of model m. */
int ks_jloops_count(const ks_model *m);

/* Set up for tree T (its model). 0 or KS_ERR_MEMORY. */
int ks_jloops_init(ks_jloops *L, ks_jtree *T);
/* The same without the dense J_c (nc x nu: the reduced formulation's many
 * closures; ks_jloops_jacobian must not be called then). */
int ks_jloops_init_rows(ks_jloops *L, ks_jtree *T);
/* Free. */
void ks_jloops_free(ks_jloops *L);

/* Row values phi and wrench coefficients W at the tree's poses (after ks_jtree_positions). */
void ks_jloops_rows(ks_jloops *L);

/* Row velocities vel (nc) = J_c u from the tree's twists (after ks_jtree_velocities and ks_jloops_rows). */
void ks_jloops_velocity(const ks_jloops *L, double *vel);

/* Add the closure loads J_cᵀ λ (λ: nc) to the tree's applied wrenches T->fext
 * (after ks_jtree_applied). */
void ks_jloops_add_forces(ks_jloops *L, const double *lam);

/* tau (nu) += J_cᵀ c (c: nc) at the current poses, by one inward sweep (O(N)). */
void ks_jloops_gen_force(ks_jloops *L, const double *c, double *tau);

/* Dense J_c (nc x nu) into L->Jc through the factorisation's motion
 * subspaces (after ks_jtree_factor and ks_jloops_rows at the same poses). */
void ks_jloops_jacobian(ks_jloops *L);

/* Row accelerations acc (nc) = J_c u̇ + J̇_c u for the tree's current
 * accelerations T->xa, T->xal (after ks_jtree_inverse_dynamics). */
void ks_jloops_accel(ks_jloops *L, double *acc);

/* Each row's free-body mobility s0 (nc): J M⁻¹ Jᵀ of the row on its two bodies
 * alone (their mass and inertia, no joints), at the poses of the last
 * ks_jloops_rows (joint_rank.h). */
void ks_jloops_free_mobility(const ks_jloops *L, double *s0);

/* Load closure joint j exerts on its child (F world, M world about the child
 * frame origin; the maximal path's convention, output.c) from the multipliers
 * lam (nc) of its active rows; its dependent rows carry none. After ks_jloops_rows. */
void ks_jloops_joint_load(const ks_jloops *L, int j, const double *lam, double F[3], double M[3]);

#endif
