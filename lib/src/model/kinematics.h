/* Rigid-body and joint kinematics in maximal coordinates: body poses from the
 * coordinate vector, joint-frame poses and twists, the relative motion each
 * joint type allows, and joint coordinates read back from body states. */
#ifndef KANESIM_KINEMATICS_H
#define KANESIM_KINEMATICS_H

#include "kanesim/model.h"

/* World pose of body b (-1: ground) from the coordinates q: mass centre r,
 * rotation R (row-major, body -> world; identity for particles). */
void ks_body_pose(const ks_model *m, const double *q, int b, double r[3], double R[9]);

/* World velocity of body b: mass-centre velocity and angular velocity in world axes. */
void ks_body_twist(const ks_model *m, const double *q, const double *v, int b, double vel[3],
                   double omw[3]);

/* World position x of the point at body-axes offset s on body b (ground, b < 0: s
 * itself), from the poses xpos / xmat of ks_body_poses. */
void ks_body_point(const double *xpos, const double *xmat, int b, const double s[3], double x[3]);

/* Poses of all bodies into xpos (nbody x 3) and xmat (nbody x 9). */
void ks_body_poses(const ks_model *m, const double *q, double *xpos, double *xmat);

/* Pose of joint j's parent (side 0) or child (side 1) frame in world:
 * origin p and axes F (row-major, frame -> world). xpos/xmat from ks_body_poses. */
void ks_joint_frame(const ks_model *m, int j, int side, const double *xpos, const double *xmat,
                    double p[3], double F[9]);

/* The same from the coordinates q (the body's pose by ks_body_pose). */
void ks_joint_frame_q(const ks_model *m, const double *q, int j, int side, double p[3], double F[9]);

/* World velocity vel of the origin of joint j's frame on side (0 parent, 1
 * child) and the angular velocity omw (world) of that side's body, at (q, v). */
void ks_joint_frame_twist(const ks_model *m, const double *q, const double *v, int j, int side,
                          double vel[3], double omw[3]);

/* Child frame relative to parent frame for joint coordinates qj: origin
 * p_rel (parent-frame axes) and axes R_rel. */
void ks_joint_relative_pose(int type, const double *qj, double p_rel[3], double R_rel[9]);

/* Relative twist for coordinates qj and rates uj: time derivative of p_rel
 * and angular velocity of the child frame relative to the parent frame, both in
 * parent-frame axes. */
void ks_joint_relative_twist(int type, const double *qj, const double *uj, double v_rel[3],
                             double w_rel[3]);

/* Joint coordinates (nq) from the two frame poses. prev (nq, may be NULL)
 * selects the continuous branch of angles and quaternion signs. */
void ks_joint_coords_from_frames(int type, const double pP[3], const double FP[9], const double pC[3],
                                 const double FC[9], const double *prev, double *qj);

/* Joint rates (nu) from the frame poses and world twists of the frame origins
 * (vP, vC: origin velocities; wP, wC: angular velocities). */
void ks_joint_rates_from_frames(int type, const double pP[3], const double FP[9], const double vP[3],
                                const double wP[3], const double pC[3], const double FC[9],
                                const double vC[3], const double wC[3], double *uj);

/* Joint j's coordinates and rates from the maximal state (q, v). */
void ks_joint_state(const ks_model *m, int j, const double *q, const double *v, const double *prev,
                    double *qj, double *uj);

/* Velocity in world of the point fixed on body b at body-axes offset s. */
void ks_point_velocity(const ks_model *m, const double *q, const double *v, int b, const double s[3],
                       double vel[3]);



/* Joint j's rates uj and accelerations aj (nu each) from the maximal state
 * (q, v) and the speed derivatives vdot (v̇ world, ω̇ body). */
void ks_joint_rates_accels(const ks_model *m, int j, const double *q, const double *v,
                           const double *vdot, double *uj, double *aj);

/* World position, velocity and acceleration of the point at body-axes offset s
 * on body b, and the body's world angular velocity and acceleration. */
void ks_point_motion(const ks_model *m, const double *q, const double *v, const double *vdot, int b,
                     const double s[3], double p[3], double vel[3], double acc[3], double omw[3],
                     double alw[3]);
#endif
