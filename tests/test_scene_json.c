/* Tests of the scene layer (scene_json.c, joint_types.c, gen_chain.c).
 *
 *   test_scene_json BAD_DIR SCENE_DIR
 *       every file of BAD_DIR is rejected with its expected code and message
 *       (file, JSON path, what is wrong); every .json file of SCENE_DIR loads without
 *       warnings, with the expected counts, and its loops close at q0; plus
 *       defaults, warnings, lookups, the joint tables and generated chains.
 *   test_scene_json --expect FILE NBODY NJOINT
 *       FILE loads without warnings with these counts (used on `gen` output). */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/scene.h"
#include "testutil.h"

/* ---- rejections ------------------------------------------------------- */

/* One bad scene: the file, the code, and a substring of the message. */
typedef struct {
  const char *file;
  int code;
  const char *expect;
} bad_case;

static const bad_case bad_cases[] = {
    /* malformed JSON: jansson's text with line and column */
    {"malformed_json.json", KS_ERR_JSON, "malformed_json.json:4:40: malformed JSON: "},
    {"duplicate_key.json", KS_ERR_JSON, "duplicate_key.json:4:38: malformed JSON: duplicate object key"},
    {"nonfinite_number.json", KS_ERR_JSON, "nonfinite_number.json:4:34: malformed JSON: real number overflow"},
    {"nan_literal.json", KS_ERR_JSON, "nan_literal.json:4:32: malformed JSON: invalid token"},
    {"truncated.json", KS_ERR_JSON, "truncated.json:5:0: malformed JSON: "},
    /* top level */
    {"top_level_array.json", KS_ERR_SCENE, "top level: expected an object, got an array"},
    {"name_not_string.json", KS_ERR_SCENE, ": name: expected a string, got a number"},
    {"gravity_length.json", KS_ERR_SCENE, ": gravity: expected an array of 3 numbers, got an array of 2 elements"},
    {"missing_bodies.json", KS_ERR_SCENE, ": bodies: required field is missing"},
    {"empty_bodies.json", KS_ERR_SCENE, ": bodies: a scene needs at least one body"},
    {"bodies_not_array.json", KS_ERR_SCENE, ": bodies: expected an array, got an object"},
    {"joints_not_array.json", KS_ERR_SCENE, ": joints: expected an array, got an object"},
    {"forces_not_array.json", KS_ERR_SCENE, ": forces: expected an array, got an object"},
    {"simulation_not_object.json", KS_ERR_SCENE, ": simulation: expected an object, got an array"},
    {"t_end_zero.json", KS_ERR_SCENE, ": simulation.t_end: must be positive, got 0"},
    {"dt_out_negative.json", KS_ERR_SCENE, ": simulation.dt_out: must be positive, got -0.01"},
    /* bodies */
    {"body_not_object.json", KS_ERR_SCENE, ": bodies[1]: expected an object, got a string"},
    {"body_missing_name.json", KS_ERR_SCENE, ": bodies[0].name: required field is missing"},
    {"body_empty_name.json", KS_ERR_SCENE, ": bodies[1].name: empty name"},
    {"body_name_comma.json", KS_ERR_SCENE, ": bodies[1].name: name 'rod,2' contains a comma"},
    {"body_named_ground.json", KS_ERR_SCENE, ": bodies[1].name: 'ground' is reserved for the fixed world body"},
    {"duplicate_body.json", KS_ERR_SCENE, ": bodies[1].name: duplicate body name 'rod1' (also bodies[0])"},
    {"body_missing_mass.json", KS_ERR_SCENE, ": bodies[1].mass: required field is missing"},
    {"mass_string.json", KS_ERR_SCENE, ": bodies[0].mass: expected a number, got a string"},
    {"mass_zero.json", KS_ERR_SCENE, ": bodies[0].mass: must be positive, got 0"},
    {"mass_negative.json", KS_ERR_SCENE, ": bodies[1].mass: must be positive, got -2.5"},
    {"inertia_length.json", KS_ERR_SCENE, ": bodies[0].inertia: expected an array of 3 numbers"},
    {"inertia_element_string.json", KS_ERR_SCENE, ": bodies[0].inertia[1]: expected a number, got a string"},
    {"inertia_not_positive_definite.json", KS_ERR_SCENE,
     ": bodies[1].inertia: inertia is not positive definite (principal moments -1, 1, 3)"},
    {"inertia_negative.json", KS_ERR_SCENE, ": bodies[1].inertia: inertia is not positive definite"},
    {"inertia_triangle.json", KS_ERR_SCENE,
     ": bodies[0].inertia: principal moments 1, 1, 3 break the triangle inequality"},
    {"inertia_triangle_principal.json", KS_ERR_SCENE,
     ": bodies[0].inertia: principal moments 0.2, 1, 1.3 break the triangle inequality"},
    {"body_position_length.json", KS_ERR_SCENE,
     ": bodies[1].position: expected an array of 3 numbers, got an array of 2 elements"},
    {"body_rotation_not_unit.json", KS_ERR_SCENE,
     ": bodies[1].rotation: quaternion [w, x, y, z] must have unit length"},
    {"body_velocity_string.json", KS_ERR_SCENE, ": bodies[0].velocity: expected an array of 3 numbers, got a string"},
    /* joints */
    {"joint_missing_type.json", KS_ERR_SCENE, ": joints[0].type: required field is missing"},
    {"joint_unknown_type.json", KS_ERR_SCENE, ": joints[1].type: unknown joint type 'hinge'"},
    {"joint_missing_parent.json", KS_ERR_SCENE, ": joints[1].parent: required field is missing"},
    {"joint_parent_not_string.json", KS_ERR_SCENE, ": joints[1].parent: expected a string (a body name or \"ground\"), got a number"},
    {"joint_unknown_parent.json", KS_ERR_SCENE, ": joints[1].parent: unknown body 'rodX'"},
    {"joint_unknown_child.json", KS_ERR_SCENE, ": joints[0].child: unknown body 'rod3'"},
    {"joint_to_itself.json", KS_ERR_SCENE, ": joints[1].child: the joint connects body 'rod1' to itself"},
    {"joint_ground_to_ground.json", KS_ERR_SCENE, ": joints[0].child: the joint connects the ground to itself"},
    {"duplicate_joint.json", KS_ERR_SCENE, ": joints[1].name: duplicate joint name 'pin1' (also joints[0])"},
    {"frame_not_object.json", KS_ERR_SCENE, ": joints[1].child_frame: expected an object, got an array"},
    {"frame_rotation_not_unit.json", KS_ERR_SCENE,
     ": joints[0].parent_frame.rotation: quaternion [w, x, y, z] must have unit length"},
    {"frame_position_string.json", KS_ERR_SCENE,
     ": joints[0].child_frame.position[0]: expected a number, got a string"},
    {"q0_string.json", KS_ERR_SCENE, ": joints[0].q0: expected a number, got a string"},
    {"q0_array_for_revolute.json", KS_ERR_SCENE, ": joints[1].q0: expected a number, got an array of 2 elements"},
    {"q0_wrong_size.json", KS_ERR_SCENE, ": joints[1].q0: a spherical joint has 4 coordinates"},
    {"u0_wrong_size.json", KS_ERR_SCENE, ": joints[1].u0: a spherical joint has 3 rates"},
    {"u0_number_for_universal.json", KS_ERR_SCENE, ": joints[1].u0: a universal joint has 2 rates"},
    {"spherical_q0_not_unit.json", KS_ERR_SCENE, ": joints[1].q0: quaternion [w, x, y, z] must have unit length"},
    {"free_q0_not_unit.json", KS_ERR_SCENE, ": joints[1].q0[3..6]: quaternion [w, x, y, z] must have unit length"},
    {"q0_on_fixed_joint.json", KS_ERR_SCENE, ": joints[1].q0: a fixed joint has no coordinates"},
    {"particle_on_revolute.json", KS_ERR_SCENE,
     ": joints[1].child: body 'ball' is a particle (no inertia) and a revolute joint constrains orientation"},
    {"particle_on_spherical.json", KS_ERR_SCENE,
     ": joints[1].parent: body 'ball' is a particle (no inertia) and a spherical joint"},
    {"distance_length_zero.json", KS_ERR_SCENE, ": joints[1].length: must be positive, got 0"},
    /* forces */
    {"force_missing_type.json", KS_ERR_SCENE, ": forces[0].type: required field is missing"},
    {"force_unknown_type.json", KS_ERR_SCENE, ": forces[0].type: unknown force type 'gravity'"},
    {"torque_unknown_joint.json", KS_ERR_SCENE, ": forces[0].joint: unknown joint 'pinX'"},
    {"torque_missing_value.json", KS_ERR_SCENE, ": forces[0].value: required field is missing"},
    {"torque_value_string.json", KS_ERR_SCENE, ": forces[0].value: expected a number, got a string"},
    {"torque_on_fixed_joint.json", KS_ERR_SCENE,
     ": forces[0].joint: joint 'pin2' is a fixed joint: it has no coordinate"},
    {"spring_unknown_body.json", KS_ERR_SCENE, ": forces[0].body2: unknown body 'rod9'"},
    {"spring_missing_stiffness.json", KS_ERR_SCENE, ": forces[0].stiffness: required field is missing"},
    {"spring_negative_stiffness.json", KS_ERR_SCENE, ": forces[0].stiffness: must not be negative"},
    {"spring_negative_damping.json", KS_ERR_SCENE, ": forces[0].damping: must not be negative"},
    {"spring_negative_rest_length.json", KS_ERR_SCENE, ": forces[0].rest_length: must not be negative"},
    {"spring_point_length.json", KS_ERR_SCENE, ": forces[0].point1: expected an array of 3 numbers"},
    {"spring_to_itself.json", KS_ERR_SCENE, ": forces[0].body2: the spring connects body 'rod2' to itself"},
};
#define NBAD (sizeof bad_cases / sizeof bad_cases[0])

/* 1 when name ends in ".json". */
static int is_json(const char *name) {
  size_t n = strlen(name);
  return n > 5 && !strcmp(name + n - 5, ".json");
}

/* Every bad scene is rejected with its code and message; every file is covered. */
static void test_bad_scenes(const char *dir) {
  char path[1024];
  for (size_t i = 0; i < NBAD; i++) {
    const bad_case *bc = &bad_cases[i];
    snprintf(path, sizeof path, "%s/%s", dir, bc->file);
    ks_scene *s = (ks_scene *)1;
    ks_error err = {0, ""};
    int rc = ks_scene_load_file(path, &s, &err);
    CHECK(rc == bc->code, "%s: code %d, expected %d (%s)", bc->file, rc, bc->code, err.text);
    CHECK(err.code == rc, "%s: err.code %d != %d", bc->file, err.code, rc);
    CHECK(s == NULL, "%s: scene not NULL on failure", bc->file);
    CHECK(strstr(err.text, bc->expect) != NULL, "%s: message '%s' lacks '%s'", bc->file, err.text, bc->expect);
    CHECK(!strncmp(err.text, path, strlen(path)), "%s: message '%s' does not start with the file", bc->file, err.text);
    CHECK(!strchr(err.text, '\n'), "%s: message has a newline", bc->file);
    if (rc == KS_ERR_JSON) CHECK(strstr(err.text, "malformed JSON: ") != NULL, "%s: '%s'", bc->file, err.text);
    ks_scene_free(&s);
  }
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  if (!d) return;
  int nfile = 0;
  for (struct dirent *e; (e = readdir(d));) {
    if (!is_json(e->d_name)) continue;
    nfile++;
    int known = 0;
    for (size_t i = 0; i < NBAD && !known; i++) known = !strcmp(e->d_name, bad_cases[i].file);
    CHECK(known, "%s/%s has no expectation in bad_cases", dir, e->d_name);
  }
  closedir(d);
  CHECK(nfile == (int)NBAD, "%d bad scene files, %zu cases", nfile, NBAD);
}

/* ---- forward kinematics: do the loops close at q0? -------------------- */

/* A rigid placement: x_world = R x_local + p. */
typedef struct {
  double R[9], p[3];
  int known;
} pose;

/* Rotation matrix (row-major) of a unit quaternion [w x y z]. */
static void quat_to_mat(double R[9], const double q[4]) {
  double w = q[0], x = q[1], y = q[2], z = q[3];
  R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - w * z), R[2] = 2 * (x * z + w * y);
  R[3] = 2 * (x * y + w * z), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - w * x);
  R[6] = 2 * (x * z - w * y), R[7] = 2 * (y * z + w * x), R[8] = 1 - 2 * (x * x + y * y);
}

/* c = a b. */
static void pose_mul(pose *c, const pose *a, const pose *b) {
  pose t;
  for (int i = 0; i < 3; i++) {
    t.p[i] = a->p[i];
    for (int k = 0; k < 3; k++) {
      t.R[3 * i + k] = 0;
      for (int m = 0; m < 3; m++) t.R[3 * i + k] += a->R[3 * i + m] * b->R[3 * m + k];
      t.p[i] += a->R[3 * i + k] * b->p[k];
    }
  }
  t.known = 1;
  *c = t;
}

/* b = a^-1. */
static void pose_inv(pose *b, const pose *a) {
  pose t;
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 3; k++) t.R[3 * i + k] = a->R[3 * k + i];
  for (int i = 0; i < 3; i++) t.p[i] = -(t.R[3 * i] * a->p[0] + t.R[3 * i + 1] * a->p[1] + t.R[3 * i + 2] * a->p[2]);
  t.known = 1;
  *b = t;
}

/* A frame given by position and quaternion. */
static pose pose_of(const double p[3], const double q[4]) {
  pose t;
  quat_to_mat(t.R, q);
  memcpy(t.p, p, sizeof t.p);
  t.known = 1;
  return t;
}

/* Child frame in parent frame at q0; 0, or -1 for a type this test does not model. */
static int joint_motion(pose *t, const ks_scene_joint *j) {
  static const double zero[3] = {0, 0, 0}, id[4] = {1, 0, 0, 0};
  *t = pose_of(zero, id);
  if (j->type == KS_JOINT_REVOLUTE) {
    double c = cos(j->q0[0]), s = sin(j->q0[0]);
    t->R[0] = c, t->R[1] = -s, t->R[3] = s, t->R[4] = c;
  } else if (j->type == KS_JOINT_PRISMATIC) {
    t->p[2] = j->q0[0];
  } else if (j->type != KS_JOINT_FIXED) {
    return -1;
  }
  return 0;
}

/* Largest joint mismatch of the scene at q0 (poses propagated from ground
 * through joints either way); -1 if a joint type is not modelled. Body
 * positions given as guesses must agree too. */
static double closure_error(const ks_scene *s) {
  pose *P = calloc((size_t)s->nbody, sizeof *P), ground = pose_of((double[3]){0, 0, 0}, (double[4]){1, 0, 0, 0});
  double worst = 0;
  for (int changed = 1; changed;) {
    changed = 0;
    for (int i = 0; i < s->njoint; i++) {
      const ks_scene_joint *j = &s->joints[i];
      pose pf = pose_of(j->parent_pos, j->parent_rot), cf = pose_of(j->child_pos, j->child_rot), m, rel, t;
      if (joint_motion(&m, j)) {
        free(P);
        return -1;
      }
      pose_inv(&t, &cf);
      pose_mul(&rel, &pf, &m);
      pose_mul(&rel, &rel, &t); /* child body in parent body */
      const pose *pp = j->parent < 0 ? &ground : &P[j->parent];
      pose *cp = j->child < 0 ? &ground : &P[j->child];
      if (pp->known && !cp->known) {
        pose_mul(cp, pp, &rel);
        changed = 1;
      } else if (cp->known && !pp->known) {
        pose_inv(&t, &rel);
        pose_mul(&P[j->parent], cp, &t);
        changed = 1;
      }
    }
  }
  for (int i = 0; i < s->njoint; i++) {
    const ks_scene_joint *j = &s->joints[i];
    pose pf = pose_of(j->parent_pos, j->parent_rot), cf = pose_of(j->child_pos, j->child_rot), m, a, b;
    const pose *pp = j->parent < 0 ? &ground : &P[j->parent], *cp = j->child < 0 ? &ground : &P[j->child];
    if (!pp->known || !cp->known) continue;
    joint_motion(&m, j);
    pose_mul(&a, pp, &pf);
    pose_mul(&a, &a, &m);
    pose_mul(&b, cp, &cf);
    for (int k = 0; k < 9; k++) worst = fmax(worst, fabs(a.R[k] - b.R[k]));
    for (int k = 0; k < 3; k++) worst = fmax(worst, fabs(a.p[k] - b.p[k]));
  }
  for (int i = 0; i < s->nbody; i++)
    if (s->bodies[i].has_position && P[i].known)
      for (int k = 0; k < 3; k++) worst = fmax(worst, fabs(P[i].p[k] - s->bodies[i].position[k]));
  free(P);
  return worst;
}

/* ---- the shipped scenes ----------------------------------------------- */

/* A shipped scene and its counts. */
typedef struct {
  const char *file;
  int nbody, njoint, nforce;
} good_case;

static const good_case good_cases[] = {
    {"rhombic_linkage.json", 3, 4, 0},
    {"double_pendulum.json", 2, 2, 0},
    {"slider_crank.json", 3, 4, 1},
    {"four_bar.json", 3, 4, 0},
};
#define NGOOD (sizeof good_cases / sizeof good_cases[0])

/* Load dir/file; NULL (and a failure) if it does not load cleanly. */
static ks_scene *load_clean(const char *dir, const char *file) {
  char path[1024];
  snprintf(path, sizeof path, "%s/%s", dir, file);
  ks_scene *s = NULL;
  ks_error err = {0, ""};
  int rc = ks_scene_load_file(path, &s, &err);
  CHECK(rc == KS_OK && s, "%s does not load: %s", path, err.text);
  if (!s) return NULL;
  for (int i = 0; i < s->nwarning; i++) CHECK(0, "%s: warning '%s'", path, s->warnings[i]);
  double e = closure_error(s);
  /* -1: a joint type this scene-layer check does not model (distance,
   * spherical, ...); those scenes' closure is checked through the model
   * compiler instead (iftomm.check: no assembly adjustment reported) */
  if (e < 0) printf("%s: closure not checked here (joint types not modelled by this test)\n", path);
  else CHECK(e < 1e-12, "%s: loop closure error %g at q0", path, e);
  return s;
}

/* The rhombic linkage reads back exactly as the paper's data. */
static void check_rhombic(const ks_scene *s) {
  const double th = 0.3490658503988659, sq = 0.70710678118654757;
  CHECK(!strcmp(s->name, "rhombic linkage (PUTD paper, example 2: l = 0.5 m, 1 kg rods, theta0 = 20 deg)"),
        "name '%s'", s->name);
  CHECK(s->gravity[0] == 0 && s->gravity[1] == -9.81 && s->gravity[2] == 0, "gravity");
  CHECK(s->t_end == 1.0 && s->dt_out == 0.01 && s->has_t_end && s->has_dt_out, "simulation");
  for (int i = 0; i < 3; i++) {
    const ks_scene_body *b = &s->bodies[i];
    CHECK(b->mass == 1 && b->inertia[0] == 2.5e-05 && b->inertia[1] == 0.020833333333333332 &&
              b->inertia[2] == 0.020833333333333332 && !b->is_particle,
          "rod %d", i + 1);
  }
  const double q0[4] = {th, -th, th, th};
  const int parent[4] = {-1, 0, 1, -1}, child[4] = {0, 1, 2, 2};
  for (int i = 0; i < 4; i++) {
    const ks_scene_joint *j = &s->joints[i];
    CHECK(j->type == KS_JOINT_REVOLUTE && j->nq == 1 && j->nu == 1, "pin%d type", i + 1);
    CHECK(j->q0[0] == q0[i] && j->u0[0] == 0 && j->has_q0 && j->has_u0, "pin%d q0 %.17g", i + 1, j->q0[0]);
    CHECK(j->parent == parent[i] && j->child == child[i], "pin%d bodies", i + 1);
    CHECK(fabs(j->parent_rot[0] - sq) < 1e-16 && fabs(fabs(j->parent_rot[3]) - sq) < 1e-16, "pin%d rotation", i + 1);
    CHECK(j->child_rot[0] == 1 && j->child_pos[0] == (i == 3 ? 0.25 : -0.25), "pin%d child frame", i + 1);
  }
  CHECK(s->joints[0].parent_rot[3] < 0 && s->joints[1].parent_rot[3] > 0, "pin1 turns -90 deg, pin2 +90 deg");
}

/* Every shipped scene loads cleanly with the expected counts. */
static void test_good_scenes(const char *dir) {
  for (size_t i = 0; i < NGOOD; i++) {
    const good_case *g = &good_cases[i];
    ks_scene *s = load_clean(dir, g->file);
    if (!s) continue;
    CHECK(s->nbody == g->nbody && s->njoint == g->njoint && s->nforce == g->nforce,
          "%s: %d bodies %d joints %d forces", g->file, s->nbody, s->njoint, s->nforce);
    if (!strcmp(g->file, "rhombic_linkage.json")) check_rhombic(s);
    ks_scene_free(&s);
    CHECK(s == NULL, "ks_scene_free sets NULL");
  }
  DIR *d = opendir(dir);
  CHECK(d != NULL, "cannot open %s", dir);
  if (!d) return;
  for (struct dirent *e; (e = readdir(d));) {
    if (!is_json(e->d_name)) continue;
    int known = 0;
    for (size_t i = 0; i < NGOOD && !known; i++) known = !strcmp(e->d_name, good_cases[i].file);
    if (known) continue;
    fprintf(stderr, "note: %s/%s has no expected counts here; checking that it loads\n", dir, e->d_name);
    ks_scene *s = load_clean(dir, e->d_name);
    ks_scene_free(&s);
  }
  closedir(d);
}

/* ---- in-memory scenes: defaults, warnings, lookups -------------------- */

/* Load text that must succeed. */
static ks_scene *load_text(const char *text) {
  ks_scene *s = NULL;
  ks_error err = {0, ""};
  int rc = ks_scene_load_string(text, "mem.json", &s, &err);
  CHECK(rc == KS_OK && s, "load failed: %s", err.text);
  return s;
}

/* 1 when some warning of s contains text. */
static int has_warning(const ks_scene *s, const char *text) {
  for (int i = 0; i < s->nwarning; i++)
    if (strstr(s->warnings[i], text)) return 1;
  return 0;
}

/* Fields left out take the contract's defaults; everything given is kept. */
static void test_defaults(void) {
  ks_scene *s = load_text(
      "{\"bodies\": ["
      " {\"name\": \"a\", \"mass\": 2, \"inertia\": [1, 2, 2, 0.1, 0, 0], \"rotation\": [1.0000001, 0, 0, 0]},"
      " {\"name\": \"p\", \"mass\": 1, \"inertia\": [0, 0, 0], \"position\": [1, 2, 3], \"velocity\": [4, 5, 6]},"
      " {\"name\": \"c\", \"mass\": 1, \"inertia\": [1, 1, 1]},"
      " {\"name\": \"d\", \"mass\": 1, \"inertia\": [1, 1, 1], \"angular_velocity\": [0, 0, 3]},"
      " {\"name\": \"e\", \"mass\": 1}],"
      " \"joints\": ["
      " {\"name\": \"s\", \"type\": \"spherical\", \"parent\": \"ground\", \"child\": \"a\"},"
      " {\"name\": \"f\", \"type\": \"free\", \"parent\": \"ground\", \"child\": \"c\", \"u0\": [1, 2, 3, 4, 5, 6]},"
      " {\"name\": \"dist\", \"type\": \"distance\", \"parent\": \"a\", \"child\": \"p\", \"length\": 0.5},"
      " {\"name\": \"u\", \"type\": \"universal\", \"parent\": \"c\", \"child\": \"d\", \"q0\": [0.1, 0.2], \"u0\": [1, 2]},"
      " {\"name\": \"r\", \"type\": \"revolute\", \"parent\": \"d\", \"child\": \"c\", \"q0\": [0.3]},"
      " {\"name\": \"pd\", \"type\": \"distance\", \"parent\": \"ground\", \"child\": \"e\","
      "  \"child_frame\": {\"rotation\": [0, 1, 0, 0]}}],"
      " \"forces\": [{\"type\": \"spring\", \"body1\": \"ground\", \"body2\": \"p\", \"stiffness\": 10},"
      "  {\"type\": \"joint_torque\", \"joint\": \"u\", \"value\": 2}]}");
  if (!s) return;
  CHECK(!strcmp(s->name, "") && !strcmp(s->source, "mem.json"), "name/source");
  CHECK(s->gravity[0] == 0 && s->gravity[1] == 0 && s->gravity[2] == 0, "gravity default");
  CHECK(s->t_end == 1.0 && s->dt_out == 0.01 && !s->has_t_end && !s->has_dt_out, "simulation defaults");
  CHECK(s->nbody == 5 && s->njoint == 6 && s->nforce == 2, "counts");
  CHECK(s->nwarning == 0, "%d warnings, first '%s'", s->nwarning, s->nwarning ? s->warnings[0] : "");
  const ks_scene_body *a = &s->bodies[0], *p = &s->bodies[1], *e = &s->bodies[4];
  CHECK(a->rotation[0] == 1 && a->has_rotation, "rotation normalised: %.17g", a->rotation[0]);
  CHECK(a->inertia[3] == 0.1 && a->inertia[1] == 2 && !a->is_particle, "6-element inertia");
  CHECK(p->is_particle && e->is_particle && !s->bodies[2].is_particle, "particles");
  CHECK(p->has_position && p->position[2] == 3 && p->has_velocity && p->velocity[0] == 4, "particle state");
  CHECK(!a->has_position && !a->has_velocity && !a->has_angular_velocity, "absent state");
  CHECK(s->bodies[3].angular_velocity[2] == 3 && s->bodies[3].has_angular_velocity, "angular velocity");
  CHECK(s->bodies[2].rotation[0] == 1 && !s->bodies[2].has_rotation, "identity default");
  const ks_scene_joint *js = &s->joints[0], *jf = &s->joints[1], *jd = &s->joints[2], *ju = &s->joints[3];
  CHECK(js->nq == 4 && js->nu == 3 && js->q0[0] == 1 && js->q0[1] == 0 && !js->has_q0, "spherical q0 default");
  CHECK(js->parent_rot[0] == 1 && js->child_rot[0] == 1 && js->parent_pos[0] == 0, "frame defaults");
  CHECK(jf->nq == 7 && jf->nu == 6 && jf->q0[3] == 1 && jf->q0[0] == 0 && jf->q0[4] == 0 && jf->u0[5] == 6,
        "free defaults");
  CHECK(jd->nq == 0 && jd->has_length && jd->length == 0.5 && jd->child == 1, "distance");
  CHECK(!s->joints[5].has_length && s->joints[5].child_rot[1] == 1, "distance default length, frame rotation");
  CHECK(ju->q0[0] == 0.1 && ju->q0[1] == 0.2 && ju->u0[1] == 2 && ju->has_q0 && ju->has_u0, "universal");
  CHECK(s->joints[4].q0[0] == 0.3, "1-element array for a 1-DOF q0");
  const ks_scene_force *sp = &s->forces[0], *tq = &s->forces[1];
  CHECK(sp->type == KS_FORCE_SPRING && sp->body1 == -1 && sp->body2 == 1 && sp->stiffness == 10 &&
            sp->damping == 0 && !sp->has_rest_length && sp->point1[0] == 0 && sp->point2[2] == 0,
        "spring defaults");
  CHECK(tq->type == KS_FORCE_JOINT_TORQUE && tq->joint == 3 && tq->value == 2, "torque");
  CHECK(ks_scene_body_index(s, "ground") == -1 && ks_scene_body_index(s, "p") == 1 &&
            ks_scene_body_index(s, "e") == 4 && ks_scene_body_index(s, "zz") == -2,
        "body index");
  CHECK(ks_scene_joint_index(s, "u") == 3 && ks_scene_joint_index(s, "pd") == 5 && ks_scene_joint_index(s, "zz") == -1,
        "joint index");
  ks_scene_free(&s);
  ks_scene_free(&s); /* NULL is fine */

  /* a hand-built scene has no lookup table: linear search */
  ks_scene_body hb[2] = {{.name = "x"}, {.name = "y"}};
  ks_scene_joint hj[1] = {{.name = "j"}};
  ks_scene h = {.nbody = 2, .bodies = hb, .njoint = 1, .joints = hj};
  CHECK(ks_scene_body_index(&h, "y") == 1 && ks_scene_body_index(&h, "q") == -2 &&
            ks_scene_body_index(&h, "ground") == -1 && ks_scene_joint_index(&h, "j") == 0 &&
            ks_scene_joint_index(&h, "k") == -1,
        "hand-built lookups");
}

/* Unknown keys and unconnected bodies are accepted with a warning. */
static void test_warnings(void) {
  ks_scene *s = load_text(
      "{\"name\": \"w\", \"extra\": 1, \"bodies\": ["
      " {\"name\": \"a\", \"mass\": 1, \"inertia\": [1, 1, 1], \"colour\": \"red\"},"
      " {\"name\": \"lonely\", \"mass\": 1, \"position\": [0, 5, 0]},"
      " {\"name\": \"sprung\", \"mass\": 1, \"rotation\": [1, 0, 0, 0]}],"
      " \"joints\": [{\"name\": \"j\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"a\","
      "  \"parent_frame\": {\"positon\": [0, 0, 0]}, \"length\": 2}],"
      " \"forces\": [{\"type\": \"spring\", \"body1\": \"a\", \"body2\": \"sprung\", \"stiffness\": 1, \"value\": 3}],"
      " \"simulation\": {\"t_end\": 2, \"dtout\": 0.1}}");
  if (!s) return;
  CHECK(has_warning(s, "mem.json: extra: unknown key, ignored"), "top-level key");
  CHECK(has_warning(s, "mem.json: bodies[0].colour: unknown key"), "body key");
  CHECK(has_warning(s, "mem.json: joints[0].parent_frame.positon: unknown key"), "frame key");
  CHECK(has_warning(s, "mem.json: joints[0].length: ignored: only distance joints have a length"), "length");
  CHECK(has_warning(s, "mem.json: forces[0].value: unknown key"), "spring key");
  CHECK(has_warning(s, "mem.json: simulation.dtout: unknown key"), "simulation key");
  CHECK(has_warning(s, "mem.json: bodies[1]: body 'lonely' is not connected to anything: it moves freely from its given state"),
        "unconnected body");
  CHECK(!has_warning(s, "'sprung' is not connected"), "a spring connects");
  CHECK(has_warning(s, "mem.json: bodies[2].rotation: ignored: body 'sprung' is a particle"), "particle rotation");
  CHECK(s->nwarning == 8, "%d warnings", s->nwarning);
  CHECK(s->t_end == 2 && s->dt_out == 0.01, "simulation");
  CHECK(s->bodies[1].position[1] == 5 && s->bodies[1].has_position, "given state kept");
  ks_scene_free(&s);
}

/* Error paths that need no file: malformed text, a missing file, NULL text. */
static void test_errors(void) {
  ks_scene *s = NULL;
  ks_error err = {0, ""};
  CHECK(ks_scene_load_string("{\"bodies\": [}", "t.json", &s, &err) == KS_ERR_JSON && !s, "malformed");
  CHECK(!strncmp(err.text, "t.json:1:13: malformed JSON: ", 29), "'%s'", err.text);
  CHECK(ks_scene_load_string("", NULL, &s, &err) == KS_ERR_JSON && strstr(err.text, "<string>:1:"), "'%s'", err.text);
  CHECK(ks_scene_load_file("/nonexistent/dir/scene.json", &s, &err) == KS_ERR_IO && !s, "missing file");
  CHECK(strstr(err.text, "/nonexistent/dir/scene.json: cannot open") != NULL, "'%s'", err.text);
  CHECK(ks_scene_load_file(".", &s, &err) == KS_ERR_IO && !s && strstr(err.text, ".: cannot read"), "'%s'", err.text);
  CHECK(ks_scene_load_string(NULL, "x", &s, &err) == KS_ERR_ARGUMENT, "NULL text");
  /* a quaternion just inside the tolerance is normalised, just outside rejected */
  CHECK(ks_scene_load_string("{\"bodies\": [{\"name\": \"a\", \"mass\": 1, \"rotation\": [0, 0, 0, 1.0000009]}]}",
                             "q.json", &s, &err) == KS_OK && s && s->bodies[0].rotation[3] == 1,
        "%s", err.text);
  ks_scene_free(&s);
  CHECK(ks_scene_load_string("{\"bodies\": [{\"name\": \"a\", \"mass\": 1, \"rotation\": [0, 0, 0, 1.0000011]}]}",
                             "q.json", &s, &err) == KS_ERR_SCENE,
        "outside tolerance");
  /* the triangle inequality holds with equality (a flat plate) */
  CHECK(ks_scene_load_string("{\"bodies\": [{\"name\": \"a\", \"mass\": 1, \"inertia\": [1, 2, 3]}]}", "t.json", &s,
                             &err) == KS_OK,
        "%s", err.text);
  ks_scene_free(&s);
}

/* The joint type tables. */
static void test_joint_types(void) {
  static const struct {
    ks_joint_type t;
    const char *name;
    int nq, nu, ncon;
  } rows[] = {{KS_JOINT_REVOLUTE, "revolute", 1, 1, 5},   {KS_JOINT_PRISMATIC, "prismatic", 1, 1, 5},
              {KS_JOINT_SPHERICAL, "spherical", 4, 3, 3}, {KS_JOINT_UNIVERSAL, "universal", 2, 2, 4},
              {KS_JOINT_CYLINDRICAL, "cylindrical", 2, 2, 4}, {KS_JOINT_PLANAR, "planar", 3, 3, 3},
              {KS_JOINT_FIXED, "fixed", 0, 0, 6},         {KS_JOINT_FREE, "free", 7, 6, 0},
              {KS_JOINT_DISTANCE, "distance", 0, 0, 1}};
  CHECK(sizeof rows / sizeof rows[0] == KS_JOINT_NTYPES, "all types listed");
  for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
    ks_joint_type t = KS_JOINT_NTYPES;
    CHECK(ks_joint_type_nq(rows[i].t) == rows[i].nq && ks_joint_type_nu(rows[i].t) == rows[i].nu &&
              ks_joint_type_ncon(rows[i].t) == rows[i].ncon && !strcmp(ks_joint_type_name(rows[i].t), rows[i].name),
          "%s", rows[i].name);
    CHECK(ks_joint_type_from_name(rows[i].name, &t) == KS_OK && t == rows[i].t, "from_name %s", rows[i].name);
  }
  ks_joint_type t;
  CHECK(ks_joint_type_from_name("hinge", &t) == KS_ERR_ARGUMENT, "unknown name");
  CHECK(ks_joint_type_nq(KS_JOINT_NTYPES) == 0 && !strcmp(ks_joint_type_name(KS_JOINT_NTYPES), "unknown"), "out of range");
}

/* ---- generated chains ------------------------------------------------- */

/* ks_gen_chain_scene(n) equals the loaded text of ks_gen_chain_write (s). */
static void compare_direct_chain(const ks_scene *s, long n) {
  ks_scene *d = NULL;
  ks_error err = {0, ""};
  CHECK(ks_gen_chain_scene(n, &d, &err) == KS_OK && d, "direct chain n=%ld: %s", n, err.text);
  if (!d) return;
  CHECK(!strcmp(d->name, s->name) && !strcmp(d->source, "<gen chain>"), "direct name");
  CHECK(!memcmp(d->gravity, s->gravity, sizeof d->gravity) && d->t_end == s->t_end && d->dt_out == s->dt_out &&
            d->has_t_end == s->has_t_end && d->has_dt_out == s->has_dt_out,
        "direct settings");
  CHECK(d->nbody == s->nbody && d->njoint == s->njoint && d->nforce == 0 && d->nwarning == 0, "direct counts");
  for (int i = 0; i < d->nbody && i < s->nbody; i++) {
    /* both calloc'd: compare the bytes after the name pointer */
    const size_t off = offsetof(ks_scene_body, mass);
    CHECK(!strcmp(d->bodies[i].name, s->bodies[i].name), "direct body name %s", d->bodies[i].name);
    CHECK(!memcmp((const char *)&d->bodies[i] + off, (const char *)&s->bodies[i] + off, sizeof(ks_scene_body) - off),
          "direct body %d differs", i);
  }
  for (int i = 0; i < d->njoint && i < s->njoint; i++) {
    const size_t off = offsetof(ks_scene_joint, type);
    CHECK(!strcmp(d->joints[i].name, s->joints[i].name), "direct joint name %s", d->joints[i].name);
    CHECK(!memcmp((const char *)&d->joints[i] + off, (const char *)&s->joints[i] + off, sizeof(ks_scene_joint) - off),
          "direct joint %d differs", i);
  }
  char last[32];
  snprintf(last, sizeof last, "rod%ld", n);
  CHECK(ks_scene_body_index(d, last) == (int)n - 1 && ks_scene_joint_index(d, "pin1") == 0, "direct lookups");
  if (n >= 2) { /* a duplicate name is caught when the lookup is rebuilt */
    memcpy(d->bodies[1].name, "rod1", 5);
    CHECK(ks_scene_index_names(d, &err) == KS_ERR_SCENE && strstr(err.text, "bodies[1].name: duplicate body name 'rod1'"),
          "'%s'", err.text);
  }
  ks_scene_free(&d);
}

/* The chain of n rods, written to a temporary file and loaded back. */
static void check_chain(long n) {
  FILE *f = tmpfile();
  CHECK(f != NULL, "tmpfile");
  if (!f) return;
  CHECK(ks_gen_chain_write(f, n) == KS_OK, "write n=%ld", n);
  long len = ftell(f);
  rewind(f);
  char *text = malloc((size_t)len + 1);
  size_t got = fread(text, 1, (size_t)len, f);
  text[got] = 0;
  fclose(f);
  ks_scene *s = NULL;
  ks_error err = {0, ""};
  CHECK(ks_scene_load_string(text, "chain.json", &s, &err) == KS_OK, "n=%ld: %s", n, err.text);
  free(text);
  if (!s) return;
  char buf[64];
  snprintf(buf, sizeof buf, "chain of %ld rods", n);
  CHECK(!strcmp(s->name, buf), "name '%s'", s->name);
  CHECK(s->nbody == n && s->njoint == n && s->nforce == 0 && s->nwarning == 0, "n=%ld counts", n);
  CHECK(s->gravity[1] == -9.81 && s->t_end == 1.0 && s->dt_out == 0.01, "gravity, simulation");
  for (long k = 1; k <= n; k++) {
    const ks_scene_body *b = &s->bodies[k - 1];
    const ks_scene_joint *j = &s->joints[k - 1];
    snprintf(buf, sizeof buf, "rod%ld", k);
    CHECK(!strcmp(b->name, buf) && b->mass == 1 && b->inertia[0] == 1e-4 && b->inertia[1] == 1.0 / 12 &&
              b->inertia[2] == 1.0 / 12 && b->inertia[3] == 0 && b->position[0] == k - 0.5 && b->has_position,
          "body %s", b->name);
    snprintf(buf, sizeof buf, "pin%ld", k);
    CHECK(!strcmp(j->name, buf) && j->type == KS_JOINT_REVOLUTE && j->parent == k - 2 && j->child == k - 1,
          "joint %s", j->name);
    CHECK(j->parent_pos[0] == (k == 1 ? 0 : 0.5) && j->child_pos[0] == -0.5 && j->parent_rot[0] == 1 &&
              j->child_rot[0] == 1 && j->has_q0 && j->q0[0] == 0 && j->has_u0 && j->u0[0] == 0,
          "joint %s frames", j->name);
  }
  double e = closure_error(s);
  CHECK(e >= 0 && e < 1e-12, "chain n=%ld: positions disagree with the joints by %g", n, e);
  compare_direct_chain(s, n);
  ks_scene_free(&s);
}

/* Generated chains of several lengths; out-of-range n is refused. */
static void test_gen_chain(void) {
  check_chain(1);
  check_chain(2);
  check_chain(7);
  check_chain(1000);
  CHECK(ks_gen_chain_write(stdout, 0) == KS_ERR_ARGUMENT, "n = 0");
  CHECK(ks_gen_chain_write(stdout, 1000001) == KS_ERR_ARGUMENT, "n = 10^6 + 1");
  CHECK(ks_gen_chain_write(NULL, 3) == KS_ERR_ARGUMENT, "no file");
  ks_scene *d = (ks_scene *)1;
  ks_error err = {0, ""};
  CHECK(ks_gen_chain_scene(0, &d, &err) == KS_ERR_ARGUMENT && !d, "direct n = 0");
}

/* --expect FILE NBODY NJOINT: FILE loads cleanly with these counts. */
static int expect_file(const char *path, int nbody, int njoint) {
  ks_scene *s = NULL;
  ks_error err = {0, ""};
  int rc = ks_scene_load_file(path, &s, &err);
  CHECK(rc == KS_OK, "%s", err.text);
  if (s) {
    CHECK(s->nbody == nbody && s->njoint == njoint, "%d bodies, %d joints", s->nbody, s->njoint);
    CHECK(s->nwarning == 0, "%d warnings", s->nwarning);
    double e = closure_error(s);
    CHECK(e >= 0 && e < 1e-9, "closure error %g", e);
  }
  ks_scene_free(&s);
  return tu_failures ? 1 : 0;
}

/* Run every test, or only the --expect check. */
int main(int argc, char **argv) {
  if (argc == 5 && !strcmp(argv[1], "--expect")) return expect_file(argv[2], atoi(argv[3]), atoi(argv[4]));
  if (argc != 3) {
    fprintf(stderr, "usage: %s BAD_SCENE_DIR SCENE_DIR | --expect FILE NBODY NJOINT\n", argv[0]);
    return 2;
  }
  test_joint_types();
  test_bad_scenes(argv[1]);
  test_good_scenes(argv[2]);
  test_defaults();
  test_warnings();
  test_errors();
  test_gen_chain();
  if (tu_failures) {
    fprintf(stderr, "%d check(s) failed\n", tu_failures);
    return 1;
  }
  printf("scene tests passed\n");
  return 0;
}
