/* Scene files: parse the JSON (json_dom.c; jansson only says why malformed text is) into a ks_scene, validate every
 * field of the contract, and report the first problem as one line
 * "FILE:LINE:COL: JSON.PATH: what is wrong" (the line and column found in the
 * text only then, json_locate.c). Unknown keys and unconnected bodies are
 * accepted with a warning in scene->warnings (unknown keys are errors with
 * KS_SCENE_STRICT). Last, the numbers' ranges and
 * products (scene_check.c: a 1e308 kg mass, an angle of 1e300 rad). */
#define _DEFAULT_SOURCE /* madvise */
#include "kanesim/scene.h"

#include <errno.h>
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h> /* malloc_trim */
#endif

#include "base/text.h"
#include "scene/json_dom.h"
#include "scene/json_locate.h"
#include "scene/scene_check.h"
#include "scene/xml_model.h"

#define PATH_LEN KS_PATH_LEN

/* Quaternions must be this close to unit length before they are normalised. */
#define QUAT_TOL 1e-6
/* Relative slack of the inertia triangle inequality. */
#define TRIANGLE_SLACK 1e-9

/* ---------------------------------------------------------------------------
 * Name lookup: open-addressing hash tables from a name to its index.
 * ------------------------------------------------------------------------- */

/* A table of up to n names; keys point into the scene's own name strings. */
typedef struct {
  size_t mask;        /* capacity - 1 (capacity a power of two, >= 2 n) */
  int *slot;          /* (capacity) index into keys, -1 = empty */
  const char **keys;  /* (n) the names, by index; not owned */
} name_table;

/* The loader's private lookup of body and joint names (scene.h: names). */
struct ks_scene_names {
  name_table bodies, joints;
};

/* FNV-1a hash of a NUL-terminated string. */
static uint64_t name_hash(const char *s) {
  uint64_t h = 14695981039346656037ull;
  for (; *s; s++) h = (h ^ (unsigned char)*s) * 1099511628211ull;
  return h;
}

/* Make an empty table for up to n names; 0 or KS_ERR_MEMORY. */
static int table_init(name_table *t, size_t n) {
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  t->mask = cap - 1;
  t->slot = malloc(cap * sizeof *t->slot);
  t->keys = calloc(n ? n : 1, sizeof *t->keys);
  if (!t->slot || !t->keys) return KS_ERR_MEMORY;
  for (size_t i = 0; i < cap; i++) t->slot[i] = -1;
  return KS_OK;
}

/* Release a table's arrays. */
static void table_free(name_table *t) {
  free(t->slot);
  free(t->keys);
  t->slot = NULL;
  t->keys = NULL;
}

/* Index stored under name, or -1. */
static int table_find(const name_table *t, const char *name) {
  if (!t->slot) return -1;
  for (size_t h = (size_t)name_hash(name) & t->mask;; h = (h + 1) & t->mask) {
    int k = t->slot[h];
    if (k < 0) return -1;
    if (!strcmp(t->keys[k], name)) return k;
  }
}

/* Store name under index (the table keeps the pointer). Returns -1, or the
 * index already holding that name (then nothing is stored). */
static int table_insert(name_table *t, const char *name, int index) {
  size_t h = (size_t)name_hash(name) & t->mask;
  for (; t->slot[h] >= 0; h = (h + 1) & t->mask)
    if (!strcmp(t->keys[t->slot[h]], name)) return t->slot[h];
  t->slot[h] = index;
  t->keys[index] = name;
  return -1;
}

/* ---------------------------------------------------------------------------
 * Parse context, errors, warnings, paths.
 * ------------------------------------------------------------------------- */

/* State of one load. */
typedef struct {
  const char *src;   /* file name for messages */
  ks_error *err;     /* where the one error goes (may be NULL) */
  ks_scene *s;       /* the scene being filled */
  int warn_cap;      /* allocated length of s->warnings */
  int strict;        /* KS_SCENE_STRICT: an unknown key is an error */
  char fail_path[PATH_LEN]; /* the JSON path of the error, "" before one */
} parse_ctx;

/* Record a scene error at a JSON path; returns KS_ERR_SCENE. */
static int fail(parse_ctx *c, const char *path, const char *fmt, ...) KS_PRINTF(3, 4);
static int fail(parse_ctx *c, const char *path, const char *fmt, ...) {
  KS_FORMAT_MESSAGE(msg, fmt);
  snprintf(c->fail_path, sizeof c->fail_path, "%s", path);
  return ks_error_set(c->err, KS_ERR_SCENE, "%s: %s: %s", c->src, path, msg);
}

/* Append a warning "FILE: PATH: text"; 0 or KS_ERR_MEMORY. */
static int warn(parse_ctx *c, const char *path, const char *fmt, ...) KS_PRINTF(3, 4);
static int warn(parse_ctx *c, const char *path, const char *fmt, ...) {
  KS_FORMAT_MESSAGE(msg, fmt);
  ks_scene *s = c->s;
  if (s->nwarning == c->warn_cap) {
    int cap = c->warn_cap ? 2 * c->warn_cap : 8;
    char **w = realloc(s->warnings, (size_t)cap * sizeof *w);
    if (!w) return ks_error_set(c->err, KS_ERR_MEMORY, "%s: out of memory", c->src);
    s->warnings = w;
    c->warn_cap = cap;
  }
  size_t len = 4 * (strlen(c->src) + strlen(path) + strlen(msg)) + 5; /* room for escapes */
  char *line = malloc(len);
  if (!line) return ks_error_set(c->err, KS_ERR_MEMORY, "%s: out of memory", c->src);
  snprintf(line, len, "%s: %s: %s", c->src, path, msg);
  ks_text_escape_controls(line, len); /* scene.h: one line each */
  s->warnings[s->nwarning++] = line;
  return KS_OK;
}

/* Out-of-memory error; returns KS_ERR_MEMORY. */
static int fail_memory(parse_ctx *c) {
  return ks_error_set(c->err, KS_ERR_MEMORY, "%s: out of memory", c->src);
}

/* Append the n bytes of s to the path out (length *len), cut at PATH_LEN - 1
 * bytes and then ending in "..." (memcpy, not snprintf: paths are built for
 * every field of every body and joint, 13 % of a 10^5-body load by snprintf). */
static void path_put(char out[PATH_LEN], size_t *len, const char *s, size_t n) {
  if (*len + n >= PATH_LEN) {
    size_t room = PATH_LEN - 1 - *len;
    memcpy(out + *len, s, room);
    memcpy(out + PATH_LEN - 4, "...", 4);
    *len = PATH_LEN - 1;
    return;
  }
  memcpy(out + *len, s, n);
  *len += n;
  out[*len] = '\0';
}

/* Path of a key below base ("base.key", or "key" at the top level). */
static void path_key(char out[PATH_LEN], const char *base, const char *key) {
  size_t len = 0;
  out[0] = '\0';
  if (base[0]) {
    path_put(out, &len, base, strlen(base));
    path_put(out, &len, ".", 1);
  }
  path_put(out, &len, key, strlen(key));
}

/* Path of an array element below base ("base[i]"). */
static void path_index(char out[PATH_LEN], const char *base, size_t i) {
  char digits[24];
  int k = (int)sizeof digits;
  digits[--k] = ']';
  do digits[--k] = (char)('0' + i % 10);
  while ((i /= 10) > 0);
  digits[--k] = '[';
  size_t len = 0;
  out[0] = '\0';
  path_put(out, &len, base, strlen(base));
  path_put(out, &len, digits + k, sizeof digits - (size_t)k);
}

/* What a JSON value is, for messages ("a string", "an array of 2 elements"). */
static const char *json_kind(const ks_json *v, char buf[48]) {
  switch (v->type) {
    case KS_JSON_OBJECT: return "an object";
    case KS_JSON_ARRAY:
      snprintf(buf, 48, "an array of %zu element%s", ks_json_array_size(v),
               ks_json_array_size(v) == 1 ? "" : "s");
      return buf;
    case KS_JSON_STRING: return "a string";
    case KS_JSON_NUMBER: return "a number";
    case KS_JSON_TRUE:
    case KS_JSON_FALSE: return "a boolean";
    case KS_JSON_NULL: return "null";
  }
  return "an unknown value";
}

/* Copy of a string, or NULL when out of memory. */
static char *copy_string(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

/* ---------------------------------------------------------------------------
 * Typed field readers. Each returns 0 or an error code (error recorded).
 * ------------------------------------------------------------------------- */

/* Check that v is an object; warn about each key not in known (NULL-ended). */
static int check_object(parse_ctx *c, const ks_json *v, const char *path, const char *const *known) {
  char kind[48];
  if (!ks_json_is_object(v))
    return fail(c, path[0] ? path : "top level", "expected an object, got %s", json_kind(v, kind));
  for (unsigned m = 0; m < v->n; m++) {
    const char *key = v->u.members[m].key;
    int ok = 0, nknown = 0;
    for (const char *const *k = known; *k && !ok; k++) ok = !strcmp(*k, key);
    if (!ok) {
      char p[PATH_LEN];
      path_key(p, path, key);
      while (known[nknown]) nknown++;
      const char *near = ks_suggest_name(key, known, nknown);
      if (c->strict)
        return near ? fail(c, p, "unknown key (did you mean '%s'?)", near) : fail(c, p, "unknown key");
      int rc = near ? warn(c, p, "unknown key, ignored (did you mean '%s'?)", near) : warn(c, p, "unknown key, ignored");
      if (rc) return rc;
    }
  }
  return KS_OK;
}

/* Field key of obj: NULL if absent; fails (*rc) if absent and required. */
static const ks_json *get_field(parse_ctx *c, const ks_json *obj, const char *path, const char *key,
                         int required, char fpath[PATH_LEN], int *rc) {
  const ks_json *f = ks_json_object_get(obj, key);
  path_key(fpath, path, key);
  *rc = KS_OK;
  if (!f && required) *rc = fail(c, fpath, "required field is missing");
  return f;
}

/* A finite number. */
static int read_number(parse_ctx *c, const ks_json *v, const char *path, double *out) {
  char kind[48];
  if (!ks_json_is_number(v)) return fail(c, path, "expected a number, got %s", json_kind(v, kind));
  double x = ks_json_number_value(v);
  if (!isfinite(x)) return fail(c, path, "not a finite number");
  *out = x;
  return KS_OK;
}

/* A number that must be > 0 (positive) or >= 0 (non-negative). */
static int read_bounded(parse_ctx *c, const ks_json *v, const char *path, int positive, double *out) {
  int rc = read_number(c, v, path, out);
  if (rc) return rc;
  if (positive && !(*out > 0)) return fail(c, path, "must be positive, got %.17g", *out);
  if (!positive && !(*out >= 0)) return fail(c, path, "must not be negative, got %.17g", *out);
  return KS_OK;
}

/* An array of exactly n finite numbers. */
static int read_vector(parse_ctx *c, const ks_json *v, const char *path, size_t n, double *out) {
  char kind[48];
  if (!ks_json_is_array(v) || ks_json_array_size(v) != n)
    return fail(c, path, "expected an array of %zu numbers, got %s", n, json_kind(v, kind));
  for (size_t i = 0; i < n; i++) {
    char p[PATH_LEN];
    path_index(p, path, i);
    int rc = read_number(c, ks_json_array_get(v, i), p, &out[i]);
    if (rc) return rc;
  }
  return KS_OK;
}

/* Check that q (4 numbers at path) is within QUAT_TOL of unit length; normalise it. */
static int check_quaternion(parse_ctx *c, const char *path, double q[4]) {
  double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(fabs(n - 1) <= QUAT_TOL))
    return fail(c, path,
                "quaternion [w, x, y, z] must have unit length (within %g), its length is %.17g",
                QUAT_TOL, n);
  for (int i = 0; i < 4; i++) q[i] /= n;
  return KS_OK;
}

/* A unit quaternion [w, x, y, z] (normalised on return). */
static int read_quaternion(parse_ctx *c, const ks_json *v, const char *path, double q[4]) {
  int rc = read_vector(c, v, path, 4, q);
  return rc ? rc : check_quaternion(c, path, q);
}

/* A string. */
static int read_string(parse_ctx *c, const ks_json *v, const char *path, const char **out) {
  char kind[48];
  if (!ks_json_is_string(v)) return fail(c, path, "expected a string, got %s", json_kind(v, kind));
  *out = ks_json_string_value(v);
  return KS_OK;
}

/* A body or joint name: non-empty, and usable as a CSV column prefix. */
static int read_name(parse_ctx *c, const ks_json *v, const char *path, const char **out) {
  int rc = read_string(c, v, path, out);
  if (rc) return rc;
  if (!(*out)[0]) return fail(c, path, "empty name");
  for (const char *p = *out; *p; p++)
    if ((unsigned char)*p < 0x20 || *p == ',' || *p == '"' || *p == 0x7f)
      return fail(c, path,
                  "name '%s' contains a comma, a double quote or a control character "
                  "(names become CSV column names)",
                  *out);
  return KS_OK;
}

/* A body reference: a body name or "ground" (-1). */
static int read_body_ref(parse_ctx *c, const ks_json *v, const char *path, int *out) {
  const char *name;
  char kind[48];
  if (!ks_json_is_string(v))
    return fail(c, path, "expected a string (a body name or \"ground\"), got %s", json_kind(v, kind));
  name = ks_json_string_value(v);
  int k = ks_scene_body_index(c->s, name);
  if (k == -2) return fail(c, path, "unknown body '%s'", name);
  *out = k;
  return KS_OK;
}

/* "body 'NAME'" or "the ground", for messages. */
static const char *body_label(const ks_scene *s, int k, char buf[PATH_LEN]) {
  if (k < 0) return "the ground";
  snprintf(buf, PATH_LEN, "body '%s'", s->bodies[k].name);
  return buf;
}

/* ---------------------------------------------------------------------------
 * Inertia.
 * ------------------------------------------------------------------------- */

/* Eigenvalues of the symmetric 3x3 tensor a (cyclic Jacobi), ascending. */
static void sym3_eigenvalues(double ev[3], const double a_in[3][3]) {
  double a[3][3];
  memcpy(a, a_in, sizeof a);
  for (int sweep = 0; sweep < 60; sweep++) {
    double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
    double diag = fabs(a[0][0]) + fabs(a[1][1]) + fabs(a[2][2]);
    if (off == 0 || off <= 1e-300 + 1e-18 * diag) break;
    for (int p = 0; p < 2; p++) {
      for (int q = p + 1; q < 3; q++) {
        if (a[p][q] == 0) continue;
        double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
        double cs = 1 / sqrt(t * t + 1), sn = t * cs;
        for (int k = 0; k < 3; k++) { /* columns p, q */
          double akp = a[k][p], akq = a[k][q];
          a[k][p] = cs * akp - sn * akq;
          a[k][q] = sn * akp + cs * akq;
        }
        for (int k = 0; k < 3; k++) { /* rows p, q */
          double apk = a[p][k], aqk = a[q][k];
          a[p][k] = cs * apk - sn * aqk;
          a[q][k] = sn * apk + cs * aqk;
        }
      }
    }
  }
  ev[0] = a[0][0];
  ev[1] = a[1][1];
  ev[2] = a[2][2];
  for (int i = 0; i < 2; i++) /* sort three values */
    for (int k = 0; k < 2 - i; k++)
      if (ev[k] > ev[k + 1]) {
        double t = ev[k];
        ev[k] = ev[k + 1];
        ev[k + 1] = t;
      }
}

/* Check a rigid body's inertia [Ixx Iyy Izz Ixy Ixz Iyz]: positive definite
 * and the principal moments obey the triangle inequality. */
static int check_inertia(parse_ctx *c, const char *path, const double in[6]) {
  const double t[3][3] = {{in[0], in[3], in[4]}, {in[3], in[1], in[5]}, {in[4], in[5], in[2]}};
  double ev[3];
  sym3_eigenvalues(ev, t);
  if (!(ev[0] > 0))
    return fail(c, path,
                "inertia is not positive definite (principal moments %.6g, %.6g, %.6g); "
                "use [0, 0, 0] or no inertia for a particle",
                ev[0], ev[1], ev[2]);
  if (ev[2] > ev[0] + ev[1] + TRIANGLE_SLACK * (ev[0] + ev[1] + ev[2]))
    return fail(c, path,
                "principal moments %.6g, %.6g, %.6g break the triangle inequality "
                "(each must be at most the sum of the other two)",
                ev[0], ev[1], ev[2]);
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * Scene objects.
 * ------------------------------------------------------------------------- */

/* Parse bodies[i] into b and register its name. */
static int parse_body(parse_ctx *c, const ks_json *v, size_t i, ks_scene_body *b) {
  static const char *const known[] = {"name", "mass", "inertia", "position", "rotation",
                                      "velocity", "angular_velocity", NULL};
  char path[PATH_LEN], fp[PATH_LEN];
  int rc;
  path_index(path, "bodies", i);
  if ((rc = check_object(c, v, path, known))) return rc;
  b->rotation[0] = 1;

  const char *name = NULL;
  const ks_json *f = get_field(c, v, path, "name", 1, fp, &rc);
  if (rc || (rc = read_name(c, f, fp, &name))) return rc;
  if (!strcmp(name, "ground")) return fail(c, fp, "'ground' is reserved for the fixed world body");
  if (!(b->name = copy_string(name))) return fail_memory(c);
  int other = table_insert(&c->s->names->bodies, b->name, (int)i);
  if (other >= 0) return fail(c, fp, "duplicate body name '%s' (also bodies[%d])", name, other);

  f = get_field(c, v, path, "mass", 1, fp, &rc);
  if (rc || (rc = read_bounded(c, f, fp, 1, &b->mass))) return rc;

  f = get_field(c, v, path, "inertia", 0, fp, &rc);
  if (f) {
    char kind[48];
    size_t n = ks_json_is_array(f) ? ks_json_array_size(f) : 0;
    if (n != 3 && n != 6)
      return fail(c, fp, "expected an array of 3 numbers [Ixx, Iyy, Izz] or 6 [Ixx, Iyy, Izz, Ixy, Ixz, Iyz], got %s",
                  json_kind(f, kind));
    if ((rc = read_vector(c, f, fp, n, b->inertia))) return rc;
  }
  int zero = 1;
  for (int k = 0; k < 6; k++) zero = zero && b->inertia[k] == 0;
  b->is_particle = zero;
  if (!zero && (rc = check_inertia(c, fp, b->inertia))) return rc;

  struct {
    const char *key;
    double *dst;
    int *has;
  } vec[] = {{"position", b->position, &b->has_position},
             {"velocity", b->velocity, &b->has_velocity},
             {"angular_velocity", b->angular_velocity, &b->has_angular_velocity}};
  for (size_t k = 0; k < sizeof vec / sizeof vec[0]; k++) {
    f = get_field(c, v, path, vec[k].key, 0, fp, &rc);
    if (!f) continue;
    if ((rc = read_vector(c, f, fp, 3, vec[k].dst))) return rc;
    *vec[k].has = 1;
  }
  f = get_field(c, v, path, "rotation", 0, fp, &rc);
  if (f) {
    if ((rc = read_quaternion(c, f, fp, b->rotation))) return rc;
    b->has_rotation = 1;
  }
  if (b->is_particle) {
    const char *orient[] = {"rotation", "angular_velocity"};
    for (int k = 0; k < 2; k++)
      if (ks_json_object_get(v, orient[k])) {
        path_key(fp, path, orient[k]);
        if ((rc = warn(c, fp, "ignored: body '%s' is a particle (no inertia), it has no orientation",
                       b->name)))
          return rc;
      }
  }
  return KS_OK;
}

/* Parse a joint frame {position, rotation} at path (absent: origin, identity). */
static int parse_frame(parse_ctx *c, const ks_json *v, const char *path, double pos[3], double rot[4]) {
  static const char *const known[] = {"position", "rotation", NULL};
  char fp[PATH_LEN];
  int rc;
  rot[0] = 1;
  if (!v) return KS_OK;
  if ((rc = check_object(c, v, path, known))) return rc;
  const ks_json *f = get_field(c, v, path, "position", 0, fp, &rc);
  if (f && (rc = read_vector(c, f, fp, 3, pos))) return rc;
  f = get_field(c, v, path, "rotation", 0, fp, &rc);
  if (f && (rc = read_quaternion(c, f, fp, rot))) return rc;
  return KS_OK;
}

/* What the coordinates of a multi-coordinate joint type are, for messages. */
static const char *coordinate_hint(ks_joint_type t, int rates) {
  switch (t) {
    case KS_JOINT_SPHERICAL: return rates ? " (angular velocity in child-frame axes)" : " (quaternion [w, x, y, z])";
    case KS_JOINT_UNIVERSAL: return rates ? "" : " (about parent z, then about child x)";
    case KS_JOINT_CYLINDRICAL: return rates ? "" : " (translation along z, rotation about z)";
    case KS_JOINT_PLANAR: return rates ? "" : " (x, y, rotation about z)";
    case KS_JOINT_FREE: return rates ? " (velocity in parent axes, angular velocity in child axes)" : " ([x, y, z, w, qx, qy, qz])";
    default: return "";
  }
}

/* Read q0 or u0 (n values; a number when n is 1) of a joint of type t. */
static int read_coordinates(parse_ctx *c, const ks_json *v, const char *path, ks_joint_type t,
                            int n, int rates, double *out) {
  char kind[48];
  if (n == 0)
    return fail(c, path, "a %s joint has no coordinates, so no %s", ks_joint_type_name(t),
                rates ? "u0" : "q0");
  if (n == 1) {
    if (ks_json_is_array(v) && ks_json_array_size(v) == 1) v = ks_json_array_get(v, 0);
    return read_number(c, v, path, out);
  }
  if (!ks_json_is_array(v) || ks_json_array_size(v) != (size_t)n)
    return fail(c, path, "a %s joint has %d %s%s: expected an array of %d numbers, got %s",
                ks_joint_type_name(t), n, rates ? "rates" : "coordinates", coordinate_hint(t, rates), n,
                json_kind(v, kind));
  int rc = read_vector(c, v, path, (size_t)n, out);
  if (rc || rates) return rc;
  if (t == KS_JOINT_SPHERICAL) return check_quaternion(c, path, out);
  if (t == KS_JOINT_FREE) {
    char p[PATH_LEN];
    snprintf(p, PATH_LEN, "%s[3..6]", path);
    return check_quaternion(c, p, out + 3);
  }
  return KS_OK;
}

/* Parse joints[i] into j and register its name (bodies already parsed). */
static int parse_joint(parse_ctx *c, const ks_json *v, size_t i, ks_scene_joint *j) {
  static const char *const known[] = {"name", "type", "parent", "child", "parent_frame",
                                      "child_frame", "q0", "u0", "hold", "length", NULL};
  const ks_scene *s = c->s;
  char path[PATH_LEN], fp[PATH_LEN], lb[PATH_LEN];
  int rc;
  path_index(path, "joints", i);
  if ((rc = check_object(c, v, path, known))) return rc;

  const char *str = NULL;
  const ks_json *f = get_field(c, v, path, "name", 1, fp, &rc);
  if (rc || (rc = read_name(c, f, fp, &str))) return rc;
  if (!(j->name = copy_string(str))) return fail_memory(c);
  int other = table_insert(&c->s->names->joints, j->name, (int)i);
  if (other >= 0) return fail(c, fp, "duplicate joint name '%s' (also joints[%d])", str, other);

  f = get_field(c, v, path, "type", 1, fp, &rc);
  if (rc || (rc = read_string(c, f, fp, &str))) return rc;
  if (ks_joint_type_from_name(str, &j->type))
    return fail(c, fp,
                "unknown joint type '%s' (known: revolute, prismatic, spherical, universal, "
                "cylindrical, planar, fixed, free, distance)",
                str);
  j->nq = ks_joint_type_nq(j->type);
  j->nu = ks_joint_type_nu(j->type);

  f = get_field(c, v, path, "parent", 1, fp, &rc);
  if (rc || (rc = read_body_ref(c, f, fp, &j->parent))) return rc;
  char cp[PATH_LEN];
  f = get_field(c, v, path, "child", 1, cp, &rc);
  if (rc || (rc = read_body_ref(c, f, cp, &j->child))) return rc;
  if (j->parent == j->child)
    return fail(c, cp, "the joint connects %s to itself", body_label(s, j->child, lb));
  if (j->type != KS_JOINT_DISTANCE) {
    for (int side = 0; side < 2; side++) {
      int k = side ? j->child : j->parent;
      if (k >= 0 && s->bodies[k].is_particle)
        return fail(c, side ? cp : fp,
                    "body '%s' is a particle (no inertia) and a %s joint constrains orientation: "
                    "only a distance joint can attach a particle",
                    s->bodies[k].name, ks_joint_type_name(j->type));
    }
  }

  f = get_field(c, v, path, "parent_frame", 0, fp, &rc);
  if ((rc = parse_frame(c, f, fp, j->parent_pos, j->parent_rot))) return rc;
  f = get_field(c, v, path, "child_frame", 0, fp, &rc);
  if ((rc = parse_frame(c, f, fp, j->child_pos, j->child_rot))) return rc;

  if (j->type == KS_JOINT_SPHERICAL) j->q0[0] = 1;
  if (j->type == KS_JOINT_FREE) j->q0[3] = 1;
  f = get_field(c, v, path, "q0", 0, fp, &rc);
  if (f) {
    if ((rc = read_coordinates(c, f, fp, j->type, j->nq, 0, j->q0))) return rc;
    j->has_q0 = 1;
  }
  f = get_field(c, v, path, "u0", 0, fp, &rc);
  if (f) {
    if ((rc = read_coordinates(c, f, fp, j->type, j->nu, 1, j->u0))) return rc;
    j->has_u0 = 1;
  }
  f = get_field(c, v, path, "hold", 0, fp, &rc);
  if (f) {
    char kind[48];
    if (!ks_json_is_boolean(f)) return fail(c, fp, "expected true or false, got %s", json_kind(f, kind));
    j->hold = ks_json_is_true(f);
    if (j->hold && j->nq == 0) {
      if ((rc = warn(c, fp, "ignored: a %s joint has no coordinates to hold", ks_joint_type_name(j->type))))
        return rc;
      j->hold = 0;
    }
  }

  f = get_field(c, v, path, "length", 0, fp, &rc);
  if (f && j->type != KS_JOINT_DISTANCE) {
    if ((rc = warn(c, fp, "ignored: only distance joints have a length"))) return rc;
  } else if (f) {
    if ((rc = read_bounded(c, f, fp, 1, &j->length))) return rc;
    j->has_length = 1;
  }
  return KS_OK;
}

/* Parse forces[i] into fo (bodies and joints already parsed). */
static int parse_force(parse_ctx *c, const ks_json *v, size_t i, ks_scene_force *fo) {
  static const char *const known_torque[] = {"type", "joint", "value", NULL};
  static const char *const known_spring[] = {"type", "body1", "point1", "body2", "point2",
                                             "stiffness", "damping", "rest_length", NULL};
  const ks_scene *s = c->s;
  char path[PATH_LEN], fp[PATH_LEN], kind[48];
  int rc;
  path_index(path, "forces", i);
  if (!ks_json_is_object(v)) return fail(c, path, "expected an object, got %s", json_kind(v, kind));
  const char *str = NULL;
  const ks_json *f = get_field(c, v, path, "type", 1, fp, &rc);
  if (rc || (rc = read_string(c, f, fp, &str))) return rc;
  fo->body1 = fo->body2 = fo->joint = -1;
  if (!strcmp(str, "joint_torque")) {
    fo->type = KS_FORCE_JOINT_TORQUE;
    if ((rc = check_object(c, v, path, known_torque))) return rc;
    f = get_field(c, v, path, "joint", 1, fp, &rc);
    if (rc || (rc = read_string(c, f, fp, &str))) return rc;
    fo->joint = ks_scene_joint_index(s, str);
    if (fo->joint < 0) return fail(c, fp, "unknown joint '%s'", str);
    const ks_scene_joint *j = &s->joints[fo->joint];
    if (j->nq == 0)
      return fail(c, fp, "joint '%s' is a %s joint: it has no coordinate for a torque or force to act on",
                  j->name, ks_joint_type_name(j->type));
    f = get_field(c, v, path, "value", 1, fp, &rc);
    if (rc || (rc = read_number(c, f, fp, &fo->value))) return rc;
  } else if (!strcmp(str, "spring")) {
    fo->type = KS_FORCE_SPRING;
    if ((rc = check_object(c, v, path, known_spring))) return rc;
    f = get_field(c, v, path, "body1", 1, fp, &rc);
    if (rc || (rc = read_body_ref(c, f, fp, &fo->body1))) return rc;
    f = get_field(c, v, path, "point1", 0, fp, &rc);
    if (f && (rc = read_vector(c, f, fp, 3, fo->point1))) return rc;
    f = get_field(c, v, path, "body2", 1, fp, &rc);
    if (rc || (rc = read_body_ref(c, f, fp, &fo->body2))) return rc;
    if (fo->body1 == fo->body2) {
      char lb[PATH_LEN];
      return fail(c, fp, "the spring connects %s to itself", body_label(s, fo->body2, lb));
    }
    f = get_field(c, v, path, "point2", 0, fp, &rc);
    if (f && (rc = read_vector(c, f, fp, 3, fo->point2))) return rc;
    f = get_field(c, v, path, "stiffness", 1, fp, &rc);
    if (rc || (rc = read_bounded(c, f, fp, 0, &fo->stiffness))) return rc;
    f = get_field(c, v, path, "damping", 0, fp, &rc);
    if (f && (rc = read_bounded(c, f, fp, 0, &fo->damping))) return rc;
    f = get_field(c, v, path, "rest_length", 0, fp, &rc);
    if (f) {
      if ((rc = read_bounded(c, f, fp, 0, &fo->rest_length))) return rc;
      fo->has_rest_length = 1;
    }
  } else {
    return fail(c, fp, "unknown force type '%s' (known: joint_torque, spring)", str);
  }
  return KS_OK;
}

/* Parse the "simulation" object. */
static int parse_simulation(parse_ctx *c, const ks_json *v) {
  static const char *const known[] = {"t_end", "dt_out", NULL};
  ks_scene *s = c->s;
  char fp[PATH_LEN];
  int rc;
  if ((rc = check_object(c, v, "simulation", known))) return rc;
  const ks_json *f = get_field(c, v, "simulation", "t_end", 0, fp, &rc);
  if (f) {
    if ((rc = read_bounded(c, f, fp, 1, &s->t_end))) return rc;
    s->has_t_end = 1;
  }
  f = get_field(c, v, "simulation", "dt_out", 0, fp, &rc);
  if (f) {
    if ((rc = read_bounded(c, f, fp, 1, &s->dt_out))) return rc;
    s->has_dt_out = 1;
  }
  return KS_OK;
}

/* Check that an array field is an array; returns its length in *n. */
static int read_array(parse_ctx *c, const ks_json *v, const char *path, size_t *n) {
  char kind[48];
  if (!ks_json_is_array(v)) return fail(c, path, "expected an array, got %s", json_kind(v, kind));
  *n = ks_json_array_size(v);
  if (*n > (size_t)INT32_MAX / 2) return fail(c, path, "too many elements");
  return KS_OK;
}

/* Warn about each body that no joint and no spring touches. */
static int warn_unconnected(parse_ctx *c) {
  const ks_scene *s = c->s;
  unsigned char *used = calloc((size_t)s->nbody + 1, 1);
  if (!used) return fail_memory(c);
  for (int i = 0; i < s->njoint; i++) {
    if (s->joints[i].parent >= 0) used[s->joints[i].parent] = 1;
    if (s->joints[i].child >= 0) used[s->joints[i].child] = 1;
  }
  for (int i = 0; i < s->nforce; i++) {
    if (s->forces[i].type != KS_FORCE_SPRING) continue;
    if (s->forces[i].body1 >= 0) used[s->forces[i].body1] = 1;
    if (s->forces[i].body2 >= 0) used[s->forces[i].body2] = 1;
  }
  int rc = KS_OK;
  for (int i = 0; i < s->nbody && !rc; i++) {
    if (used[i]) continue;
    char p[PATH_LEN];
    path_index(p, "bodies", (size_t)i);
    rc = warn(c, p, "body '%s' is not connected to anything: it moves freely from its given state",
              s->bodies[i].name);
  }
  free(used);
  return rc;
}

/* A warning of the numeric checks (scene_check.c) into scene->warnings. */
static int warn_numbers(void *ctx, const char *path, const char *text) {
  return warn(ctx, path, "%s", text);
}

/* Fill c->s from the parsed document root. */
static int parse_scene(parse_ctx *c, const ks_json *root) {
  static const char *const known[] = {"name", "gravity", "bodies", "joints", "forces", "simulation", NULL};
  ks_scene *s = c->s;
  char fp[PATH_LEN];
  size_t n = 0;
  int rc;
  if ((rc = check_object(c, root, "", known))) return rc;

  const char *str = "";
  const ks_json *f = get_field(c, root, "", "name", 0, fp, &rc);
  if (f && (rc = read_string(c, f, fp, &str))) return rc;
  if (!(s->name = copy_string(str))) return fail_memory(c);

  f = get_field(c, root, "", "gravity", 0, fp, &rc);
  if (f && (rc = read_vector(c, f, fp, 3, s->gravity))) return rc;

  const ks_json *bodies = get_field(c, root, "", "bodies", 1, fp, &rc);
  if (rc || (rc = read_array(c, bodies, fp, &n))) return rc;
  if (n == 0) return fail(c, fp, "a scene needs at least one body");
  const ks_json *joints = get_field(c, root, "", "joints", 0, fp, &rc);
  size_t nj = 0;
  if (joints && (rc = read_array(c, joints, fp, &nj))) return rc;

  if (!(s->names = calloc(1, sizeof *s->names))) return fail_memory(c);
  if (table_init(&s->names->bodies, n) || table_init(&s->names->joints, nj)) return fail_memory(c);

  if (!(s->bodies = calloc(n, sizeof *s->bodies))) return fail_memory(c);
  for (size_t i = 0; i < n; i++) {
    s->nbody = (int)i + 1; /* counted first: a failed body's name is freed too */
    if ((rc = parse_body(c, ks_json_array_get(bodies, i), i, &s->bodies[i]))) return rc;
  }

  if (nj && !(s->joints = calloc(nj, sizeof *s->joints))) return fail_memory(c);
  for (size_t i = 0; i < nj; i++) {
    s->njoint = (int)i + 1;
    if ((rc = parse_joint(c, ks_json_array_get(joints, i), i, &s->joints[i]))) return rc;
  }

  const ks_json *forces = get_field(c, root, "", "forces", 0, fp, &rc);
  if (forces) {
    if ((rc = read_array(c, forces, fp, &n))) return rc;
    if (n && !(s->forces = calloc(n, sizeof *s->forces))) return fail_memory(c);
    for (size_t i = 0; i < n; i++) {
      s->nforce = (int)i + 1;
      if ((rc = parse_force(c, ks_json_array_get(forces, i), i, &s->forces[i]))) return rc;
    }
  }

  f = get_field(c, root, "", "simulation", 0, fp, &rc);
  if (f && (rc = parse_simulation(c, f))) return rc;

  if ((rc = warn_unconnected(c))) return rc;
  return ks_scene_check_numbers_at(s, warn_numbers, c, c->err, c->fail_path);
}

/* ---------------------------------------------------------------------------
 * Public entry points.
 * ------------------------------------------------------------------------- */

/* Give the heap pages that parsing freed back to the system (the tree's
 * first blocks and work stacks, malloc'ed; its large blocks are unmapped),
 * before the model and the integrator allocate their arrays (large blocks,
 * mmap'ed, which cannot reuse them), so that they do not stay resident and
 * count in the run's peak. */
static void release_freed_heap(void) {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

/* Put the line and column of the error's JSON path in text after the source
 * of err's "SOURCE: PATH: ..." line: "SOURCE:LINE:COL: PATH: ...". Only
 * after an error: the text is walked once more (json_locate.h). */
static void error_position(ks_error *err, const char *source, const char *text, size_t len, const char *path) {
  size_t n = strlen(source);
  int line, col;
  if (!err || strncmp(err->text, source, n) || strncmp(err->text + n, ": ", 2) ||
      ks_json_locate(text, len, path, &line, &col) < 0)
    return;
  char rest[KS_ERROR_TEXT];
  memcpy(rest, err->text + n, sizeof rest - n);
  snprintf(err->text + n, sizeof err->text - n, ":%d:%d%s", line, col, rest);
}

/* The error of malformed text: jansson's message and place (the tree of
 * json_dom.c finds that the text is malformed, not why); should jansson take
 * the text, the place json_dom.c stopped at. Returns KS_ERR_JSON. */
static int malformed(ks_error *err, const char *source, const char *text, size_t len, size_t bad) {
  json_error_t jerr;
  json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES | JSON_DECODE_INT_AS_REAL, &jerr);
  if (!root)
    return ks_error_set(err, KS_ERR_JSON, "%s:%d:%d: malformed JSON: %s", source, jerr.line, jerr.column, jerr.text);
  json_decref(root);
  int line, col;
  ks_json_offset_position(text, bad, &line, &col);
  return ks_error_set(err, KS_ERR_JSON, "%s:%d:%d: malformed JSON", source, line, col);
}

/* Parse len bytes of JSON text into a new scene (*out), or record the error. */
static int load_buffer(const char *text, size_t len, const char *source, int flags, ks_scene **out,
                       ks_error *err) {
  *out = NULL;
  if (len >= 3 && !memcmp(text, "\xEF\xBB\xBF", 3)) { /* a UTF-8 byte-order mark (editors on Windows): skipped */
    text += 3;
    len -= 3;
  }
  ks_json_doc *doc = NULL;
  size_t bad = 0;
  int prc = ks_json_parse(text, len, &doc, &bad);
  if (prc < 0) return ks_error_set(err, KS_ERR_MEMORY, "%s: out of memory parsing the scene", source);
  if (prc) return malformed(err, source, text, len, bad);
  parse_ctx c = {source, err, calloc(1, sizeof(ks_scene)), 0, (flags & KS_SCENE_STRICT) != 0, ""};
  int rc;
  if (!c.s) {
    rc = fail_memory(&c);
  } else {
    c.s->t_end = 1.0;
    c.s->dt_out = 0.01;
    c.s->source = copy_string(source);
    rc = c.s->source ? parse_scene(&c, ks_json_root(doc)) : fail_memory(&c);
  }
  ks_json_free(&doc);
  release_freed_heap();
  if (rc) {
    if (rc == KS_ERR_SCENE && c.fail_path[0] && !(flags & KS_SCENE_NO_POSITION))
      error_position(err, source, text, len, c.fail_path);
    ks_scene_free(&c.s);
    return rc;
  }
  *out = c.s;
  return KS_OK;
}

/* Fault in the pages of a large buffer in one call (Linux 5.14's
 * MADV_POPULATE_WRITE) rather than one page fault per 4 KB while fread fills
 * it: 7 % of a 32 MB scene's load on a virtual machine. Elsewhere, or when the
 * kernel does not know the advice, nothing. */
static void prefault(void *buf, size_t n) {
#ifdef MADV_POPULATE_WRITE
  long page = sysconf(_SC_PAGESIZE);
  if (page <= 0 || n < ((size_t)1 << 20)) return;
  uintptr_t a = ((uintptr_t)buf + (uintptr_t)page - 1) & ~((uintptr_t)page - 1);
  uintptr_t b = ((uintptr_t)buf + n) & ~((uintptr_t)page - 1);
  if (b > a) (void)madvise((void *)a, b - a, MADV_POPULATE_WRITE);
#else
  (void)buf;
  (void)n;
#endif
}

/* Parse and validate a scene file. */
int ks_scene_load_file(const char *path, ks_scene **out, ks_error *err) {
  return ks_scene_load_file_flags(path, 0, out, err);
}

/* Parse and validate a scene file; flags: KS_SCENE_STRICT. */
int ks_scene_load_file_flags(const char *path, int flags, ks_scene **out, ks_error *err) {
  *out = NULL;
  FILE *fp = fopen(path, "rb");
  if (!fp) return ks_error_set(err, KS_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
  size_t cap = 0, len = 0;
  char *buf = NULL;
  if (!fseek(fp, 0, SEEK_END)) { /* a regular file: try to read it in one go */
    long size = ftell(fp);
    /* a directory reports LONG_MAX */
    if (size > 0 && size < LONG_MAX && (unsigned long)size <= SIZE_MAX / 4 && (buf = malloc((size_t)size + 1)))
      prefault(buf, cap = (size_t)size + 1);
    rewind(fp);
  }
  if (!buf) buf = malloc(cap = 1 << 16); /* a pipe, or no usable size */
  int rc = KS_OK;
  while (buf) {
    len += fread(buf + len, 1, cap - len, fp);
    if (len < cap) break;
    char *bigger = cap <= SIZE_MAX / 2 ? realloc(buf, cap * 2) : NULL;
    if (!bigger) {
      free(buf);
      buf = NULL;
      break;
    }
    buf = bigger;
    cap *= 2;
  }
  if (!buf)
    rc = ks_error_set(err, KS_ERR_MEMORY, "%s: out of memory reading the file", path);
  else if (ferror(fp))
    rc = ks_error_set(err, KS_ERR_IO, "%s: cannot read: %s", path, strerror(errno));
  fclose(fp);
  if (!rc && ks_scene_is_xml(path, buf, len)) rc = ks_scene_load_xml(buf, len, path, out, err); /* URDF, MJCF */
  else if (!rc) rc = load_buffer(buf, len, path, flags, out, err);
  free(buf);
  return rc;
}

/* Parse and validate a scene from text in memory; source names it in messages. */
int ks_scene_load_string(const char *text, const char *source, ks_scene **out, ks_error *err) {
  return ks_scene_load_string_flags(text, source, 0, out, err);
}

/* The same with flags (KS_SCENE_STRICT). */
int ks_scene_load_string_flags(const char *text, const char *source, int flags, ks_scene **out, ks_error *err) {
  if (!source) source = "<string>";
  if (!text) {
    *out = NULL;
    return ks_error_set(err, KS_ERR_ARGUMENT, "%s: no scene text", source);
  }
  size_t len = strlen(text);
  if (ks_scene_is_xml(NULL, text, len)) return ks_scene_load_xml(text, len, source, out, err); /* URDF, MJCF */
  return load_buffer(text, len, source, flags, out, err);
}

/* Free a scene and set the pointer to NULL. */
void ks_scene_free(ks_scene **scene) {
  if (!scene || !*scene) return;
  ks_scene *s = *scene;
  for (int i = 0; i < s->nbody; i++) free(s->bodies[i].name);
  for (int i = 0; i < s->njoint; i++) free(s->joints[i].name);
  for (int i = 0; i < s->nwarning; i++) free(s->warnings[i]);
  if (s->names) {
    table_free(&s->names->bodies);
    table_free(&s->names->joints);
    free(s->names);
  }
  free(s->bodies);
  free(s->joints);
  free(s->forces);
  free(s->warnings);
  free(s->source);
  free(s->name);
  free(s);
  *scene = NULL;
}

/* Build the name lookup of a scene assembled in memory (bodies and joints
 * filled in); KS_ERR_SCENE on a duplicate or reserved name. */
int ks_scene_index_names(ks_scene *s, ks_error *err) {
  const char *src = s->source ? s->source : "<scene>";
  if (s->names) {
    table_free(&s->names->bodies);
    table_free(&s->names->joints);
  } else if (!(s->names = calloc(1, sizeof *s->names))) {
    return ks_error_set(err, KS_ERR_MEMORY, "%s: out of memory", src);
  }
  if (table_init(&s->names->bodies, (size_t)s->nbody) || table_init(&s->names->joints, (size_t)s->njoint))
    return ks_error_set(err, KS_ERR_MEMORY, "%s: out of memory", src);
  for (int i = 0; i < s->nbody; i++) {
    const char *name = s->bodies[i].name;
    int other = strcmp(name, "ground") ? table_insert(&s->names->bodies, name, i) : i;
    if (other >= 0)
      return ks_error_set(err, KS_ERR_SCENE, "%s: bodies[%d].name: %s body name '%s'", src, i,
                          other == i ? "reserved" : "duplicate", name);
  }
  for (int i = 0; i < s->njoint; i++)
    if (table_insert(&s->names->joints, s->joints[i].name, i) >= 0)
      return ks_error_set(err, KS_ERR_SCENE, "%s: joints[%d].name: duplicate joint name '%s'", src, i,
                          s->joints[i].name);
  return KS_OK;
}

/* Index of a body by name: -1 for "ground", -2 if unknown. */
int ks_scene_body_index(const ks_scene *s, const char *name) {
  if (!strcmp(name, "ground")) return -1;
  if (s->names) {
    int k = table_find(&s->names->bodies, name);
    return k >= 0 ? k : -2;
  }
  for (int i = 0; i < s->nbody; i++)
    if (!strcmp(s->bodies[i].name, name)) return i;
  return -2;
}

/* Index of a joint by name: -1 if unknown. */
int ks_scene_joint_index(const ks_scene *s, const char *name) {
  if (s->names) return table_find(&s->names->joints, name);
  for (int i = 0; i < s->njoint; i++)
    if (!strcmp(s->joints[i].name, name)) return i;
  return -1;
}
