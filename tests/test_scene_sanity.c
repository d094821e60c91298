/* Numeric sanity of scenes (scene_check.c) and the assembly report of
 * scenes without loop closures (assembly.c, issue 13).
 *
 *   test_scene_sanity loopless   a double pendulum started at q0 or u0 = 1e6
 *                                on a pin (legal values whose round trip
 *                                through maximal coordinates loses ~1e-10):
 *                                no adjustment reported (no loop closures);
 *                                a four-bar with an inconsistent q0 still is
 *   test_scene_sanity bad        values the equations cannot carry (1e308
 *                                mass, gravity, torque, stiffness; q0, u0 =
 *                                1e300; 1e999; products beyond 1e150) are
 *                                rejected by the loader with the exact line
 *                                "FILE: JSON.PATH: OBJECT: what is wrong"
 *   test_scene_sanity warnings   legal but suspicious values load with one
 *                                exact warning each
 *   test_scene_sanity compiled   scenes built in memory (ks_gen_chain_scene)
 *                                are checked by ks_model_compile; the chain
 *                                of 10^6 rods passes without a warning */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "scene/scene_check.h"
#include "testutil.h"

/* apps/scenes/double_pendulum.json as of issue 13, kept here so that the
 * expected messages (JSON line and column included) do not follow edits of
 * the shipped scene. */
static const char *const g_pendulum =
    "{\n"
    "  \"name\": \"double pendulum\",\n"
    "  \"gravity\": [0, -9.81, 0],\n"
    "  \"bodies\": [\n"
    "    {\"name\": \"rod1\", \"mass\": 1.0, \"inertia\": [0.0001, 0.08333333333333333, 0.08333333333333333]},\n"
    "    {\"name\": \"rod2\", \"mass\": 1.0, \"inertia\": [0.0001, 0.08333333333333333, 0.08333333333333333]}\n"
    "  ],\n"
    "  \"joints\": [\n"
    "    {\"name\": \"pin1\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod1\",\n"
    "     \"parent_frame\": {\"position\": [0, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"q0\": 1.0, \"u0\": 0},\n"
    "    {\"name\": \"pin2\", \"type\": \"revolute\", \"parent\": \"rod1\", \"child\": \"rod2\",\n"
    "     \"parent_frame\": {\"position\": [0.5, 0, 0]}, \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"q0\": 0.5, \"u0\": 0}\n"
    "  ],\n"
    "  \"forces\": [],\n"
    "  \"simulation\": {\"t_end\": 1.0, \"dt_out\": 0.01}\n"
    "}\n";

/* text with the first occurrence of from replaced by to (caller frees); NULL if from is absent. */
static char *replace(const char *text, const char *from, const char *to) {
  const char *at = strstr(text, from);
  if (!at) return NULL;
  size_t n = strlen(text) - strlen(from) + strlen(to) + 1;
  char *out = malloc(n);
  if (!out) return NULL;
  snprintf(out, n, "%.*s%s%s", (int)(at - text), text, to, at + strlen(from));
  return out;
}

/* The pendulum with one or two substitutions (from2 NULL: one), loaded as
 * "dp.json": the code, the error text (err) and the scene (NULL on failure). */
static int load_variant2(const char *from, const char *to, const char *from2, const char *to2, ks_scene **s,
                         ks_error *err) {
  *s = NULL;
  char *text = replace(g_pendulum, from, to), *text2 = text && from2 ? replace(text, from2, to2) : NULL;
  if (!text || (from2 && !text2)) {
    CHECK(0, "'%s' or '%s' is not in the pendulum text", from, from2 ? from2 : "");
    free(text);
    return -100;
  }
  int rc = ks_scene_load_string(text2 ? text2 : text, "dp.json", s, err);
  free(text);
  free(text2);
  return rc;
}

/* load_variant2 with one substitution. */
static int load_variant(const char *from, const char *to, ks_scene **s, ks_error *err) {
  return load_variant2(from, to, NULL, NULL, s, err);
}

/* ---- loopless: no loop closures, no adjustment ---------------------------- */

/* The pendulum variant compiles and reports no adjustment; returns the model's report. */
static void check_no_adjustment(const char *label, const char *from, const char *to) {
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0, ""};
  int rc = load_variant(from, to, &s, &err);
  CHECK(rc == KS_OK, "%s: does not load: %s", label, err.text);
  if (rc) return;
  CHECK(s->nwarning == 0, "%s: %d warnings, first '%s'", label, s->nwarning, s->nwarning ? s->warnings[0] : "");
  rc = ks_model_compile(s, &m, &err);
  CHECK(rc == KS_OK, "%s: does not compile: %s", label, err.text);
  if (!rc) {
    printf("%s: adjust_joint %d, max_adjustment %.3g\n", label, m->adjust_joint, m->max_adjustment);
    CHECK(m->adjust_joint < 0 && m->max_adjustment == 0,
          "%s: a scene without loop closures reports an adjustment %.3g at joint %d", label, m->max_adjustment,
          m->adjust_joint);
  }
  ks_model_free(&m);
  ks_scene_free(&s);
}

/* Scenes without loop closures get no adjustment report; one with loops still does. */
static void test_loopless(const char *scene_dir) {
  /* before the fix: 1.16e-10 at pin2 for both (above the CLI's 1e-10), 1.86e-09 at 1e7 */
  check_no_adjustment("pin2 u0 = 1e6", "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 0.5, \"u0\": 1e6}");
  check_no_adjustment("pin2 q0 = 1e6", "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 1e6, \"u0\": 0}");
  check_no_adjustment("pin1 u0 = -3e7", "\"q0\": 1.0, \"u0\": 0}", "\"q0\": 1.0, \"u0\": -3e7}");
  /* the four-bar with its crank 0.01 rad off the closed loop: still assembled and reported */
  char path[1024];
  snprintf(path, sizeof path, "%s/four_bar.json", scene_dir);
  FILE *f = fopen(path, "rb");
  CHECK(f != NULL, "cannot open %s", path);
  if (!f) return;
  char text[16384];
  size_t n = fread(text, 1, sizeof text - 1, f);
  text[n] = 0;
  fclose(f);
  char *off = replace(text, "\"q0\": 1.0471975511965976", "\"q0\": 1.0571975511965976");
  CHECK(off != NULL, "four_bar.json: crank q0 1.0471975511965976 not found");
  if (!off) return;
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0, ""};
  int rc = ks_scene_load_string(off, "four_bar_off.json", &s, &err);
  free(off);
  if (!rc) rc = ks_model_compile(s, &m, &err);
  CHECK(rc == KS_OK, "four-bar off the loop: %s", err.text);
  if (!rc) {
    printf("four-bar 0.01 rad off the loop: adjustment %.3g at joint %d\n", m->max_adjustment, m->adjust_joint);
    CHECK(m->adjust_joint >= 0 && m->max_adjustment > 1e-3, "four-bar: adjustment %.3g at %d not reported",
          m->max_adjustment, m->adjust_joint);
  }
  ks_model_free(&m);
  ks_scene_free(&s);
}

/* ---- bad: rejected with the exact message -------------------------------- */

/* A substitution into the pendulum, and the exact error text (from2, to2: a second one, or NULL). */
typedef struct {
  const char *label, *from, *to, *expect;
  int code;
  const char *from2, *to2;
} bad_value;

static const bad_value g_bad[] = {
    {"mass 1e308", "\"mass\": 1.0", "\"mass\": 1e308",
     "dp.json:5:30: bodies[0].mass: body 'rod1': mass 1e+308 exceeds 1e+150, the largest magnitude a scene may hold "
     "(the integrator's norms square it)",
     KS_ERR_SCENE, NULL, NULL},
    {"gravity 1e308", "[0, -9.81, 0]", "[0, -1e308, 0]",
     "dp.json:3:18: gravity[1]: gravity: component -1e+308 exceeds 1e+150, the largest magnitude a scene may hold "
     "(the integrator's norms square it)",
     KS_ERR_SCENE, NULL, NULL},
    {"torque 1e308", "\"forces\": []", "\"forces\": [{\"type\": \"joint_torque\", \"joint\": \"pin1\", \"value\": 1e308}]",
     "dp.json:14:65: forces[0].value: joint_torque on joint 'pin1': value 1e+308 exceeds 1e+150, the largest magnitude a "
     "scene may hold (the integrator's norms square it)",
     KS_ERR_SCENE, NULL, NULL},
    {"stiffness 1e308", "\"forces\": []",
     "\"forces\": [{\"type\": \"spring\", \"body1\": \"ground\", \"body2\": \"rod2\", \"stiffness\": 1e308}]",
     "dp.json:14:82: forces[0].stiffness: spring between the ground and body 'rod2': stiffness 1e+308 exceeds 1e+150, the "
     "largest magnitude a scene may hold (the integrator's norms square it)",
     KS_ERR_SCENE, NULL, NULL},
    {"q0 1e300", "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 1e300, \"u0\": 0}",
     "dp.json:12:98: joints[1].q0: joint 'pin2' (revolute): angle 1e+300 rad is meaningless: beyond 1e+12 rad an angle's "
     "round-off (here 2.2e+284 rad) exceeds 0.00022 rad",
     KS_ERR_SCENE, NULL, NULL},
    {"u0 1e300", "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 0.5, \"u0\": 1e300}",
     "dp.json:12:109: joints[1].u0: joint 'pin2' (revolute): rate 1e+300 rad/s carries the angle 1e+300 rad within the "
     "scene's t_end 1 s, beyond 1e+12 rad, where it is meaningless (round-off above 0.00022 rad)",
     KS_ERR_SCENE, NULL, NULL},
    /* jansson does not parse a number beyond the double range (it would be inf) */
    {"u0 1e999", "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 0.5, \"u0\": 1e999}",
     "dp.json:12:113: malformed JSON: real number overflow near '1e999'", KS_ERR_JSON, NULL, NULL},
    {"mass -1e999", "\"mass\": 1.0", "\"mass\": -1e999",
     "dp.json:5:35: malformed JSON: real number overflow near '-1e999'", KS_ERR_JSON, NULL, NULL},
    /* legal numbers whose products leave the range */
    {"weight", "\"mass\": 1.0", "\"mass\": 5e149",
     "dp.json:5:30: bodies[0].mass: body 'rod1': its weight m |g| (5e+149 kg x 9.81 m/s^2) is 4.91e+150 N, beyond 1e+150 "
     "(the integrator's norms square forces, moments / L and accelerations)",
     KS_ERR_SCENE, NULL, NULL},
    {"spring force", "\"forces\": []",
     "\"forces\": [{\"type\": \"spring\", \"body1\": \"ground\", \"body2\": \"rod2\", \"stiffness\": 1e150, "
     "\"rest_length\": 10}]",
     "dp.json:14:82: forces[0].stiffness: spring between the ground and body 'rod2': its force k l (stiffness 1e+150 N/m x "
     "l = 10 m, the larger of rest_length and L) is 1e+151 N, beyond 1e+150 (the integrator's norms square forces, "
     "moments / L and accelerations)",
     KS_ERR_SCENE, NULL, NULL},
    {"torque acceleration", "\"forces\": []",
     "\"forces\": [{\"type\": \"joint_torque\", \"joint\": \"pin2\", \"value\": 1e140}]",
     "dp.json:14:65: forces[0].value: joint_torque on joint 'pin2': the acceleration T / (m L) of its torque 1e+140 N m "
     "(m = 1e-20 kg, L = 0.5 m) is 2e+160 m/s^2, beyond 1e+150 (the integrator's norms square forces, moments / L "
     "and accelerations)",
     KS_ERR_SCENE, "\"name\": \"rod2\", \"mass\": 1.0", "\"name\": \"rod2\", \"mass\": 1e-20"},
    {"spherical rate", "\"type\": \"revolute\", \"parent\": \"rod1\"", "\"type\": \"spherical\", \"parent\": \"rod1\"",
     "dp.json:12:105: joints[1].u0[2]: joint 'pin2' (spherical): the centripetal acceleration u^2 L of its rate 1e+100 "
     "rad/s is 5e+199 m/s^2, beyond 1e+150 (the integrator's norms square forces, moments / L and accelerations)",
     KS_ERR_SCENE, "\"q0\": 0.5, \"u0\": 0}", "\"u0\": [0, 0, 1e100]}"},
    {"inertia 1e308", "[0.0001, 0.08333333333333333, 0.08333333333333333]", "[1e308, 1e308, 1e308]",
     "dp.json:5:47: bodies[0].inertia[0]: body 'rod1': inertia 1e+308 exceeds 1e+150, the largest magnitude a scene may "
     "hold (the integrator's norms square it)",
     KS_ERR_SCENE, NULL, NULL},
    {"prismatic q0 1e20", "\"type\": \"revolute\", \"parent\": \"rod1\"", "\"type\": \"prismatic\", \"parent\": \"rod1\"",
     "dp.json:12:98: joints[1].q0: joint 'pin2' (prismatic): translation 1e+20 m is meaningless at the mechanism's length "
     "scale L = 0.5 m: beyond 1e+12 L = 5e+11 m its round-off (here 2.2e+04 m) exceeds 0.00022 L",
     KS_ERR_SCENE, "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 1e20, \"u0\": 0}"},
    {"mass 1e-200", "\"mass\": 1.0", "\"mass\": 1e-200",
     "dp.json:5:30: bodies[0].mass: body 'rod1': mass 1e-200 is below 1e-150: its inverse, which the equations form, "
     "would exceed 1e+150",
     KS_ERR_SCENE, NULL, NULL},
    {"body velocity 1e300", "\"mass\": 1.0,", "\"mass\": 1.0, \"velocity\": [0, 1e300, 0],",
     "dp.json:5:51: bodies[0].velocity[1]: body 'rod1': rate 1e+300 m/s carries the position 1e+300 m within the scene's "
     "t_end 1 s, beyond 5e+11 m, where it is meaningless (round-off above 0.00011 m)",
     KS_ERR_SCENE, NULL, NULL},
};
#define NBAD (sizeof g_bad / sizeof g_bad[0])

/* Each bad value is rejected with its code and exact message. */
static void test_bad(void) {
  for (size_t i = 0; i < NBAD; i++) {
    const bad_value *b = &g_bad[i];
    ks_scene *s = (ks_scene *)1;
    ks_error err = {0, ""};
    int rc = load_variant2(b->from, b->to, b->from2, b->to2, &s, &err);
    printf("%s: %s\n", b->label, rc ? err.text : "(loads)");
    CHECK(rc == b->code, "%s: code %d, expected %d", b->label, rc, b->code);
    CHECK(!strcmp(err.text, b->expect), "%s: message\n  '%s', expected\n  '%s'", b->label, err.text, b->expect);
    CHECK(s == NULL, "%s: a scene on failure", b->label);
    ks_scene_free(&s);
  }
}

/* ---- warnings: legal, suspicious ------------------------------------------ */

/* A substitution into the pendulum and its one exact warning. */
typedef struct {
  const char *label, *from, *to, *expect;
} warn_value;

static const warn_value g_warn[] = {
    {"q0 1e9", "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 1e9, \"u0\": 0}",
     "dp.json: joints[1].q0: joint 'pin2' (revolute): angle 1e+09 rad: its round-off, 2.2e-07 rad, exceeds the "
     "default atol 1e-08"},
    {"u0 1e9", "\"q0\": 0.5, \"u0\": 0}", "\"q0\": 0.5, \"u0\": 1e9}",
     "dp.json: joints[1].u0: joint 'pin2' (revolute): rate 1e+09 rad/s carries the angle to 1e+09 rad within the "
     "scene's t_end 1 s, where its round-off exceeds the default atol 1e-08"},
};
#define NWARN (sizeof g_warn / sizeof g_warn[0])

/* Each suspicious value loads with exactly its warning. */
static void test_warnings(void) {
  for (size_t i = 0; i < NWARN; i++) {
    const warn_value *w = &g_warn[i];
    ks_scene *s = NULL;
    ks_error err = {0, ""};
    int rc = load_variant(w->from, w->to, &s, &err);
    CHECK(rc == KS_OK, "%s: does not load: %s", w->label, err.text);
    if (rc) continue;
    printf("%s: %d warning(s): %s\n", w->label, s->nwarning, s->nwarning ? s->warnings[0] : "");
    CHECK(s->nwarning == 1 && !strcmp(s->warnings[0], w->expect), "%s: %d warnings, first\n  '%s', expected\n  '%s'",
          w->label, s->nwarning, s->nwarning ? s->warnings[0] : "", w->expect);
    ks_scene_free(&s);
  }
}

/* ---- compiled: scenes built in memory ------------------------------------- */

/* Counts warnings (ks_scene_warn_fn). */
static int count_warning(void *ctx, const char *path, const char *text) {
  if (*(int *)ctx == 0) fprintf(stderr, "unexpected warning: %s: %s\n", path, text);
  ++*(int *)ctx;
  return 0;
}

/* ks_model_compile rejects what the loader would; the largest generated chain passes. */
static void test_compiled(void) {
  ks_scene *s = NULL;
  ks_model *m = NULL;
  ks_error err = {0, ""};
  CHECK(ks_gen_chain_scene(3, &s, &err) == KS_OK, "%s", err.text);
  if (!s) return;
  s->bodies[1].mass = 1e308;
  CHECK(ks_model_compile(s, &m, &err) == KS_ERR_SCENE && !m, "mass 1e308 compiles");
  CHECK(!strcmp(err.text, "<gen chain>: bodies[1].mass: body 'rod2': mass 1e+308 exceeds 1e+150, the largest "
                          "magnitude a scene may hold (the integrator's norms square it)"),
        "'%s'", err.text);
  s->bodies[1].mass = 1;
  s->joints[2].u0[0] = NAN;
  CHECK(ks_model_compile(s, &m, &err) == KS_ERR_SCENE && !m, "u0 NaN compiles");
  CHECK(!strcmp(err.text, "<gen chain>: joints[2].u0: joint 'pin3' (revolute): u0 is not a finite number"), "'%s'",
        err.text);
  s->joints[2].u0[0] = 0;
  s->gravity[1] = INFINITY;
  CHECK(ks_model_compile(s, &m, &err) == KS_ERR_SCENE && !m, "gravity inf compiles");
  CHECK(!strcmp(err.text, "<gen chain>: gravity[1]: gravity: component is not a finite number"), "'%s'", err.text);
  s->gravity[1] = -9.81;
  CHECK(ks_model_compile(s, &m, &err) == KS_OK && m, "%s", err.text);
  ks_model_free(&m);
  ks_scene_free(&s);

  CHECK(ks_gen_chain_scene(KS_GEN_MAX, &s, &err) == KS_OK, "%s", err.text);
  if (!s) return;
  int nwarn = 0;
  CHECK(ks_scene_check_numbers(s, count_warning, &nwarn, &err) == KS_OK, "chain 10^6: %s", err.text);
  CHECK(nwarn == 0, "chain 10^6: %d warnings", nwarn);
  ks_scene_free(&s);
}

/* Run one case. */
int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s loopless SCENE_DIR | bad | warnings | compiled\n", argv[0]);
    return 2;
  }
  if (!strcmp(argv[1], "loopless") && argc == 3) test_loopless(argv[2]);
  else if (!strcmp(argv[1], "bad")) test_bad();
  else if (!strcmp(argv[1], "warnings")) test_warnings();
  else if (!strcmp(argv[1], "compiled")) test_compiled();
  else {
    fprintf(stderr, "unknown case '%s'\n", argv[1]);
    return 2;
  }
  if (tu_failures) {
    fprintf(stderr, "%d check(s) failed\n", tu_failures);
    return 1;
  }
  printf("%s passed\n", argv[1]);
  return 0;
}
