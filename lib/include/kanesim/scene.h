/* The scene as the user wrote it: parsed and validated JSON, before any
 * compilation into a model. Field by field the mirror of CONTRACT.md. */
#ifndef KANESIM_SCENE_H
#define KANESIM_SCENE_H

#include <stdio.h>

#include "kanesim/export.h"
#include "kanesim/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Joint types of the contract. */
typedef enum {
  KS_JOINT_REVOLUTE = 0,
  KS_JOINT_PRISMATIC,
  KS_JOINT_SPHERICAL,
  KS_JOINT_UNIVERSAL,
  KS_JOINT_CYLINDRICAL,
  KS_JOINT_PLANAR,
  KS_JOINT_FIXED,
  KS_JOINT_FREE,
  KS_JOINT_DISTANCE,
  KS_JOINT_NTYPES
} ks_joint_type;

/* Force element types. */
typedef enum {
  KS_FORCE_JOINT_TORQUE = 0, /* torque on revolute, force on prismatic (first coordinate otherwise) */
  KS_FORCE_SPRING,           /* point-to-point spring-damper */
  KS_FORCE_NTYPES
} ks_force_type;

/* Number of joint coordinates (nq) and rates (nu) of a joint type. */
KANESIM_API int ks_joint_type_nq(ks_joint_type t);
KANESIM_API int ks_joint_type_nu(ks_joint_type t);
/* Number of constraint rows a joint type imposes between two rigid bodies. */
KANESIM_API int ks_joint_type_ncon(ks_joint_type t);
/* Unit of coordinate i of a joint type (rate 0: of q0, "rad", "m" or
 * "quaternion" for the four components of a spherical or free joint's
 * rotation) or of its rate i (rate 1: "rad/s" or "m/s"); NULL when i is out of
 * range. FORMAT.md's coordinate conventions. */
KANESIM_API const char *ks_joint_coord_unit(ks_joint_type t, int rate, int i);
/* Contract name of a joint type ("revolute", ...). */
KANESIM_API const char *ks_joint_type_name(ks_joint_type t);
/* Joint type of a contract name: 0 and *t set, or KS_ERR_ARGUMENT if unknown. */
KANESIM_API int ks_joint_type_from_name(const char *name, ks_joint_type *t);

/* A body. The ground is not a body; it has index -1 wherever a body index is stored. */
typedef struct {
  char *name;
  double mass;             /* > 0 */
  double inertia[6];       /* Ixx Iyy Izz Ixy Ixz Iyz about the mass centre, body axes (tensor entries) */
  int is_particle;         /* 1 when the inertia is absent or all zero */
  double position[3];      /* initial mass-centre position, world (default 0) */
  double rotation[4];      /* initial orientation body->world, [w x y z], normalised (default identity) */
  double velocity[3];      /* initial mass-centre velocity, world (default 0) */
  double angular_velocity[3]; /* initial angular velocity, world axes (default 0) */
  int has_position, has_rotation, has_velocity, has_angular_velocity;
} ks_scene_body;

/* A joint between two bodies through a frame fixed on each. */
typedef struct {
  char *name;
  ks_joint_type type;
  int parent, child;       /* body indices, -1 = ground; parent != child */
  double parent_pos[3];    /* parent joint-frame origin in parent body axes (ground: world) */
  double parent_rot[4];    /* joint-frame -> parent-body rotation, unit quaternion [w x y z] */
  double child_pos[3];
  double child_rot[4];
  int nq, nu;              /* ks_joint_type_nq/nu of type */
  double q0[7];            /* initial coordinates (defaults: 0; quaternions identity) */
  double u0[6];            /* initial rates (default 0) */
  int has_q0, has_u0;
  double length;           /* distance joints: link length */
  int has_length;          /* 0: the distance of the frame origins in the initial state */
  int hold;                /* "hold": true: assembly keeps q0 / u0, the other joints close the loops */
} ks_scene_joint;

/* A force element. */
typedef struct {
  ks_force_type type;
  int joint;               /* joint_torque: joint index */
  double value;            /* joint_torque: torque (N m) or force (N) */
  int body1, body2;        /* spring: body indices, -1 = ground */
  double point1[3], point2[3]; /* spring: attachment points in body axes (ground: world) */
  double stiffness, damping;   /* spring: >= 0 */
  double rest_length;      /* spring: >= 0 */
  int has_rest_length;     /* 0: the distance of the points in the initial state */
} ks_scene_force;

/* A whole scene. */
typedef struct {
  char *source;            /* file name the scene came from (or "<embedded>") */
  char *name;              /* the scene's "name", "" if absent */
  double gravity[3];       /* default 0 */
  int nbody, njoint, nforce;
  ks_scene_body *bodies;   /* (nbody) */
  ks_scene_joint *joints;  /* (njoint) */
  ks_scene_force *forces;  /* (nforce) */
  double t_end, dt_out;    /* simulation settings (defaults 1.0, 0.01) */
  int has_t_end, has_dt_out;
  int nwarning;            /* warnings: accepted but worth telling the user */
  char **warnings;         /* (nwarning) one line each, e.g. an unknown key or an unconnected body */
  struct ks_scene_names *names; /* private: name lookup built by the loader (NULL in a hand-built scene) */
} ks_scene;

/* Parse and validate a scene file. On failure *out is NULL and err->text is
 * one line "FILE:LINE:COL: JSON.PATH: what is wrong", LINE and COL (1-based,
 * the column in UTF-8 characters) those of the offending value in the text,
 * or of the object lacking a required key (without KS_SCENE_NO_POSITION
 * below; "FILE:LINE:COL: malformed JSON: ..." for malformed JSON). A file
 * named *.urdf, *.xml or *.mjcf, or whose text starts with '<', is an XML
 * model: URDF by its root <robot>, MJCF by
 * <mujoco> (FORMAT.md, "URDF and MJCF models"); its errors and warnings are
 * "FILE:LINE:COL: ELEMENT/PATH: ...". */
KANESIM_API int ks_scene_load_file(const char *path, ks_scene **out, ks_error *err);

/* The same from text in memory (XML when it starts with '<'); source names it in messages. */
KANESIM_API int ks_scene_load_string(const char *text, const char *source, ks_scene **out, ks_error *err);

/* Flags of the loaders below. KS_SCENE_STRICT: an unknown key of a JSON scene
 * is an error (the first one, "FILE:LINE:COL: JSON.PATH: unknown key (did you
 * mean 'KEY'?)") instead of a warning; the other warnings stay warnings. */
#define KS_SCENE_STRICT 1
/* KS_SCENE_NO_POSITION: scene errors without the LINE:COL ("FILE: JSON.PATH:
 * ..."), for text no user wrote (a dict written out as JSON). */
#define KS_SCENE_NO_POSITION 2
/* ks_scene_load_file / ks_scene_load_string with flags (0: exactly those). */
KANESIM_API int ks_scene_load_file_flags(const char *path, int flags, ks_scene **out, ks_error *err);
KANESIM_API int ks_scene_load_string_flags(const char *text, const char *source, int flags, ks_scene **out,
                                           ks_error *err);

/* Write scene s as kanesim JSON text to f, every number as %.17g: loading
 * the text gives the same scene. Returns 0, or KS_ERR_IO on a write error. */
KANESIM_API int ks_scene_write_json(FILE *f, const ks_scene *s);

/* Free a scene and set the pointer to NULL. */
KANESIM_API void ks_scene_free(ks_scene **scene);

/* Index of a body by name: -1 for "ground", -2 if unknown. */
KANESIM_API int ks_scene_body_index(const ks_scene *s, const char *name);

/* Index of a joint by name: -1 if unknown. */
KANESIM_API int ks_scene_joint_index(const ks_scene *s, const char *name);

/* Build the name lookup (ks_scene_body_index, ks_scene_joint_index in O(1))
 * of a scene assembled in memory; KS_ERR_SCENE on a duplicate or reserved name.
 * The loaders do this themselves. */
KANESIM_API int ks_scene_index_names(ks_scene *s, ks_error *err);

/* Write the contract's chain scene for n rods (1 <= n <= 10^6) as JSON text
 * to f, streamed (no whole-scene buffer). Returns 0, or < 0 on a write error. */
KANESIM_API int ks_gen_chain_write(FILE *f, long n);

/* The same chain built directly as a scene (no JSON round trip: for large n).
 * Field for field what loading ks_gen_chain_write's text gives, with source
 * "<gen chain>". */
KANESIM_API int ks_gen_chain_scene(long n, ks_scene **out, ks_error *err);

/* Scaling-study scenes (`kanesim gen tree|ladder|fourbars|rope|ropeladder`; layouts in
 * gen_scenes.c and `kanesim gen --help`), streamed like ks_gen_chain_write.
 * Each returns 0, KS_ERR_ARGUMENT for a size out of range, KS_ERR_MEMORY
 * (tree only), or KS_ERR_IO on a write error. */
#define KS_GEN_MAX 1000000L /* largest N of ladder, fourbars, rope; most rods of a tree (ropeladder: KS_GEN_MAX / 3) */
/* Rods of the full tree (1 + B + ... + B^(depth-1)) in *nrod, saturated at
 * KS_GEN_MAX + 1; KS_ERR_ARGUMENT when depth or branching < 1 or too many rods. */
KANESIM_API int ks_gen_tree_size(long depth, long branching, long *nrod);
/* Full planar tree of uniform rods on revolute joints, rod1..rodN, pin1..pinN breadth-first. */
KANESIM_API int ks_gen_tree_write(FILE *f, long depth, long branching);
/* Planar ladder: two rails of n rods pinned to ground at (0,0,0), (0,1,0), joined by n rungs. */
KANESIM_API int ks_gen_ladder_write(FILE *f, long n);
/* Row of n parallelogram four-bars sharing cranks, standing as squares, crank tips at +1 m/s in x. */
KANESIM_API int ks_gen_fourbars_write(FILE *f, long n);
/* 3-D chain of n rods on spherical joints along +x, the last rod flicked sideways. */
KANESIM_API int ks_gen_rope_write(FILE *f, long n);
/* 3-D twisted rope ladder: two ropes of n rods on spherical joints hanging from a
 * wall, joined by n rungs with a spherical joint at each end (3n bodies, n loops). */
KANESIM_API int ks_gen_ropeladder_write(FILE *f, long n);

#ifdef __cplusplus
}
#endif

#endif
