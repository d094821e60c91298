/* Scene generators: the contract's chain of N rods, streamed as JSON. */
#include "kanesim/scene.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Largest chain ks_gen_chain_write accepts. */
#define KS_GEN_CHAIN_MAX 1000000L

/* The chain's constants, shared by the writer and the builder. */
#define CHAIN_MASS 1.0
#define CHAIN_LENGTH 1.0
#define CHAIN_GRAVITY 9.81
#define CHAIN_T_END 1.0
#define CHAIN_DT_OUT 0.01

/* A new copy of text, or NULL when out of memory. */
static char *copy_text(const char *text) {
  size_t n = strlen(text) + 1;
  char *s = malloc(n);
  if (s) memcpy(s, text, n);
  return s;
}

/* A new string "PREFIXk", or NULL when out of memory. */
static char *indexed_name(const char *prefix, long k) {
  char buf[32];
  int n = snprintf(buf, sizeof buf, "%s%ld", prefix, k);
  return n > 0 ? copy_text(buf) : NULL;
}

/* Write the contract's chain scene for n rods (1 <= n <= 10^6) as JSON text
 * to f, one body or joint a line, numbers as %.17g. Rod k (1 kg, 1 m, along
 * its body x) lies on [k-1, k] of the world x axis; pin k joins rod k-1 (the
 * ground for k = 1) to rod k about z. Returns 0, KS_ERR_ARGUMENT for n out of
 * range, KS_ERR_IO on a write error. */
int ks_gen_chain_write(FILE *f, long n) {
  if (!f || n < 1 || n > KS_GEN_CHAIN_MAX) return KS_ERR_ARGUMENT;
  const double mass = CHAIN_MASS, len = CHAIN_LENGTH;
  const double i_axial = 1e-4 * mass * len * len, i_trans = mass * len * len / 12.0;
  const double half = 0.5 * len, g = CHAIN_GRAVITY;
  /* the constant parts, formatted once */
  char body_tail[160], joint_tail[200];
  snprintf(body_tail, sizeof body_tail, "\"mass\": %.17g, \"inertia\": [%.17g, %.17g, %.17g]", mass,
           i_axial, i_trans, i_trans);
  snprintf(joint_tail, sizeof joint_tail,
           "\"parent_frame\": {\"position\": [%.17g, 0, 0]}, "
           "\"child_frame\": {\"position\": [%.17g, 0, 0]}, \"q0\": 0, \"u0\": 0}",
           half, -half);

  fprintf(f, "{\n  \"name\": \"chain of %ld rods\",\n  \"gravity\": [0, %.17g, 0],\n  \"bodies\": [\n",
          n, -g);
  for (long k = 1; k <= n; k++)
    fprintf(f, "    {\"name\": \"rod%ld\", %s, \"position\": [%.17g, 0, 0]}%s\n", k, body_tail,
            ((double)k - 0.5) * len, k < n ? "," : "");
  fputs("  ],\n  \"joints\": [\n", f);
  fprintf(f,
          "    {\"name\": \"pin1\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod1\", "
          "\"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [%.17g, 0, 0]}, "
          "\"q0\": 0, \"u0\": 0}%s\n",
          -half, n > 1 ? "," : "");
  for (long k = 2; k <= n; k++)
    fprintf(f,
            "    {\"name\": \"pin%ld\", \"type\": \"revolute\", \"parent\": \"rod%ld\", \"child\": "
            "\"rod%ld\", %s%s\n",
            k, k - 1, k, joint_tail, k < n ? "," : "");
  fprintf(f, "  ],\n  \"forces\": [],\n  \"simulation\": {\"t_end\": %.17g, \"dt_out\": %.17g}\n}\n",
          CHAIN_T_END, CHAIN_DT_OUT);
  if (fflush(f) != 0 || ferror(f)) return KS_ERR_IO;
  return KS_OK;
}

/* The same chain built directly as a scene, without the JSON round trip. */
int ks_gen_chain_scene(long n, ks_scene **out, ks_error *err) {
  *out = NULL;
  if (n < 1 || n > KS_GEN_CHAIN_MAX)
    return ks_error_set(err, KS_ERR_ARGUMENT, "gen chain: n must be from 1 to %ld, got %ld", KS_GEN_CHAIN_MAX, n);
  const double mass = CHAIN_MASS, len = CHAIN_LENGTH;
  char title[64];
  snprintf(title, sizeof title, "chain of %ld rods", n);
  ks_scene *s = calloc(1, sizeof *s);
  if (!s) return ks_error_set(err, KS_ERR_MEMORY, "gen chain: out of memory");
  s->source = copy_text("<gen chain>");
  s->name = copy_text(title);
  s->bodies = calloc((size_t)n, sizeof *s->bodies);
  s->joints = calloc((size_t)n, sizeof *s->joints);
  int ok = s->source && s->name && s->bodies && s->joints;
  s->gravity[1] = -CHAIN_GRAVITY;
  s->t_end = CHAIN_T_END;
  s->dt_out = CHAIN_DT_OUT;
  s->has_t_end = s->has_dt_out = 1;
  for (long k = 1; ok && k <= n; k++) {
    ks_scene_body *b = &s->bodies[k - 1];
    ks_scene_joint *j = &s->joints[k - 1];
    s->nbody = s->njoint = (int)k;
    b->name = indexed_name("rod", k);
    j->name = indexed_name("pin", k);
    ok = b->name && j->name;
    b->mass = mass;
    b->inertia[0] = 1e-4 * mass * len * len;
    b->inertia[1] = b->inertia[2] = mass * len * len / 12.0;
    b->position[0] = ((double)k - 0.5) * len;
    b->rotation[0] = 1;
    b->has_position = 1;
    j->type = KS_JOINT_REVOLUTE;
    j->parent = (int)k - 2; /* -1: ground */
    j->child = (int)k - 1;
    j->parent_pos[0] = k == 1 ? 0 : 0.5 * len;
    j->child_pos[0] = -0.5 * len;
    j->parent_rot[0] = j->child_rot[0] = 1;
    j->nq = ks_joint_type_nq(j->type);
    j->nu = ks_joint_type_nu(j->type);
    j->has_q0 = j->has_u0 = 1;
  }
  int rc = ok ? ks_scene_index_names(s, err) : ks_error_set(err, KS_ERR_MEMORY, "gen chain: out of memory");
  if (rc) {
    ks_scene_free(&s);
    return rc;
  }
  *out = s;
  return KS_OK;
}
