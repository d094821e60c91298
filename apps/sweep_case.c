/* Writing the cases of a sweep (sweep_case.h). */
#define _XOPEN_SOURCE 700 /* open_memstream, realpath */
#include "sweep_case.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "kanesim/scene.h"
#include "sweep_io.h"

/* Digits of the case names (sweep_case.h). */
int sw_case_width(long ncase) {
  int w = 1;
  for (long n = ncase - 1; n >= 10; n /= 10) w++;
  return w < 4 ? 4 : w;
}

/* A case's directory (sweep_case.h). */
int sw_case_dir(const sw_spec *sp, long k, char *buf, size_t bufsize) {
  return sw_path(buf, bufsize, "%s/cases/%0*ld", sp->dir, sw_case_width(sp->ncase), k);
}

/* The generator sizes of case k: the base's, then base.KEY values. */
static void case_gen(const sw_spec *sp, long k, long v[2]) {
  v[0] = sp->gen_val[0];
  v[1] = sp->gen_val[1];
  for (int j = 0; j < sp->nkey; j++) {
    if (sp->keys[j].kind != SW_KEY_BASE) continue;
    json_t *x = sw_case_value(sp, k, j);
    int i = strcmp(sp->keys[j].path + 5, sp->gen_key[0]) ? 1 : 0;
    v[i] = (long)json_number_value(x);
    json_decref(x);
  }
}

/* The generated scene's JSON for sizes v; NULL after an error line. */
static json_t *gen_json(const sw_spec *sp, const long v[2]) {
  char *text = NULL;
  size_t size = 0;
  FILE *f = open_memstream(&text, &size);
  if (!f) {
    ks_cli_error("sweep: out of memory");
    return NULL;
  }
  const char *g = sp->gen;
  int rc = !strcmp(g, "chain")      ? ks_gen_chain_write(f, v[0])
           : !strcmp(g, "tree")     ? ks_gen_tree_write(f, v[0], v[1])
           : !strcmp(g, "ladder")   ? ks_gen_ladder_write(f, v[0])
           : !strcmp(g, "fourbars") ? ks_gen_fourbars_write(f, v[0])
           : !strcmp(g, "rope")     ? ks_gen_rope_write(f, v[0])
                                    : ks_gen_ropeladder_write(f, v[0]);
  if (fclose(f) && !rc) rc = KS_ERR_MEMORY;
  json_t *j = NULL;
  if (!rc) {
    json_error_t jerr;
    j = json_loads(text, 0, &jerr);
  }
  free(text);
  if (!j) ks_cli_error("%s: base: gen %s %ld%s: %s", sp->file, g, v[0], sp->ngen_key > 1 ? " .." : "",
                       rc == KS_ERR_ARGUMENT ? "invalid size" : "out of memory");
  return j;
}

/* The base scene as JSON for case k (cached between cases of the same sizes). */
static json_t *base_json(const sw_spec *sp, long k, json_t **cache, long cached[2]) {
  long v[2] = {0, 0};
  if (sp->gen) case_gen(sp, k, v);
  if (*cache && (!sp->gen || (v[0] == cached[0] && v[1] == cached[1]))) return *cache;
  json_decref(*cache);
  *cache = NULL;
  if (sp->gen) {
    *cache = gen_json(sp, v);
  } else {
    json_error_t jerr;
    *cache = json_load_file(sp->base_file, 0, &jerr);
    if (!*cache)
      ks_cli_error("%s: base: %s:%d:%d: malformed JSON: %s", sp->file, sp->base_file, jerr.line, jerr.column,
                   jerr.text);
  }
  cached[0] = v[0];
  cached[1] = v[1];
  return *cache;
}

/* 1 if a varied key is a scene path (the cases then get their own scene.json). */
static int has_scene_keys(const sw_spec *sp) {
  for (int j = 0; j < sp->nkey; j++)
    if (sp->keys[j].kind == SW_KEY_SCENE) return 1;
  return 0;
}

/* Add the option words of key value v to args: --opt VALUE, --opt for true, nothing for false. */
static int add_option(json_t *args, const char *opt, const json_t *v) {
  if (json_is_false(v)) return 0;
  if (json_array_append_new(args, json_string(opt))) return -1;
  if (json_is_true(v)) return 0;
  char *t = sw_value_text(v);
  int rc = t ? json_array_append_new(args, json_string(t)) : -1;
  free(t);
  return rc;
}

/* Remove what an earlier run of case dir left (a fresh sweep). */
static int clear_results(const char *dir) {
  static const char *const files[] = {"result.json", "out.csv", "run.err", "check.txt", "check.err"};
  for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
    char p[PATH_MAX];
    if (sw_path(p, sizeof p, "%s/%s", dir, files[i])) return 1;
    if (unlink(p) < 0 && errno != ENOENT) return ks_cli_error("%s: cannot remove: %s", p, strerror(errno));
  }
  return 0;
}

/* Write case k: its directory, scene.json where the scene varies, case.json. */
static int write_case(const sw_spec *sp, long k, int fresh, json_t **cache, long cached[2]) {
  char dir[PATH_MAX], p[PATH_MAX];
  if (sw_case_dir(sp, k, dir, sizeof dir) || sw_mkdirs(dir)) return 1;
  if (fresh && clear_results(dir)) return 1;
  json_t *c = json_object(), *values = json_object(), *args = json_array(), *outs = json_array();
  int rc = !c || !values || !args || !outs;
  for (int i = 0; i < sp->nargs && !rc; i++) rc = json_array_append_new(args, json_string(sp->args[i])) != 0;
  for (int i = 0; i < sp->noutput && !rc; i++) rc = json_array_append_new(outs, json_string(sp->outputs[i])) != 0;
  json_t *scene = NULL;
  if (!rc && has_scene_keys(sp)) {
    json_t *base = base_json(sp, k, cache, cached);
    if (!base) goto fail;
    scene = json_deep_copy(base);
    rc = !scene;
  }
  for (int j = 0; j < sp->nkey && !rc; j++) {
    json_t *v = sw_case_value(sp, k, j);
    const sw_key *key = &sp->keys[j];
    rc = !v || json_object_set(values, key->path, v);
    if (!rc && key->kind == SW_KEY_OPTION) rc = add_option(args, key->path, v) != 0;
    if (!rc && key->kind == SW_KEY_SCENE) {
      char msg[600];
      if (sw_json_set_path(scene, key->path, v, msg, sizeof msg)) {
        json_decref(v);
        ks_cli_error("%s: %s[\"%s\"]: %s%s", sp->file, j < sp->nvary ? "vary" : "samples.ranges", key->path, msg,
                     sp->gen ? " (in the generated base of this case)" : "");
        goto fail;
      }
    }
    json_decref(v);
  }
  if (rc) {
    ks_cli_error("sweep: out of memory");
    goto fail;
  }
  char scene_arg[PATH_MAX + 64];
  if (scene) {
    if (sw_path(p, sizeof p, "%s/scene.json", dir) || sw_write_json(p, scene)) goto fail;
    snprintf(scene_arg, sizeof scene_arg, "scene.json");
  } else if (sp->gen) {
    long v[2];
    case_gen(sp, k, v);
    if (sp->ngen_key > 1)
      snprintf(scene_arg, sizeof scene_arg, "gen:%s:%s=%ld:%s=%ld", sp->gen, sp->gen_key[0], v[0], sp->gen_key[1], v[1]);
    else
      snprintf(scene_arg, sizeof scene_arg, "gen:%s:%s=%ld", sp->gen, sp->gen_key[0], v[0]);
  } else {
    snprintf(scene_arg, sizeof scene_arg, "%s", sp->base_file);
  }
  rc = json_object_set_new(c, "case", json_integer(k)) || json_object_set_new(c, "scene", json_string(scene_arg)) ||
       json_object_set(c, "args", args) || json_object_set(c, "outputs", outs) ||
       json_object_set(c, "values", values) || json_object_set_new(c, "timeout", json_real(sp->timeout));
  if (rc) {
    ks_cli_error("sweep: out of memory");
    goto fail;
  }
  rc = sw_path(p, sizeof p, "%s/case.json", dir) || sw_write_json(p, c);
  json_decref(scene);
  json_decref(c);
  json_decref(values);
  json_decref(args);
  json_decref(outs);
  return rc;
fail:
  json_decref(scene);
  json_decref(c);
  json_decref(values);
  json_decref(args);
  json_decref(outs);
  return 1;
}

/* DIR/sweep.json: the spec, its hash, the cases and the keys. */
static int write_index(const sw_spec *sp) {
  char p[PATH_MAX], hash[32];
  snprintf(hash, sizeof hash, "%016" PRIx64, sp->hash);
  json_t *keys = json_array(), *idx = json_object();
  int rc = !keys || !idx;
  for (int j = 0; j < sp->nkey && !rc; j++) rc = json_array_append_new(keys, json_string(sp->keys[j].path)) != 0;
  char *spec = realpath(sp->file, NULL);
  rc = rc || !spec || json_object_set_new(idx, "spec", json_string(spec)) ||
       json_object_set_new(idx, "hash", json_string(hash)) || json_object_set_new(idx, "cases", json_integer(sp->ncase)) ||
       json_object_set(idx, "keys", keys);
  free(spec);
  if (rc) {
    json_decref(keys);
    json_decref(idx);
    return ks_cli_error("sweep: out of memory");
  }
  rc = sw_path(p, sizeof p, "%s/sweep.json", sp->dir) || sw_write_json(p, idx);
  json_decref(keys);
  json_decref(idx);
  return rc;
}

/* DIR/cases.txt: the case names, one a line, for parallel. */
static int write_list(const sw_spec *sp) {
  int w = sw_case_width(sp->ncase);
  size_t cap = (size_t)sp->ncase * (size_t)(w + 1) + 1;
  char *text = malloc(cap), p[PATH_MAX];
  if (!text) return ks_cli_error("sweep: out of memory");
  size_t n = 0;
  for (long k = 0; k < sp->ncase; k++) n += (size_t)snprintf(text + n, cap - n, "%0*ld\n", w, k);
  int rc = sw_path(p, sizeof p, "%s/cases.txt", sp->dir) || sw_write_file(p, text, n);
  free(text);
  return rc;
}

/* Check DIR/sweep.json against the spec (sweep_case.h). */
int sw_cases_check(const sw_spec *sp) {
  char p[PATH_MAX], msg[PATH_MAX + 128], hash[32];
  if (sw_path(p, sizeof p, "%s/sweep.json", sp->dir)) return 1;
  json_t *idx = sw_read_json(p, msg, sizeof msg);
  if (!idx) return ks_cli_error("sweep: %s (run 'kanesim sweep %s' first)", msg, sp->file);
  snprintf(hash, sizeof hash, "%016" PRIx64, sp->hash);
  const char *h = json_string_value(json_object_get(idx, "hash"));
  int same = h && !strcmp(h, hash);
  json_decref(idx);
  if (!same)
    return ks_cli_error("sweep: %s: the sweep in %s was made from another version of the spec (or another base "
                        "or dir); run 'kanesim sweep %s' again without --resume / --retry-failed", sp->file, sp->dir, sp->file);
  return 0;
}

/* Write every case (sweep_case.h). */
int sw_cases_write(const sw_spec *sp, int fresh) {
  char p[PATH_MAX];
  if (!fresh && sw_cases_check(sp)) return 1;
  if (sw_mkdirs(sp->dir)) return 1;
  if (sw_path(p, sizeof p, "%s/options.err", sp->dir) || sw_check_run_options(sp, p)) return 1;
  if (fresh) {
    if (sw_path(p, sizeof p, "%s/joblog", sp->dir)) return 1;
    if (unlink(p) < 0 && errno != ENOENT) return ks_cli_error("%s: cannot remove: %s", p, strerror(errno));
  }
  json_t *cache = NULL;
  long cached[2] = {0, 0};
  for (long k = 0; k < sp->ncase; k++)
    if (write_case(sp, k, fresh, &cache, cached)) {
      json_decref(cache);
      return 1;
    }
  json_decref(cache);
  return write_list(sp) || write_index(sp);
}
