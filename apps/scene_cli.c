/* Loading a scene for a subcommand. */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include "scene_cli.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli_opts.h"
#include "commands.h"
#include "kanesim/scene.h"

/* The generators of gen: specs and their keys (all required). */
typedef struct {
  const char *name;
  const char *keys[2]; /* NULL-terminated when fewer */
  long max[2];         /* largest value of each key */
} gen_kind;

static const gen_kind gen_kinds[] = {
    {"chain", {"n", NULL}, {KS_GEN_MAX, 0}},
    {"tree", {"depth", "branching"}, {KS_GEN_MAX, KS_GEN_MAX}},
    {"ladder", {"n", NULL}, {KS_GEN_MAX, 0}},
    {"fourbars", {"n", NULL}, {KS_GEN_MAX, 0}},
    {"rope", {"n", NULL}, {KS_GEN_MAX, 0}},
    {"ropeladder", {"n", NULL}, {KS_GEN_MAX / 3, 0}},
};
#define NGEN ((int)(sizeof gen_kinds / sizeof gen_kinds[0]))

/* 1 if spec names a generated scene. */
int ks_cli_is_gen(const char *spec) { return spec && !strncmp(spec, "gen:", 4); }

/* Write generator g's scene with values v as JSON into memory and load it. */
static int gen_through_text(const gen_kind *g, const long *v, const char *spec, ks_scene **scene) {
  char *text = NULL;
  size_t size = 0;
  FILE *f = open_memstream(&text, &size);
  if (!f) return ks_cli_error("%s: out of memory", spec);
  int rc = !strcmp(g->name, "tree")     ? ks_gen_tree_write(f, v[0], v[1])
           : !strcmp(g->name, "ladder") ? ks_gen_ladder_write(f, v[0])
           : !strcmp(g->name, "fourbars") ? ks_gen_fourbars_write(f, v[0])
           : !strcmp(g->name, "rope")   ? ks_gen_rope_write(f, v[0])
                                        : ks_gen_ropeladder_write(f, v[0]);
  if (fclose(f) && !rc) rc = KS_ERR_MEMORY;
  if (rc) {
    free(text);
    return ks_cli_error("%s: %s", spec, rc == KS_ERR_ARGUMENT ? "invalid size" : "out of memory");
  }
  char source[32];
  snprintf(source, sizeof source, "<gen %s>", g->name);
  ks_error err = {0};
  rc = ks_scene_load_string(text, source, scene, &err);
  free(text);
  return rc ? ks_cli_error("%s", err.text) : 0;
}

/* The scene of a generator spec (scene_cli.h). */
int ks_cli_gen_scene(const char *spec, ks_scene **scene) {
  const char *p = spec + 4;
  size_t len = strcspn(p, ":");
  const gen_kind *g = NULL;
  for (int i = 0; i < NGEN; i++)
    if (strlen(gen_kinds[i].name) == len && !strncmp(gen_kinds[i].name, p, len)) g = &gen_kinds[i];
  if (!g) {
    const char *names[NGEN];
    for (int i = 0; i < NGEN; i++) names[i] = gen_kinds[i].name;
    char word[64];
    snprintf(word, sizeof word, "%.*s", (int)(len < 63 ? len : 63), p);
    const char *s = ks_opt_suggest(word, names, NGEN);
    if (s) return ks_cli_error("%s: unknown generator '%s' (did you mean '%s'?)", spec, word, s);
    return ks_cli_error("%s: unknown generator '%s' (available: chain, tree, ladder, fourbars, rope, ropeladder)",
                        spec, word);
  }
  int nkey = g->keys[1] ? 2 : 1;
  long v[2] = {0, 0};
  int seen[2] = {0, 0};
  for (p += len; *p == ':';) {
    p++;
    size_t klen = strcspn(p, "=:");
    int k = 0;
    while (k < nkey && !(strlen(g->keys[k]) == klen && !strncmp(g->keys[k], p, klen))) k++;
    char key[64];
    snprintf(key, sizeof key, "%.*s", (int)(klen < 63 ? klen : 63), p);
    if (k == nkey) {
      const char *s = ks_opt_suggest(key, g->keys, nkey);
      if (s) return ks_cli_error("%s: unknown key '%s' for %s (did you mean '%s'?)", spec, key, g->name, s);
      return ks_cli_error("%s: unknown key '%s' for %s (keys: %s%s%s)", spec, key, g->name, g->keys[0],
                          nkey > 1 ? ", " : "", nkey > 1 ? g->keys[1] : "");
    }
    if (p[klen] != '=') return ks_cli_error("%s: key '%s' needs a value (%s=N)", spec, key, key);
    const char *val = p + klen + 1;
    size_t vlen = strcspn(val, ":");
    char text[32];
    snprintf(text, sizeof text, "%.*s", (int)(vlen < 31 ? vlen : 31), val);
    char *end = NULL;
    errno = 0;
    long x = strtol(text, &end, 10);
    if (vlen == 0 || vlen > 30 || errno || *end || text[0] == ' ' || text[0] == '+' || x < 1 || x > g->max[k])
      return ks_cli_error("%s: %s must be a whole number from 1 to %ld, got '%.*s'", spec, key, g->max[k], (int)vlen,
                          val);
    v[k] = x;
    seen[k] = 1;
    p = val + vlen;
  }
  for (int k = 0; k < nkey; k++)
    if (!seen[k])
      return ks_cli_error("%s: %s needs %s=N (e.g. gen:%s%s)", spec, g->name, g->keys[k], g->name,
                          nkey > 1 ? ":depth=4:branching=2" : ":n=100");
  if (!strcmp(g->name, "tree")) {
    long n = 0;
    if (ks_gen_tree_size(v[0], v[1], &n))
      return ks_cli_error("%s: a tree of depth %ld and branching %ld has more than %ld rods", spec, v[0], v[1],
                          KS_GEN_MAX);
  }
  if (!strcmp(g->name, "chain")) {
    ks_error err = {0};
    return ks_gen_chain_scene(v[0], scene, &err) ? ks_cli_error("%s: %s", spec, err.text) : 0;
  }
  return gen_through_text(g, v, spec, scene);
}

/* Read all of standard input into a NUL-terminated buffer; NULL after an error line. */
static char *read_stdin(void) {
  size_t cap = 1 << 16, n = 0;
  char *buf = malloc(cap);
  while (buf) {
    if (n + 1 >= cap) {
      char *b = cap < ((size_t)-1) / 2 ? realloc(buf, cap * 2) : NULL;
      if (!b) break;
      buf = b, cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - 1 - n, stdin);
    n += got;
    if (got == 0) {
      if (ferror(stdin)) {
        ks_cli_error("<stdin>: read failed: %s", strerror(errno ? errno : EIO));
        free(buf);
        return NULL;
      }
      buf[n] = '\0';
      return buf;
    }
  }
  free(buf);
  ks_cli_error("<stdin>: out of memory reading the scene");
  return NULL;
}

/* Load, validate and compile; print warnings and the assembly report. */
int ks_cli_load(const char *path, int flags, ks_scene **scene, ks_model **model) {
  ks_error err = {0};
  int rc = 0;
  if (ks_cli_is_gen(path)) {
    if (ks_cli_gen_scene(path, scene)) return 1;
  } else if (path && !strcmp(path, "-")) {
    char *text = read_stdin();
    if (!text) return 1;
    rc = ks_scene_load_string_flags(text, "<stdin>", flags, scene, &err);
    free(text);
  } else {
    rc = path ? ks_scene_load_file_flags(path, flags, scene, &err)
              : ks_scene_load_string_flags(ks_embedded_scene_json, "<embedded rhombic_linkage.json>", flags, scene,
                                           &err);
  }
  if (rc) return ks_cli_error("%s", err.text);
  for (int i = 0; i < (*scene)->nwarning; i++) fprintf(stderr, "warning: %s\n", (*scene)->warnings[i]);
  rc = ks_model_compile(*scene, model, &err);
  if (rc) {
    ks_scene_free(scene);
    return ks_cli_error("%s", err.text);
  }
  char text[2 * KS_ERROR_TEXT];
  if (ks_model_adjustment_text(*model, text, sizeof text)) fprintf(stderr, "warning: %s\n", text);
  return 0;
}

/* Whether output is the scene's own file (scene_cli.h). */
int ks_cli_same_file(const char *scene, const char *output) {
  if (!output || !strcmp(output, "-") || ks_cli_is_gen(scene)) return 0;
  struct stat so, si;
  if (stat(output, &so)) return 0; /* not there yet: a new file */
  if (!scene) return 0;            /* the embedded scene */
  int rc = !strcmp(scene, "-") ? fstat(0, &si) : stat(scene, &si);
  return rc == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino;
}
