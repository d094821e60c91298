/* Recursions of the joint-coordinate engine on a spanning tree (DESIGN.md §2b):
 * positions, velocities and accelerations outward from the root, Kane's
 * generalized inertia and active forces accumulated inward (inverse dynamics,
 * never forming M), and the articulated-body factorisation of the joint-space
 * inertia M(q) with O(N) solves M x = τ.
 *
 * Nodes are the bodies in breadth-first tree order (m->tree_order), so a
 * node's parent comes before it. Each node carries the coordinates of the
 * joint that places it (or a floating root's own 6-DOF coordinates).
 *
 * Generalized coordinates q: per node, in scene conventions of its joint,
 * nodes in tree order. A node's coordinates are nlin "linear" ones first
 * (angles and displacements, q̇ = u) and then, for spherical, free and
 * floating roots, a quaternion p (4 coordinates, 3 speeds ω, q̇ = ½ p ⊗ (0, ω)).
 * Floating root: q = [r (mass centre, world), p (body -> world)], u = [v world,
 * ω body axes], the maximal coordinates of that body; a floating particle:
 * q = r, u = v. Particles placed by a tree joint are not supported (the joint's
 * rotations would carry no inertia).
 *
 * World-frame spatial vectors, angular part first: motion (ω, v at a point),
 * force (moment about the point, force). Each node's are referred to its own
 * mass centre, so no moment arm grows with the size of the mechanism.
 *
 * Planar mode (T->planar, issue 16 item 3): when the model is planar
 * (m->planar) and every node's joint keeps its body in the plane (revolute,
 * prismatic, planar or fixed, its subspace in the plane to 1e-12), velocities,
 * inverse dynamics, the factorisation, its solves and the point helpers run
 * on 3-component planar spatial vectors in the plane's axes (m->plane: n, e1,
 * e2): motion (ω·n, v·e1, v·e2), force (moment·n, F·e1, F·e2), inertia
 * diag(I_nn, m, m) at the mass centre (T->pl). The 3-D results the engine,
 * the loops and the outputs read stay filled: poses (xR, xr, FP, oC), the
 * 6-D subspaces S and Sf, twists xw, xv and accelerations xal, xa (exactly in
 * the plane), fext; only the 3-D subtree wrenches wsub are left to
 * ks_jtree_loads, the joint loads' one pass. In exact arithmetic the two modes
 * agree: out-of-plane moments of the inertia products and of the bodies'
 * heights along n, and forces along n, have no component on a planar
 * subspace. */
#ifndef KANESIM_JOINT_TREE_H
#define KANESIM_JOINT_TREE_H

#include "kanesim/model.h"

/* Node type for a floating root (a body no tree joint places). */
#define KS_JTREE_ROOT (-1)
/* Node type for a particle no tree joint places: q = r (mass centre, world),
 * u = v (world), three translations; its axes stay the world's. */
#define KS_JTREE_PARTICLE (-2)

typedef struct {
  const ks_model *m;
  int n;                /* nodes = bodies */
  int nq, nu, nquat;    /* generalized coordinates, speeds, quaternions */
  int nmax_u;           /* largest node nu */
  int qdot_identity;    /* 1: no quaternions, q̇ = u entry for entry */

  /* per node, tree order */
  int *node_body;       /* (n) body */
  int *node_parent;     /* (n) parent node, -1: ground (or none for a floating root) */
  int *node_joint;      /* (n) tree joint, -1: floating root */
  int *node_type;       /* (n) ks_joint_type, KS_JTREE_ROOT for a floating root */
  int *node_rev;        /* (n) 1: tree goes from the joint's child body to its parent body */
  int *node_qadr;       /* (n) first coordinate in q */
  int *node_uadr;       /* (n) first speed in u */
  int *node_nq, *node_nu; /* (n) */
  int *node_nlin;       /* (n) coordinates with q̇ = u before the quaternion */
  int *node_quat;       /* (n) index of its quaternion (0..nquat-1), -1: none */
  int *node_frame_id;   /* (n) bit 0: parent frame axes = body axes, bit 1: child frame axes = body axes */
  int *node_idiag;      /* (n) 1: the body's inertia (body axes) is diagonal */
  int *body_node;       /* (nbody) node of each body */
  int *joint_node;      /* (njoint) node each joint places (the tree child's) */
  int *quat_node;       /* (nquat) node of each quaternion */

  /* position stage (ks_jtree_positions) */
  double *qpos;         /* (nq) the coordinates of the poses below */
  double *xR;           /* (n x 9) body -> world */
  double *xr;           /* (n x 3) mass centre, world */
  double *FP;           /* (n x 9) axes of the node joint's parent frame, world */
  double *oC;           /* (n x 3) origin of the node joint's child frame, world */
  double *dPC;          /* (n x 3) oC minus the parent frame origin, world */
  double *Sw, *Sv;      /* (n x 18) joint subspace in parent-frame axes: column k of the
                           relative angular velocity and origin velocity per unit u_k (3 each) */
  double *S;            /* (n x 36) motion subspace at the mass centre, world: column k
                           (6 doubles, ω then v) is the body's twist per unit u_k */

  /* velocity stage (ks_jtree_velocities) */
  double *xw, *xv;      /* (n x 3) angular velocity and mass-centre velocity, world */
  int have_pos, have_vel; /* ks_jtree_positions has run; ks_jtree_velocities since */
  double *uvel;         /* (nu) the speeds of the twists below */
  double *ww, *pw;      /* (n x 3) relative angular velocity and frame-origin velocity of the
                           joint, world axes (F_P Sw u, F_P Sv u) */

  /* acceleration and inverse dynamics (ks_jtree_inverse_dynamics) */
  double *xal, *xa;     /* (n x 3) angular and mass-centre acceleration, world */
  double *fext;         /* (n x 6) applied moment about the mass centre and force, world */
  double *wsub;         /* (n x 6) Σ over the node's subtree of (inertia wrench − applied
                           wrench): the load the tree parent exerts on the subtree through the
                           node's joint; moment about the node's mass centre, then force */

  /* articulated-body factorisation (ks_jtree_factor) */
  double *IA;           /* (n x 36) articulated inertia at the mass centre (row-major 6x6) */
  double *U;            /* (n x 36) IA S (6 x nu, column k at 6k) */
  double *Dinv;         /* (n x 36) (Sᵀ IA S)⁻¹ (nu x nu row-major) */
  double *Sf;           /* (n x 36) the motion subspaces the factorisation was made with */
  double *dpar;         /* (n x 3) mass centre minus the tree parent's, at the factorisation */
  double *xrf;          /* (n x 3) mass centres at the factorisation */
  double *pb;           /* (n x 6) solve scratch: bias forces (all zero between solves) */
  double *acc;          /* (n x 6) solve scratch: accelerations */
  double *tmpu;         /* (nu) solve scratch */
  long nfactor, nsolve; /* counters */

  /* planar mode (allocated when the tree can take it, planar_ok) */
  int planar_ok;        /* 1: the model and every node are planar (ks_jtree_set_planar may turn it on) */
  int planar;           /* 1: the recursions run on planar quantities */
  int wsub_stale;       /* 1: wsub is not that of the last inverse dynamics (ks_jtree_loads) */
  struct {
    double n[3], e1[3], e2[3]; /* the plane (m->plane) */
    double *Inn;        /* (n) nᵀ I n, the inertia about the normal */
    double *S, *Sf;     /* (n x 9) planar motion subspace: column k at 3k (ω·n, v·e1, v·e2);
                           Sf: at the factorisation */
    double *r, *rf;     /* (n x 2) mass centre in the plane's axes; rf: at the factorisation */
    double *arm;        /* (n x 2) mass centre minus the joint's child-frame origin oC */
    double *w, *v;      /* (n), (n x 2) twist: ω·n, mass-centre velocity */
    double *rel;        /* (n x 3) the joint's relative twist S u */
    double *al, *a;     /* (n), (n x 2) angular and mass-centre acceleration */
    double *W;          /* (n x 3) planar subtree wrenches (as wsub) */
    double *IA, *U, *Dinv; /* (n x 9) articulated inertia (3x3), IA S (3 x nu), (Sᵀ IA S)⁻¹ */
    double *dpar;       /* (n x 2) mass centre minus the tree parent's, at the factorisation */
    double *pb, *acc;   /* (n x 3) solve scratch (pb all zero between solves) */
  } pl;
} ks_jtree;

/* Build the tree layout of model m (its spanning tree; particles only as floating roots).
 * Planar mode is on when the tree can take it (planar_ok). */
int ks_jtree_init(ks_jtree *T, const ks_model *m);
/* Planar mode on (when planar_ok) or off: the 3-D recursions; returns T->planar.
 * Invalidates the stages: positions must run again. */
int ks_jtree_set_planar(ks_jtree *T, int on);
/* Free it. */
void ks_jtree_free(ks_jtree *T);

/* Poses, joint frames and motion subspaces at coordinates q (nq). */
void ks_jtree_positions(ks_jtree *T, const double *q);
/* Twists at speeds u (nu), after ks_jtree_positions. */
void ks_jtree_velocities(ks_jtree *T, const double *q, const double *u);
/* Applied wrenches (gravity, joint torques, springs) into fext, after ks_jtree_velocities. */
void ks_jtree_applied(ks_jtree *T, double t);
/* Accelerations for speed derivatives ud (nu), then inverse dynamics: tau (nu) =
 * M(q) ud + C(q, u) − f(t, q, u) and the subtree wrenches wsub; after ks_jtree_applied. */
void ks_jtree_inverse_dynamics(ks_jtree *T, const double *q, const double *u, const double *ud,
                               double *tau);

/* Articulated-body factorisation of M(q), after ks_jtree_positions. Returns 0
 * or KS_ERR_SINGULAR (a joint with no inertia outboard). */
int ks_jtree_factor(ks_jtree *T);
/* x = M⁻¹ tau (nu each; x may alias tau), after ks_jtree_factor. */
void ks_jtree_solve(ks_jtree *T, const double *tau, double *x);

/* Velocity (world) of the point at world position x fixed on body b (-1: ground,
 * zero) for speeds u, through the factorisation's motion subspaces: v = J_x u. */
void ks_jtree_point_velocity_f(const ks_jtree *T, int b, const double x[3], const double *u, double v[3]);
/* Angular velocity (world) of body b (-1: zero) for speeds u, through the
 * factorisation's motion subspaces. */
void ks_jtree_body_omega_f(const ks_jtree *T, int b, const double *u, double w[3]);
/* tau += J_xᵀ F: the generalized force of force F (world) at world point x on body b,
 * through the factorisation's motion subspaces. */
void ks_jtree_point_force_f(const ks_jtree *T, int b, const double x[3], const double F[3], double *tau);

/* 1 when the poses are those at q (qpos) and, u not NULL, the twists those at speeds u. */
int ks_jtree_at(const ks_jtree *T, const double *q, const double *u);

/* Forward dynamics at (t, q, u): ud = M⁻¹ (f − C). Leaves wsub holding the joint
 * loads of that motion. Returns 0 or KS_ERR_SINGULAR. */
int ks_jtree_forward_dynamics(ks_jtree *T, double t, const double *q, const double *u, double *ud);

/* The 3-D subtree wrenches wsub of the last inverse dynamics (or forward
 * dynamics), for ks_jtree_joint_load: the 3-D recursions leave them (nothing
 * to do), planar mode computes them here from its accelerations. */
void ks_jtree_loads(ks_jtree *T);

/* Load node i's joint carries, as the contract reports it for that joint: force
 * (world) and moment (world, about the joint's child-frame origin) that the
 * joint's parent body exerts on its child body, applied joint torques excluded.
 * After ks_jtree_inverse_dynamics (or forward dynamics) and ks_jtree_loads. */
void ks_jtree_joint_load(const ks_jtree *T, int i, double F[3], double M[3]);

/* Node i's spatial inertia at its mass centre, world axes (row-major 6x6), at the current poses. */
void ks_jtree_body_inertia(const ks_jtree *T, int i, double IA[36]);
/* out += Xᵀ I X: spatial inertia I (row-major 6x6, symmetric) at point B moved to point A, d = B − A. */
void ks_jtree_inertia_shift_add(double out[36], const double I[36], const double d[3]);
/* The same for a planar inertia (3x3: ω·n, v·e1, v·e2), d in the plane's axes. */
void ks_jtree_planar_shift_add(double out[9], const double I[9], const double d[2]);
/* Ainv = A⁻¹ for symmetric positive definite A (n x n, n <= 6) by Cholesky; 0, or 1 when not positive definite. */
int ks_jtree_spd_inverse(double *Ainv, const double *A, int n);

/* q̇ = K(q) u (nq): identity on angles and displacements, ½ p ⊗ (0, ω) on quaternions. */
void ks_jtree_qdot(const ks_jtree *T, const double *q, const double *u, double *qdot);

#endif
