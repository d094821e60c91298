/* The compiled model: everything that does not change while simulating.
 * Sizes first, then flat arrays <object>_<field> with their shapes; -1 means
 * "none" (the ground body). Built once from a scene by ks_model_compile. */
#ifndef KANESIM_MODEL_H
#define KANESIM_MODEL_H

#include "kanesim/export.h"
#include "kanesim/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Constraint-row primitives (see joint_rows.c). */
typedef enum {
  KS_ROW_TRANSLATION = 0, /* (p_C - p_P) . e_i(P): frame origins along a parent-frame axis */
  KS_ROW_ANGULAR = 1,     /* e_i(P) . e_j(C): two frame axes kept perpendicular */
  KS_ROW_DISTANCE = 2     /* (|p_C - p_P|² - L²) / (2L): a rigid massless link */
} ks_row_kind;

/* Load component a constraint row carries, in the parent joint frame. */
typedef enum { KS_COMP_FX = 0, KS_COMP_FY, KS_COMP_FZ, KS_COMP_MX, KS_COMP_MY, KS_COMP_MZ } ks_comp;

/* The assembly's largest change of one joint coordinate (ks_model.assembly_q)
 * or rate (assembly_u) against the scene's q0 / u0. Changes are compared in
 * their units, lengths divided by the model's length_scale; a quaternion's
 * four components count as one coordinate, its change the angle of the
 * rotation between the given and the assembled orientation. */
typedef struct ks_adjustment {
  double amount;    /* |assembled - given| in unit (>= 0) */
  int joint;        /* the joint, -1: no coordinate (rate) changed by more than 1e-10 (lengths: 1e-10 length_scale) */
  int coord;        /* 0-based index into the joint's q0 (u0); a quaternion: its first component */
  int ncoord;       /* 1, or 4 for a quaternion's angle */
  const char *unit; /* "rad" or "m" (q), "rad/s" or "m/s" (u); "" when joint is -1 */
} ks_adjustment;

typedef struct ks_model {
  /* sizes */
  int nbody;        /* bodies, ground excluded */
  int njoint;       /* joints */
  int nforce;       /* force elements */
  int nq;           /* maximal position coordinates: 7 per rigid body (r, quaternion), 3 per particle */
  int nv;           /* maximal speeds: 6 per rigid body (v world, omega body), 3 per particle */
  int nrow;         /* all joint constraint rows (what `check` calls constraints) */
  int nrow_active;  /* rows kept after removing the dependent ones */
  int nquat;        /* rigid bodies: one quaternion-norm row each */
  int nblock;       /* loop blocks (biconnected components with a cycle) */
  int ndof;         /* mobility: nv - nrow_active */

  const ks_scene *scene; /* names, as written (not owned) */
  double gravity[3];
  double length_scale;   /* a length of the mechanism: divides moments in norms and tolerances */

  /* bodies */
  double *body_mass;     /* (nbody) */
  double *body_inertia;  /* (nbody x 9) about the mass centre, body axes, row-major */
  double *body_invinertia; /* (nbody x 9) */
  int *body_particle;    /* (nbody) 1: point mass, no orientation */
  int *body_qadr;        /* (nbody) offset of r (then quaternion) in q */
  int *body_vadr;        /* (nbody) offset of v (then omega) in the speeds */
  int *body_quatrow;     /* (nbody) index of its quaternion-norm row, -1 for particles */
  int *body_tree_joint;  /* (nbody) joint that places it in the spanning tree, -1: none */
  int *body_tree_parent; /* (nbody) body it hangs from in the tree (-1 ground), -2: not in the tree */
  int *tree_order;       /* (nbody) bodies in breadth-first order from the ground; unattached last */
  int ntree;             /* bodies placed by the tree */
  int tree_width;        /* elimination width of the tree: the most loop-closure rows open at once in a
                            tip-to-base sweep (the joint path's loop elimination costs its cube a node) */

  /* joints */
  int *joint_type;       /* (njoint) ks_joint_type */
  int *joint_parent;     /* (njoint) body or -1 */
  int *joint_child;      /* (njoint) body or -1 */
  double *joint_ppos;    /* (njoint x 3) parent frame origin in parent body axes */
  double *joint_prot;    /* (njoint x 9) parent frame axes in parent body axes (row-major) */
  double *joint_cpos;    /* (njoint x 3) */
  double *joint_crot;    /* (njoint x 9) */
  double *joint_length;  /* (njoint) distance joints: link length */
  int *joint_rowadr;     /* (njoint) first row in the full row list */
  int *joint_nrow;       /* (njoint) its rows */
  int *joint_in_tree;    /* (njoint) 1: spanning-tree joint, 0: loop closure */
  int *joint_reversed;   /* (njoint) tree joints traversed from child to parent */
  int *joint_block;      /* (njoint) loop block, -1: not in a loop */
  int *joint_nq;         /* (njoint) */
  int *joint_nu;         /* (njoint) */

  /* rows */
  int *row_joint;        /* (nrow) */
  int *row_kind;         /* (nrow) ks_row_kind */
  int *row_axis;         /* (nrow x 2) axis indices i (parent) and j (child) */
  int *row_comp;         /* (nrow) ks_comp label */
  int *row_active;       /* (nrow) index among active rows, -1: dependent (dropped) */
  int *active_row;       /* (nrow_active) full row index */

  /* loop blocks */
  int *block_rowadr;     /* (nblock+1) CSR into block_rows */
  int *block_rows;       /* rows of each block, tree rows first */
  int *block_rank;       /* (nblock) */

  /* forces */
  int *force_type;       /* (nforce) */
  int *force_joint;      /* (nforce) */
  double *force_value;   /* (nforce) */
  int *force_body;       /* (nforce x 2) */
  double *force_point;   /* (nforce x 6) */
  double *force_spring;  /* (nforce x 3) stiffness, damping, rest length */

  /* initial state (consistent), maximal coordinates */
  double *q0;            /* (nq) */
  double *v0;            /* (nv) */
  double max_adjustment; /* largest change of a joint coordinate or rate against q0/u0, units mixed */
  int adjust_joint;      /* the joint of that change, -1: none */
  ks_adjustment assembly_q; /* the largest change of a coordinate, in its unit */
  ks_adjustment assembly_u; /* the largest change of a rate */

  /* structure, recorded once by the compile for the formulation choice, the
   * engines and `kanesim check` (model/structure.h) */
  int nclosure_row;      /* active rows of joints outside the spanning tree (the joint path's loop closures) */
  int planar;            /* 1: every joint, body, force and the initial state keep all motion in planes */
  double plane[9];       /* when planar: the unit normal n, in-plane axes e1, e2 (e1 x e2 = n), world */
  char planar_why[192];  /* when not planar: what breaks it (one line) */
  int joint_path;        /* 1: the joint-coordinate engine can simulate the model */
  char joint_path_why[192]; /* when it cannot: why (one line) */
} ks_model;

/* Compile a validated scene into a model: topology, consistent initial state,
 * loop-block rank. The scene must outlive the model. */
KANESIM_API int ks_model_compile(const ks_scene *scene, ks_model **out, ks_error *err);

/* Free a model and set the pointer to NULL. */
KANESIM_API void ks_model_free(ks_model **m);

/* Whether every joint, body, force and the initial state of m keep all motion
 * in parallel planes (planar mode, three coordinates a body on the maximal
 * path): 1, or 0 and one line saying what breaks it into why (may be NULL). */
KANESIM_API int ks_model_planar(const ks_model *m, char *why, int nwhy);

/* The name of adjustment a's coordinate as the output columns name it
 * (rate 0: of m->assembly_q's kind, "crank.q", "ball.q1..q4"; rate 1: "crank.u",
 * "slider.u2") into buf (size n); "" when a->joint is -1. Returns buf. */
KANESIM_API const char *ks_adjustment_coord_name(const ks_model *m, const ks_adjustment *a, int rate, char *buf,
                                                 int n);

/* The assembly's warning (one line, no "warning: " prefix) into buf (size n):
 * "FILE: the initial state was not consistent with the loop closures; assembled
 * with the least change: largest q change 0.747 rad at joint 'crank' (crank.q),
 * largest u change ..." (or "q kept" / "u kept"). Returns 1 when there is one
 * (assembly_q or assembly_u names a joint), else 0 and buf "". */
KANESIM_API int ks_model_adjustment_text(const ks_model *m, char *buf, int n);

/* "fx".."mz" */
KANESIM_API const char *ks_comp_name(int comp);

#ifdef __cplusplus
}
#endif

#endif
