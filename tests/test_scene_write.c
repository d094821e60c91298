/* ks_scene_write_json (lib/src/scene/scene_write.c): loading the written text
 * gives the same scene, field for field and bit for bit, for every scene and
 * model given on the command line (the app scenes, the URDF / MJCF test models),
 * and writing that again gives the same text.
 *   test_scene_write FILE...  */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

/* 1 when n doubles are bitwise equal. */
static int same(const double *a, const double *b, int n) { return !memcmp(a, b, (size_t)n * sizeof *a); }

/* Compare two scenes field by field; a failure names the file and the field. */
static void compare(const char *file, const ks_scene *a, const ks_scene *b) {
  CHECK(!strcmp(a->name, b->name), "%s: name", file);
  CHECK(same(a->gravity, b->gravity, 3), "%s: gravity", file);
  CHECK(a->nbody == b->nbody && a->njoint == b->njoint && a->nforce == b->nforce, "%s: counts", file);
  CHECK(a->has_t_end == b->has_t_end && a->t_end == b->t_end, "%s: t_end", file);
  CHECK(a->has_dt_out == b->has_dt_out && a->dt_out == b->dt_out, "%s: dt_out", file);
  if (a->nbody != b->nbody || a->njoint != b->njoint || a->nforce != b->nforce) return;
  for (int i = 0; i < a->nbody; i++) {
    const ks_scene_body *x = &a->bodies[i], *y = &b->bodies[i];
    CHECK(!strcmp(x->name, y->name), "%s: bodies[%d].name", file, i);
    CHECK(x->mass == y->mass && same(x->inertia, y->inertia, 6) && x->is_particle == y->is_particle,
          "%s: bodies[%d] mass or inertia", file, i);
    CHECK(same(x->position, y->position, 3) && x->has_position == y->has_position, "%s: bodies[%d].position", file, i);
    CHECK(same(x->rotation, y->rotation, 4) && x->has_rotation == y->has_rotation,
          "%s: bodies[%d].rotation %.17g %.17g %.17g %.17g / %.17g %.17g %.17g %.17g", file, i, x->rotation[0],
          x->rotation[1], x->rotation[2], x->rotation[3], y->rotation[0], y->rotation[1], y->rotation[2], y->rotation[3]);
    CHECK(same(x->velocity, y->velocity, 3) && x->has_velocity == y->has_velocity, "%s: bodies[%d].velocity", file, i);
    CHECK(same(x->angular_velocity, y->angular_velocity, 3) && x->has_angular_velocity == y->has_angular_velocity,
          "%s: bodies[%d].angular_velocity", file, i);
  }
  for (int i = 0; i < a->njoint; i++) {
    const ks_scene_joint *x = &a->joints[i], *y = &b->joints[i];
    CHECK(!strcmp(x->name, y->name) && x->type == y->type, "%s: joints[%d] name or type", file, i);
    CHECK(x->parent == y->parent && x->child == y->child, "%s: joints[%d] parent or child", file, i);
    CHECK(same(x->parent_pos, y->parent_pos, 3) && same(x->parent_rot, y->parent_rot, 4), "%s: joints[%d].parent_frame",
          file, i);
    CHECK(same(x->child_pos, y->child_pos, 3) && same(x->child_rot, y->child_rot, 4), "%s: joints[%d].child_frame", file, i);
    CHECK(x->nq == y->nq && x->nu == y->nu && same(x->q0, y->q0, 7) && same(x->u0, y->u0, 6), "%s: joints[%d] q0 or u0",
          file, i);
    CHECK(x->has_q0 == y->has_q0 && x->has_u0 == y->has_u0, "%s: joints[%d] has_q0 or has_u0", file, i);
    CHECK(x->has_length == y->has_length && x->length == y->length, "%s: joints[%d].length", file, i);
    CHECK(x->hold == y->hold, "%s: joints[%d].hold", file, i);
  }
  for (int i = 0; i < a->nforce; i++) {
    const ks_scene_force *x = &a->forces[i], *y = &b->forces[i];
    CHECK(x->type == y->type && x->joint == y->joint && x->value == y->value, "%s: forces[%d] torque", file, i);
    CHECK(x->body1 == y->body1 && x->body2 == y->body2 && same(x->point1, y->point1, 3) && same(x->point2, y->point2, 3),
          "%s: forces[%d] ends", file, i);
    CHECK(x->stiffness == y->stiffness && x->damping == y->damping && x->rest_length == y->rest_length &&
              x->has_rest_length == y->has_rest_length,
          "%s: forces[%d] spring", file, i);
  }
}

/* The scene as JSON text (malloc'ed), or NULL. */
static char *written(const ks_scene *s) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return NULL;
  int rc = ks_scene_write_json(f, s);
  fclose(f);
  if (rc) {
    free(text);
    return NULL;
  }
  return text;
}

int main(int argc, char **argv) {
  for (int k = 1; k < argc; k++) {
    ks_scene *a = NULL, *b = NULL;
    ks_error err = {0};
    if (ks_scene_load_file(argv[k], &a, &err)) {
      CHECK(0, "%s: %s", argv[k], err.text);
      continue;
    }
    char *text = written(a);
    CHECK(text != NULL, "%s: write failed", argv[k]);
    if (!text) continue;
    if (ks_scene_load_string(text, argv[k], &b, &err)) {
      CHECK(0, "%s: the written text does not load: %s", argv[k], err.text);
    } else {
      compare(argv[k], a, b);
      CHECK(b->nwarning == 0, "%s: the written text warns: %s", argv[k], b->nwarning ? b->warnings[0] : "");
      char *again = written(b);
      CHECK(again && !strcmp(text, again), "%s: writing the loaded text again gives other text", argv[k]);
      /* the scene compiles the same: same sizes */
      ks_model *ma = NULL, *mb = NULL;
      if (!ks_model_compile(a, &ma, &err) && !ks_model_compile(b, &mb, &err))
        CHECK(ma->nv == mb->nv && ma->nrow == mb->nrow && ma->ndof == mb->ndof, "%s: the models differ", argv[k]);
      ks_model_free(&ma);
      ks_model_free(&mb);
      free(again);
      printf("%s: %d bodies, %d joints, %d forces: written and loaded back the same\n", argv[k], a->nbody, a->njoint,
             a->nforce);
    }
    free(text);
    ks_scene_free(&a);
    ks_scene_free(&b);
  }
  if (tu_failures) fprintf(stderr, "%d failure(s)\n", tu_failures);
  return tu_failures ? 1 : 0;
}
