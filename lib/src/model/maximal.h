/* The maximal-coordinate engine: the Kane equations with multipliers of every
 * body (v world, ω body), the active constraint rows, their stabilised index-2
 * (GGL) residual for IDA, and the acceleration-level solve used for
 * consistent starts and for recovery of accelerations and loads.
 *
 * IDA unknowns y = [q (nq) | v (nv) | λ (nrow_active) | μ (nrow_active + nquat)]. */
#ifndef KANESIM_MAXIMAL_H
#define KANESIM_MAXIMAL_H

#include "kanesim/model.h"
#include "model/kkt.h"

typedef struct {
  const ks_model *m;
  int64_t ny, off_v, off_lam, off_mu;
  double *xpos, *xmat;   /* (nbody x 3), (nbody x 9) poses */
  double *xvel, *xomw;   /* (nbody x 3) mass-centre velocity, angular velocity (world) */
  double *phi;           /* (nrow_active) */
  double *rowJ;          /* (nrow_active x 12) */
  double *gamma;         /* (nrow_active) J̇ v */
  double *force;         /* (nv) applied generalised forces */
  double *rhs;           /* (nv + nrow_active) */
  ks_kkt kkt;
  long nkkt;             /* acceleration-level solves done */
  int *row_on;           /* (nrow_active) 1: enforced; 0: switched off while the loop
                            block is near a rank change (its λ, μ rows become λ = 0, μ = 0) */
} ks_maximal;

/* Allocate the workspaces for model m. */
int ks_maximal_init(ks_maximal *e, const ks_model *m);
/* Free them. */
void ks_maximal_free(ks_maximal *e);

/* Poses and twists of all bodies into e's workspace. */
void ks_maximal_kinematics(ks_maximal *e, const double *q, const double *v);
/* Active rows at the current poses: phi, rowJ (after ks_maximal_kinematics). */
void ks_maximal_rows(ks_maximal *e);
/* J̇ v of the active rows (after ks_maximal_kinematics). */
void ks_maximal_gamma(ks_maximal *e);
/* Joint torque k (a KS_FORCE_JOINT_TORQUE force) on its joint's parent frame
 * FP (world): the axis ax it acts along, FP's x for a planar joint, z
 * otherwise; 1 when it drives a translation (prismatic, cylindrical, planar
 * joints: a force along ax), 0 a rotation (a moment about ax). */
int ks_joint_torque_axis(const ks_model *m, int k, const double FP[9], double ax[3]);
/* Joint torque k as the wrenches on its joint's parent (side 0) and child
 * (side 1), both at the child frame's origin (world): the value along the
 * axis as F[1] or M[1] (the other zero), and F[0] = -F[1], M[0] = -M[1]. */
void ks_joint_torque_wrench(const ks_model *m, int k, const double FP[9], double F[2][3], double M[2][3]);
/* Applied generalised forces f(t, q, v) into e->force (after kinematics). */
void ks_maximal_forces(ks_maximal *e, double t, const double *q, const double *v);

/* Accelerations vdot (nv) and multipliers lambda (nrow_active) of the
 * acceleration-level system at (t, q, v). */
int ks_maximal_accelerations(ks_maximal *e, double t, const double *q, const double *v, double *vdot,
                             double *lambda);

/* GGL residual F(t, y, yp) (ny). */
void ks_maximal_residual(ks_maximal *e, double t, const double *y, const double *yp, double *F);

/* Kinetic and potential (gravity + springs) energy at (q, v). */
void ks_maximal_energy(ks_maximal *e, const double *q, const double *v, double *kinetic,
                       double *potential);

/* Largest |φ| (lengths; angular rows times the length scale) and |J v| of all
 * rows, dependent ones included, at (q, v). */
void ks_maximal_violation(ks_maximal *e, const double *q, const double *v, double *pos, double *vel);

#endif
