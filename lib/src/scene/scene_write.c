/* A scene as kanesim JSON (apps/scenes/FORMAT.md): every field the loader
 * reads, numbers as %.17g, so that loading the text gives the same scene
 * (`kanesim convert`, the round-trip tests). Streamed: no whole-scene buffer. */
#include <stdio.h>

#include "kanesim/scene.h"

/* A JSON string: quotes, backslashes and control characters escaped. */
static void put_string(FILE *f, const char *s) {
  fputc('"', f);
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
    else if (*p < 0x20 || *p == 0x7f) fprintf(f, "\\u%04x", *p);
    else fputc(*p, f);
  }
  fputc('"', f);
}

/* [a, b, ...] of n numbers. */
static void put_vector(FILE *f, const double *v, int n) {
  fputc('[', f);
  for (int i = 0; i < n; i++) fprintf(f, "%s%.17g", i ? ", " : "", v[i]);
  fputc(']', f);
}

/* , "key": [..] */
static void put_field(FILE *f, const char *key, const double *v, int n) {
  fprintf(f, ", \"%s\": ", key);
  put_vector(f, v, n);
}

/* A body reference: its name or "ground". */
static void put_body_ref(FILE *f, const ks_scene *s, int b) { put_string(f, b < 0 ? "ground" : s->bodies[b].name); }

/* "key": {"position": .., "rotation": ..}, a joint frame. */
static void put_frame(FILE *f, const char *key, const double pos[3], const double rot[4]) {
  fprintf(f, "\"%s\": {\"position\": ", key);
  put_vector(f, pos, 3);
  fputs(", \"rotation\": ", f);
  put_vector(f, rot, 4);
  fputc('}', f);
}

/* Coordinates or rates: a number for one, an array otherwise. */
static void put_coordinates(FILE *f, const char *key, const double *v, int n) {
  if (n == 1) fprintf(f, ", \"%s\": %.17g", key, v[0]);
  else put_field(f, key, v, n);
}

/* Write scene s as JSON text to f. */
int ks_scene_write_json(FILE *f, const ks_scene *s) {
  fputs("{\n  \"name\": ", f);
  put_string(f, s->name ? s->name : "");
  fputs(",\n  \"gravity\": ", f);
  put_vector(f, s->gravity, 3);
  fputs(",\n  \"bodies\": [", f);
  for (int i = 0; i < s->nbody; i++) {
    const ks_scene_body *b = &s->bodies[i];
    fputs(i ? ",\n    {\"name\": " : "\n    {\"name\": ", f);
    put_string(f, b->name);
    fprintf(f, ", \"mass\": %.17g", b->mass);
    if (!b->is_particle) {
      int products = b->inertia[3] != 0 || b->inertia[4] != 0 || b->inertia[5] != 0;
      put_field(f, "inertia", b->inertia, products ? 6 : 3);
    }
    if (b->has_position) put_field(f, "position", b->position, 3);
    if (b->has_rotation) put_field(f, "rotation", b->rotation, 4);
    if (b->has_velocity) put_field(f, "velocity", b->velocity, 3);
    if (b->has_angular_velocity) put_field(f, "angular_velocity", b->angular_velocity, 3);
    fputc('}', f);
  }
  fputs("\n  ],\n  \"joints\": [", f);
  for (int i = 0; i < s->njoint; i++) {
    const ks_scene_joint *j = &s->joints[i];
    fputs(i ? ",\n    {\"name\": " : "\n    {\"name\": ", f);
    put_string(f, j->name);
    fprintf(f, ", \"type\": \"%s\", \"parent\": ", ks_joint_type_name(j->type));
    put_body_ref(f, s, j->parent);
    fputs(", \"child\": ", f);
    put_body_ref(f, s, j->child);
    fputs(",\n     ", f);
    put_frame(f, "parent_frame", j->parent_pos, j->parent_rot);
    fputs(",\n     ", f);
    put_frame(f, "child_frame", j->child_pos, j->child_rot);
    if (j->has_q0 && j->nq) put_coordinates(f, "q0", j->q0, j->nq);
    if (j->has_u0 && j->nu) put_coordinates(f, "u0", j->u0, j->nu);
    if (j->type == KS_JOINT_DISTANCE && j->has_length) fprintf(f, ", \"length\": %.17g", j->length);
    if (j->hold) fputs(", \"hold\": true", f);
    fputc('}', f);
  }
  fputs("\n  ],\n  \"forces\": [", f);
  for (int i = 0; i < s->nforce; i++) {
    const ks_scene_force *fo = &s->forces[i];
    fputs(i ? ",\n    {\"type\": " : "\n    {\"type\": ", f);
    if (fo->type == KS_FORCE_JOINT_TORQUE) {
      fputs("\"joint_torque\", \"joint\": ", f);
      put_string(f, s->joints[fo->joint].name);
      fprintf(f, ", \"value\": %.17g}", fo->value);
      continue;
    }
    fputs("\"spring\", \"body1\": ", f);
    put_body_ref(f, s, fo->body1);
    put_field(f, "point1", fo->point1, 3);
    fputs(", \"body2\": ", f);
    put_body_ref(f, s, fo->body2);
    put_field(f, "point2", fo->point2, 3);
    fprintf(f, ", \"stiffness\": %.17g, \"damping\": %.17g", fo->stiffness, fo->damping);
    if (fo->has_rest_length) fprintf(f, ", \"rest_length\": %.17g", fo->rest_length);
    fputc('}', f);
  }
  fputs("\n  ]", f);
  if (s->has_t_end || s->has_dt_out) {
    fputs(",\n  \"simulation\": {", f);
    if (s->has_t_end) fprintf(f, "\"t_end\": %.17g", s->t_end);
    if (s->has_dt_out) fprintf(f, "%s\"dt_out\": %.17g", s->has_t_end ? ", " : "", s->dt_out);
    fputc('}', f);
  }
  fputs("\n}\n", f);
  if (fflush(f) != 0 || ferror(f)) return KS_ERR_IO;
  return KS_OK;
}
