/* "hold": true on a joint (model/assembly.c, model/projection.c) and
 * KS_SCENE_STRICT (scene/scene_json.c), from the library. Checked:
 *   hold: four_bar.json with its crank at q0 = 0.3, u0 = 0.5 (far from the
 *     scene's consistent 60 degrees) and "hold": true assembles with the
 *     crank's q and u read back (ks_joint_state) within 1e-14 of 0.3 and 0.5
 *     while every row closes to 1e-10 (ks_maximal_violation); the same scene
 *     without hold moves the crank by more than 0.1 rad; "hold": false gives
 *     q0 and v0 bitwise equal to the scene without the key;
 *   impossible: crank and rocker both held at values the loop cannot join is
 *     refused with KS_ERR_ASSEMBLY and the one line names joints[2].hold
 *     (rocker_pin); a non-boolean hold is a scene error at its path;
 *   strict: a misspelt key is a warning without the flag (scene loads) and the
 *     error "<t>:11:134: joints[0].hold_: unknown key (did you mean 'hold'?)" with it.
 *
 *   test_hold hold|impossible|strict SCENE_DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/kinematics.h"
#include "model/maximal.h"
#include "testutil.h"

/* four_bar.json with the crank's "q0": 1.047.., "u0": 0} replaced by crank, the rocker's by rocker (NULL: as is). */
static char *four_bar(const char *dir, const char *crank, const char *rocker) {
  char *path = tu_strf("%s/four_bar.json", dir), *text = tu_slurp(path);
  free(path);
  CHECK(text != NULL, "cannot read four_bar.json");
  if (!text) return NULL;
  const char *from[2] = {"\"q0\": 1.0471975511965976, \"u0\": 0}", "\"q0\": 1.4530116432395255, \"u0\": 0}"};
  const char *to[2] = {crank, rocker};
  for (int k = 0; k < 2; k++) {
    if (!to[k]) continue;
    char *at = strstr(text, from[k]);
    CHECK(at != NULL, "four_bar.json: %s not found", from[k]);
    if (!at) continue;
    char *t = tu_strf("%.*s%s%s", (int)(at - text), text, to[k], at + strlen(from[k]));
    free(text);
    text = t;
  }
  return text;
}

/* Load and compile text; 0 or the error (its line in err). */
static int open_text(const char *text, ks_scene **sc, ks_model **m, ks_error *err) {
  *m = NULL;
  int rc = ks_scene_load_string(text, "<t>", sc, err);
  if (rc) return rc;
  rc = ks_model_compile(*sc, m, err);
  if (rc) ks_scene_free(sc);
  return rc;
}

/* The crank held at 0.3 keeps q and u; unheld it moves; hold false changes nothing. */
static void test_hold(const char *dir) {
  char *held = four_bar(dir, "\"q0\": 0.3, \"u0\": 0.5, \"hold\": true}", NULL);
  char *free_ = four_bar(dir, "\"q0\": 0.3, \"u0\": 0.5}", NULL);
  char *off = four_bar(dir, "\"q0\": 0.3, \"u0\": 0.5, \"hold\": false}", NULL);
  if (!held || !free_ || !off) return;
  ks_scene *sc[3];
  ks_model *m[3];
  ks_error err = {0};
  const char *text[3] = {held, free_, off};
  for (int k = 0; k < 3; k++) {
    int rc = open_text(text[k], &sc[k], &m[k], &err);
    CHECK(rc == 0, "case %d: %s", k, err.text);
    if (rc) return;
  }
  double qj[7], uj[6], pos, vel;
  for (int k = 0; k < 2; k++) {
    ks_joint_state(m[k], 0, m[k]->q0, m[k]->v0, sc[k]->joints[0].q0, qj, uj);
    ks_maximal e;
    ks_maximal_init(&e, m[k]);
    ks_maximal_violation(&e, m[k]->q0, m[k]->v0, &pos, &vel);
    ks_maximal_free(&e);
    printf("%s: crank q %.17g (Δ %.2e), u %.17g (Δ %.2e), |φ| %.2e, |φ'| %.2e\n", k ? "not held" : "held", qj[0],
           qj[0] - 0.3, uj[0], uj[0] - 0.5, pos, vel);
    CHECK(pos <= 1e-10 && vel <= 1e-10, "%s: the loop is not closed (%.3g, %.3g)", k ? "not held" : "held", pos, vel);
    if (k == 0) {
      CHECK(fabs(qj[0] - 0.3) <= 1e-14, "held crank: q %.17g, not 0.3", qj[0]);
      CHECK(fabs(uj[0] - 0.5) <= 1e-14, "held crank: u %.17g, not 0.5", uj[0]);
      CHECK(m[k]->adjust_joint != 0, "held crank reported as the adjusted joint");
    } else {
      CHECK(fabs(qj[0] - 0.3) > 0.1, "unheld crank: q %.17g, expected the assembly to move it", qj[0]);
    }
  }
  CHECK(!memcmp(m[1]->q0, m[2]->q0, sizeof(double) * (size_t)m[1]->nq) &&
            !memcmp(m[1]->v0, m[2]->v0, sizeof(double) * (size_t)m[1]->nv),
        "\"hold\": false changed the assembled state");
  for (int k = 0; k < 3; k++) {
    ks_model_free(&m[k]);
    ks_scene_free(&sc[k]);
  }
  free(held);
  free(free_);
  free(off);
}

/* Holds the loop cannot honour, and a hold that is not a boolean. */
static void test_impossible(const char *dir) {
  char *both = four_bar(dir, "\"q0\": 0.3, \"u0\": 0, \"hold\": true}", "\"q0\": 1.4530116432395255, \"u0\": 0, \"hold\": true}");
  char *num = four_bar(dir, "\"q0\": 0.3, \"u0\": 0, \"hold\": 1}", NULL);
  if (!both || !num) return;
  ks_scene *sc = NULL;
  ks_model *m = NULL;
  ks_error err = {0};
  int rc = open_text(both, &sc, &m, &err);
  printf("both held: rc %d, %s\n", rc, err.text);
  CHECK(rc == KS_ERR_ASSEMBLY, "both held: rc %d, expected KS_ERR_ASSEMBLY", rc);
  CHECK(strstr(err.text, "<t>: joints[2].hold (rocker_pin): cannot assemble with this joint held") != NULL,
        "both held: message '%s'", err.text);
  CHECK(!strchr(err.text, '\n'), "both held: more than one line");
  ks_model_free(&m);
  ks_scene_free(&sc);
  rc = open_text(num, &sc, &m, &err);
  printf("hold 1: rc %d, %s\n", rc, err.text);
  CHECK(rc == KS_ERR_SCENE && !strcmp(err.text, "<t>:11:118: joints[0].hold: expected true or false, got a number"),
        "hold 1: rc %d, '%s'", rc, err.text);
  ks_model_free(&m);
  ks_scene_free(&sc);
  free(both);
  free(num);
}

/* A misspelt key: warning without KS_SCENE_STRICT, error with it. */
static void test_strict(const char *dir) {
  char *typo = four_bar(dir, "\"q0\": 1.0471975511965976, \"u0\": 0, \"hold_\": true}", NULL);
  if (!typo) return;
  ks_scene *sc = NULL;
  ks_error err = {0};
  int rc = ks_scene_load_string(typo, "<t>", &sc, &err);
  CHECK(rc == 0 && sc && sc->nwarning == 1, "not strict: rc %d, %d warnings", rc, sc ? sc->nwarning : -1);
  if (sc && sc->nwarning == 1) {
    printf("not strict: warning %s\n", sc->warnings[0]);
    CHECK(!strcmp(sc->warnings[0], "<t>: joints[0].hold_: unknown key, ignored (did you mean 'hold'?)"),
          "not strict: warning '%s'", sc->warnings[0]);
  }
  ks_scene_free(&sc);
  rc = ks_scene_load_string_flags(typo, "<t>", 0, &sc, &err);
  CHECK(rc == 0 && sc && sc->nwarning == 1, "flags 0: rc %d", rc);
  ks_scene_free(&sc);
  rc = ks_scene_load_string_flags(typo, "<t>", KS_SCENE_STRICT, &sc, &err);
  printf("strict: rc %d, %s\n", rc, err.text);
  CHECK(rc == KS_ERR_SCENE && sc == NULL, "strict: rc %d", rc);
  CHECK(!strcmp(err.text, "<t>:11:134: joints[0].hold_: unknown key (did you mean 'hold'?)"), "strict: '%s'", err.text);
  char *path = tu_strf("%s/four_bar.json", dir);
  rc = ks_scene_load_file_flags(path, KS_SCENE_STRICT, &sc, &err);
  CHECK(rc == 0 && sc && sc->nwarning == 0, "strict four_bar.json: rc %d (%s)", rc, rc ? err.text : "");
  ks_scene_free(&sc);
  free(path);
  free(typo);
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_hold hold|impossible|strict SCENE_DIR\n");
    return 2;
  }
  if (!strcmp(argv[1], "hold")) test_hold(argv[2]);
  else if (!strcmp(argv[1], "impossible")) test_impossible(argv[2]);
  else if (!strcmp(argv[1], "strict")) test_strict(argv[2]);
  else {
    fprintf(stderr, "unknown case %s\n", argv[1]);
    return 2;
  }
  return tu_result("hold");
}
