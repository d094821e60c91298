/* The spec of `kanesim sweep` (sweep_spec.h): reading and checking it (the
 * case values: sweep_values.c; JSON paths into a scene: sweep_path.c). */
#define _XOPEN_SOURCE 700 /* realpath */
#include "sweep_spec.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli_opts.h"
#include "commands.h"
#include "kanesim/scene.h"

/* The spec's top-level keys. */
static const char *const top_keys[] = {"base", "vary", "samples", "args", "outputs", "dir",
                                       "jobs", "timeout", "slurm", "description"};
#define NTOP ((int)(sizeof top_keys / sizeof top_keys[0]))

/* The keys of "slurm". */
static const char *const slurm_keys[] = {"partition", "time", "cpus_per_task", "mem", "account", "qos", "options"};
#define NSLURM ((int)(sizeof slurm_keys / sizeof slurm_keys[0]))

/* The generators a base may name and their keys, as gen:NAME:KEY=V takes them. */
typedef struct {
  const char *name;
  const char *keys[2];
  long max;
} sw_gen;
static const sw_gen gens[] = {
    {"chain", {"n", NULL}, KS_GEN_MAX},           {"tree", {"depth", "branching"}, KS_GEN_MAX},
    {"ladder", {"n", NULL}, KS_GEN_MAX},          {"fourbars", {"n", NULL}, KS_GEN_MAX},
    {"rope", {"n", NULL}, KS_GEN_MAX},            {"ropeladder", {"n", NULL}, KS_GEN_MAX / 3},
};
#define NGENS ((int)(sizeof gens / sizeof gens[0]))

/* `run` options a spec may not set: sweep sets them for every case. */
static const char *const reserved_opts[] = {"-o", "--output", "--stats", "--progress", "--no-progress",
                                            "--quiet", "--help", "-h", "--version", "-V"};
#define NRESERVED ((int)(sizeof reserved_opts / sizeof reserved_opts[0]))

/* One error line "SPEC: WHERE: what" (sweep_spec.h); returns 1. */
static int spec_error(const sw_spec *sp, const char *where, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int spec_error(const sw_spec *sp, const char *where, const char *fmt, ...) {
  char msg[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return ks_cli_error("%s: %s: %s", sp->file, where, msg);
}

/* A whole JSON number (an integer, or a real with no fraction) in *out; 0 or -1. */
static int json_whole(const json_t *v, long *out) {
  if (json_is_integer(v)) {
    json_int_t x = json_integer_value(v);
    if (x < LONG_MIN || x > LONG_MAX) return -1;
    *out = (long)x;
    return 0;
  }
  if (json_is_real(v)) {
    double x = json_real_value(v);
    if (x != floor(x) || fabs(x) > 9e15) return -1;
    *out = (long)x;
    return 0;
  }
  return -1;
}

/* The option a run option word names ("--rtol=1" -> "--rtol"), for the reserved check. */
static int is_reserved(const char *word) {
  size_t len = strcspn(word, "=");
  for (int i = 0; i < NRESERVED; i++)
    if (strlen(reserved_opts[i]) == len && !strncmp(reserved_opts[i], word, len)) return 1;
  return 0;
}

/* An absolute path for p relative to dir (p itself when absolute); malloc'd. */
static char *path_in(const char *dir, const char *p) {
  size_t n = strlen(dir) + strlen(p) + 2;
  char *s = malloc(n);
  if (!s) return NULL;
  if (p[0] == '/')
    snprintf(s, n, "%s", p);
  else
    snprintf(s, n, "%s/%s", dir, p);
  return s;
}

/* The absolute directory of file path; malloc'd, NULL if it cannot be resolved. */
static char *dir_of(const char *path) {
  char *copy = strdup(path);
  if (!copy) return NULL;
  char *slash = strrchr(copy, '/');
  const char *d = slash ? (slash == copy ? "/" : (*slash = '\0', copy)) : ".";
  char *abs = realpath(d, NULL);
  free(copy);
  return abs;
}

/* Check the base: a scene file, or {"gen": NAME, KEY: V, ...}. */
static int parse_base(sw_spec *sp, json_t *b) {
  if (json_is_string(b)) {
    if (!json_string_length(b)) return spec_error(sp, "base", "an empty file name");
    sp->base_file = path_in(sp->spec_dir, json_string_value(b));
    if (!sp->base_file) return ks_cli_error("sweep: out of memory");
    if (access(sp->base_file, R_OK))
      return spec_error(sp, "base", "cannot read '%s': %s", sp->base_file, strerror(errno));
    return 0;
  }
  if (!json_is_object(b))
    return spec_error(sp, "base", "must be a scene file name or {\"gen\": NAME, ...}, e.g. {\"gen\": \"chain\", \"n\": 10}");
  json_t *g = json_object_get(b, "gen");
  if (!json_is_string(g))
    return spec_error(sp, "base", "needs \"gen\": one of chain, tree, ladder, fourbars, rope, ropeladder");
  const sw_gen *gen = NULL;
  for (int i = 0; i < NGENS; i++)
    if (!strcmp(gens[i].name, json_string_value(g))) gen = &gens[i];
  if (!gen) {
    const char *names[NGENS];
    for (int i = 0; i < NGENS; i++) names[i] = gens[i].name;
    const char *s = ks_opt_suggest(json_string_value(g), names, NGENS);
    if (s) return spec_error(sp, "base.gen", "unknown generator '%s' (did you mean '%s'?)", json_string_value(g), s);
    return spec_error(sp, "base.gen", "unknown generator '%s' (chain, tree, ladder, fourbars, rope, ropeladder)",
                      json_string_value(g));
  }
  sp->gen = gen->name;
  sp->ngen_key = gen->keys[1] ? 2 : 1;
  const char *key;
  json_t *v;
  json_object_foreach(b, key, v) {
    if (!strcmp(key, "gen")) continue;
    int k = 0;
    while (k < sp->ngen_key && strcmp(gen->keys[k], key)) k++;
    char where[128];
    snprintf(where, sizeof where, "base.%s", key);
    if (k == sp->ngen_key) {
      const char *s = ks_opt_suggest(key, gen->keys, sp->ngen_key);
      if (s) return spec_error(sp, where, "unknown key for gen %s (did you mean '%s'?)", gen->name, s);
      return spec_error(sp, where, "unknown key for gen %s (keys: %s%s%s)", gen->name, gen->keys[0],
                        sp->ngen_key > 1 ? ", " : "", sp->ngen_key > 1 ? gen->keys[1] : "");
    }
    long x;
    if (json_whole(v, &x) || x < 1 || x > gen->max)
      return spec_error(sp, where, "must be a whole number from 1 to %ld", gen->max);
    sp->gen_val[k] = x;
  }
  /* a size not given here must be varied or sampled (sw_spec_load checks) */
  for (int k = 0; k < sp->ngen_key; k++) sp->gen_key[k] = gen->keys[k];
  return 0;
}

/* Classify and check a varied key named path (where: its place in the spec). */
static int classify_key(sw_spec *sp, const char *path, const char *where, sw_key *k) {
  k->path = path;
  if (!strncmp(path, "--", 2)) {
    k->kind = SW_KEY_OPTION;
    if (is_reserved(path)) return spec_error(sp, where, "'%s' is set by sweep for every case", path);
    if (strchr(path, '=')) return spec_error(sp, where, "an option name without '=VALUE'");
    return 0;
  }
  if (!strncmp(path, "base.", 5)) {
    k->kind = SW_KEY_BASE;
    if (!sp->gen) return spec_error(sp, where, "base.KEY varies a generator's size; the base is a file");
    for (int i = 0; i < sp->ngen_key; i++)
      if (!strcmp(sp->gen_key[i], path + 5)) return 0;
    const char *s = ks_opt_suggest(path + 5, sp->gen_key, sp->ngen_key);
    if (s) return spec_error(sp, where, "gen %s has no key '%s' (did you mean 'base.%s'?)", sp->gen, path + 5, s);
    return spec_error(sp, where, "gen %s has no key '%s' (keys: %s%s%s)", sp->gen, path + 5, sp->gen_key[0],
                      sp->ngen_key > 1 ? ", " : "", sp->ngen_key > 1 ? sp->gen_key[1] : "");
  }
  k->kind = SW_KEY_SCENE;
  if (path[0] == '-') return spec_error(sp, where, "a run option starts with '--'");
  if (!sw_path_valid(path))
    return spec_error(sp, where, "not a scene JSON path (e.g. bodies[0].mass, joints[pin1].q0, gravity[1], "
                                 "simulation.t_end), a run option (--rtol) or base.KEY");
  if (sp->base_file) {
    const char *ext = strrchr(sp->base_file, '.');
    if (ext && (!strcmp(ext, ".urdf") || !strcmp(ext, ".xml") || !strcmp(ext, ".mjcf")))
      return spec_error(sp, where, "a scene JSON path needs a JSON base scene (the base is an XML model: kanesim "
                                   "convert makes one)");
  }
  return 0;
}

/* Check a base.KEY value (a size 1..max of the generator). */
static int check_base_value(sw_spec *sp, const char *where, const json_t *v) {
  long x, max = !strcmp(sp->gen, "ropeladder") ? KS_GEN_MAX / 3 : KS_GEN_MAX;
  if (json_whole(v, &x) || x < 1 || x > max) return spec_error(sp, where, "must be a whole number from 1 to %ld", max);
  return 0;
}

/* Check a value of an option key: a number, a string, or true / false. */
static int check_option_value(sw_spec *sp, const char *where, const json_t *v) {
  if (json_is_number(v) || json_is_string(v) || json_is_boolean(v)) return 0;
  return spec_error(sp, where, "an option's value is a number, a string, or true / false (a flag on / off)");
}

/* Check "vary": {PATH: [values...], ...}. */
static int parse_vary(sw_spec *sp, json_t *vary) {
  if (!json_is_object(vary)) return spec_error(sp, "vary", "must be an object {PATH: [VALUES...]}");
  sp->ngrid = 1;
  const char *key;
  json_t *v;
  json_object_foreach(vary, key, v) {
    char where[256];
    snprintf(where, sizeof where, "vary[\"%s\"]", key);
    sw_key *k = &sp->keys[sp->nkey];
    if (classify_key(sp, key, where, k)) return 1;
    if (!json_is_array(v) || !json_array_size(v)) return spec_error(sp, where, "must be a non-empty list of values");
    size_t i;
    json_t *x;
    json_array_foreach(v, i, x) {
      char w[300];
      snprintf(w, sizeof w, "%s[%zu]", where, i);
      if (k->kind == SW_KEY_BASE && check_base_value(sp, w, x)) return 1;
      if (k->kind == SW_KEY_OPTION && check_option_value(sp, w, x)) return 1;
    }
    k->values = v;
    sp->nkey++;
    sp->nvary++;
    if (sp->ngrid > SW_MAX_CASES / (long)json_array_size(v))
      return spec_error(sp, "vary", "more than %ld cases", SW_MAX_CASES);
    sp->ngrid *= (long)json_array_size(v);
  }
  return 0;
}

/* A numeric [lo, hi] pair into lo, hi; 0 or 1 after the error line. */
static int range_pair(sw_spec *sp, const char *where, const json_t *a, double *lo, double *hi) {
  if (!json_is_array(a) || json_array_size(a) != 2 || !json_is_number(json_array_get(a, 0)) ||
      !json_is_number(json_array_get(a, 1)))
    return spec_error(sp, where, "a range is [LO, HI], two numbers");
  *lo = json_number_value(json_array_get(a, 0));
  *hi = json_number_value(json_array_get(a, 1));
  if (!(*lo <= *hi)) return spec_error(sp, where, "LO %g is above HI %g", *lo, *hi);
  return 0;
}

/* Check "samples": {"n": N, "seed": S, "ranges": {PATH: RANGE, ...}}. */
static int parse_samples(sw_spec *sp, json_t *s) {
  static const char *const keys[] = {"n", "seed", "ranges"};
  if (!json_is_object(s)) return spec_error(sp, "samples", "must be an object {\"n\": N, \"seed\": S, \"ranges\": {...}}");
  const char *key;
  json_t *v;
  json_object_foreach(s, key, v) {
    int known = !strcmp(key, "n") || !strcmp(key, "seed") || !strcmp(key, "ranges");
    if (!known) {
      char where[128];
      snprintf(where, sizeof where, "samples.%s", key);
      const char *sg = ks_opt_suggest(key, keys, 3);
      if (sg) return spec_error(sp, where, "unknown key (did you mean '%s'?)", sg);
      return spec_error(sp, where, "unknown key (samples has n, seed, ranges)");
    }
  }
  long n, seed = 0;
  if (json_whole(json_object_get(s, "n"), &n) || n < 1 || n > SW_MAX_CASES)
    return spec_error(sp, "samples.n", "must be a whole number from 1 to %ld", SW_MAX_CASES);
  json_t *jseed = json_object_get(s, "seed");
  if (jseed && (json_whole(jseed, &seed) || seed < 0))
    return spec_error(sp, "samples.seed", "must be a whole number 0 or more");
  json_t *ranges = json_object_get(s, "ranges");
  if (!json_is_object(ranges) || !json_object_size(ranges))
    return spec_error(sp, "samples.ranges", "must be an object {PATH: [LO, HI], ...} with at least one key");
  sp->nsample = n;
  sp->seed = (uint64_t)seed;
  json_object_foreach(ranges, key, v) {
    char where[256];
    snprintf(where, sizeof where, "samples.ranges[\"%s\"]", key);
    if (json_object_get(json_object_get(sp->root, "vary"), key))
      return spec_error(sp, where, "'%s' is in vary too", key);
    sw_key *k = &sp->keys[sp->nkey];
    if (classify_key(sp, key, where, k)) return 1;
    k->dist = SW_DIST_UNIFORM;
    const json_t *pair = v;
    if (json_is_object(v)) {
      if (json_object_size(v) != 1) return spec_error(sp, where, "one of {\"uniform\": [LO, HI]}, {\"log\": ...}, {\"int\": ...}");
      const char *d = json_object_iter_key(json_object_iter((json_t *)v));
      pair = json_object_get(v, d);
      if (!strcmp(d, "log")) k->dist = SW_DIST_LOG;
      else if (!strcmp(d, "int")) k->dist = SW_DIST_INT;
      else if (strcmp(d, "uniform")) return spec_error(sp, where, "unknown distribution '%s' (uniform, log, int)", d);
    }
    if (range_pair(sp, where, pair, &k->lo, &k->hi)) return 1;
    if (k->dist == SW_DIST_LOG && !(k->lo > 0)) return spec_error(sp, where, "a log range needs LO > 0");
    if (k->dist == SW_DIST_INT && (k->lo != floor(k->lo) || k->hi != floor(k->hi)))
      return spec_error(sp, where, "an int range needs whole LO and HI");
    if (k->kind == SW_KEY_BASE) {
      if (k->dist != SW_DIST_INT) return spec_error(sp, where, "a generator's size is sampled as {\"int\": [LO, HI]}");
      json_t *lo = json_integer((json_int_t)k->lo), *hi = json_integer((json_int_t)k->hi);
      int bad = check_base_value(sp, where, lo) || check_base_value(sp, where, hi);
      json_decref(lo);
      json_decref(hi);
      if (bad) return 1;
    }
    sp->nkey++;
  }
  return 0;
}

/* Check a list of words (args: run options; outputs). */
static int parse_words(sw_spec *sp, const char *name, json_t *a, const char ***out, int *n) {
  if (!json_is_array(a)) return spec_error(sp, name, "must be a list of strings");
  *out = calloc(json_array_size(a) + 1, sizeof **out);
  if (!*out) return ks_cli_error("sweep: out of memory");
  size_t i;
  json_t *x;
  json_array_foreach(a, i, x) {
    char where[64];
    snprintf(where, sizeof where, "%s[%zu]", name, i);
    if (json_is_number(x) && !strcmp(name, "args")) {
      char *t = sw_value_text(x); /* a number as an option's value */
      if (!t) return ks_cli_error("sweep: out of memory");
      json_array_set_new(a, i, json_string(t));
      free(t);
      x = json_array_get(a, i);
    }
    if (!json_is_string(x) || !json_string_length(x)) return spec_error(sp, where, "must be a non-empty string");
    (*out)[(*n)++] = json_string_value(x);
  }
  return 0;
}

/* Check the args (run options sweep does not set itself). */
static int check_args(sw_spec *sp) {
  for (int i = 0; i < sp->nargs; i++) {
    char where[64];
    snprintf(where, sizeof where, "args[%d]", i);
    if (sp->args[i][0] == '-' && is_reserved(sp->args[i]))
      return spec_error(sp, where, "'%s' is set by sweep for every case (each writes its out.csv, with --stats)",
                        sp->args[i]);
    if (sp->args[i][0] != '-' && (i == 0 || sp->args[i - 1][0] != '-'))
      return spec_error(sp, where, "'%s' is not an option (the scene is the spec's base)", sp->args[i]);
  }
  return 0;
}

/* Check the outputs: check.KEY, COLUMN, last:|min:|max:|absmax:COLUMN. */
static int check_outputs(sw_spec *sp) {
  for (int i = 0; i < sp->noutput; i++) {
    char where[64];
    snprintf(where, sizeof where, "outputs[%d]", i);
    const char *o = sp->outputs[i], *colon = strchr(o, ':');
    if (!strncmp(o, "stat.", 5))
      return spec_error(sp, where, "the stat.* values are in the table already ('%s')", o);
    if (!strncmp(o, "check.", 5) && !o[6]) return spec_error(sp, where, "check.KEY needs a key (e.g. check.bodies)");
    if (colon) {
      size_t n = (size_t)(colon - o);
      int ok = (n == 4 && !strncmp(o, "last", 4)) || (n == 3 && !strncmp(o, "min", 3)) ||
               (n == 3 && !strncmp(o, "max", 3)) || (n == 6 && !strncmp(o, "absmax", 6));
      if (!ok || !colon[1])
        return spec_error(sp, where, "'%s': an output is check.KEY, COLUMN, or last:, min:, max:, absmax: COLUMN", o);
    }
    for (int j = 0; j < i; j++)
      if (!strcmp(sp->outputs[j], o)) return spec_error(sp, where, "'%s' is listed twice", o);
  }
  return 0;
}

/* Check the slurm object's keys and types. */
static int parse_slurm(sw_spec *sp, json_t *s) {
  if (!json_is_object(s)) return spec_error(sp, "slurm", "must be an object (partition, time, cpus_per_task, mem, ...)");
  const char *key;
  json_t *v;
  json_object_foreach(s, key, v) {
    char where[128];
    snprintf(where, sizeof where, "slurm.%s", key);
    int k = 0;
    while (k < NSLURM && strcmp(slurm_keys[k], key)) k++;
    if (k == NSLURM) {
      const char *sg = ks_opt_suggest(key, slurm_keys, NSLURM);
      if (sg) return spec_error(sp, where, "unknown key (did you mean '%s'?)", sg);
      return spec_error(sp, where, "unknown key (partition, time, cpus_per_task, mem, account, qos, options)");
    }
    long x;
    if (!strcmp(key, "cpus_per_task")) {
      if (json_whole(v, &x) || x < 1) return spec_error(sp, where, "must be a whole number 1 or more");
    } else if (!strcmp(key, "options")) {
      size_t i;
      json_t *o;
      if (!json_is_array(v)) return spec_error(sp, where, "must be a list of sbatch options (strings)");
      json_array_foreach(v, i, o) if (!json_is_string(o) || strpbrk(json_string_value(o), "\n\r"))
          return spec_error(sp, where, "must be a list of sbatch options (strings, one line each)");
    } else if (!json_is_string(v) || strpbrk(json_string_value(v), "\n\r ")) {
      return spec_error(sp, where, "must be a string (one word)");
    }
  }
  sp->slurm = s;
  return 0;
}

/* FNV-1a of text, continuing h. */
static uint64_t fnv1a(uint64_t h, const char *text) {
  for (const unsigned char *p = (const unsigned char *)text; *p; p++) h = (h ^ *p) * 1099511628211ULL;
  return h;
}

/* Read and check a spec (sweep_spec.h). */
int sw_spec_load(const char *path, const char *dir_override, sw_spec *sp) {
  memset(sp, 0, sizeof *sp);
  sp->file = strdup(path);
  if (!sp->file) return ks_cli_error("sweep: out of memory");
  FILE *f = fopen(path, "rb");
  if (!f) return ks_cli_error("%s: cannot open: %s", path, strerror(errno));
  json_error_t jerr;
  sp->root = json_loadf(f, JSON_REJECT_DUPLICATES, &jerr);
  fclose(f);
  if (!sp->root) return ks_cli_error("%s:%d:%d: malformed JSON: %s", path, jerr.line, jerr.column, jerr.text);
  if (!json_is_object(sp->root)) return ks_cli_error("%s: a sweep spec is a JSON object ({\"base\": ..., ...})", path);
  sp->spec_dir = dir_of(path);
  if (!sp->spec_dir) return ks_cli_error("%s: cannot resolve its directory: %s", path, strerror(errno));
  const char *key;
  json_t *v;
  json_object_foreach(sp->root, key, v) {
    int k = 0;
    while (k < NTOP && strcmp(top_keys[k], key)) k++;
    if (k == NTOP) {
      const char *s = ks_opt_suggest(key, top_keys, NTOP);
      if (s) return spec_error(sp, key, "unknown key (did you mean '%s'?)", s);
      return spec_error(sp, key, "unknown key (a spec has base, vary, samples, args, outputs, dir, jobs, timeout, "
                                 "slurm, description)");
    }
  }
  json_t *base = json_object_get(sp->root, "base");
  if (!base) return ks_cli_error("%s: no \"base\" (a scene file, or {\"gen\": \"chain\", \"n\": 10})", path);
  if (parse_base(sp, base)) return 1;
  json_t *vary = json_object_get(sp->root, "vary"), *samples = json_object_get(sp->root, "samples");
  json_t *ranges = json_object_get(samples, "ranges");
  size_t maxkeys = json_object_size(vary) + json_object_size(ranges) + 1;
  sp->keys = calloc(maxkeys, sizeof *sp->keys);
  if (!sp->keys) return ks_cli_error("sweep: out of memory");
  sp->ngrid = 1;
  if (vary && parse_vary(sp, vary)) return 1;
  if (samples && parse_samples(sp, samples)) return 1;
  if (sp->nsample && sp->ngrid > SW_MAX_CASES / sp->nsample)
    return spec_error(sp, "samples.n", "vary x samples.n is more than %ld cases", SW_MAX_CASES);
  sp->ncase = sp->ngrid * (sp->nsample ? sp->nsample : 1);
  if (sp->gen)
    for (int i = 0; i < sp->ngen_key; i++) {
      int given = sp->gen_val[i] > 0;
      for (int j = 0; j < sp->nkey && !given; j++)
        given = sp->keys[j].kind == SW_KEY_BASE && !strcmp(sp->keys[j].path + 5, sp->gen_key[i]);
      if (!given) return spec_error(sp, "base", "gen %s needs \"%s\" (in base, or varied as base.%s)", sp->gen,
                                    sp->gen_key[i], sp->gen_key[i]);
    }
  json_t *a = json_object_get(sp->root, "args");
  if (a && (parse_words(sp, "args", a, &sp->args, &sp->nargs) || check_args(sp))) return 1;
  json_t *o = json_object_get(sp->root, "outputs");
  if (o && (parse_words(sp, "outputs", o, &sp->outputs, &sp->noutput) || check_outputs(sp))) return 1;
  json_t *d = json_object_get(sp->root, "dir");
  if (d && (!json_is_string(d) || !json_string_length(d))) return spec_error(sp, "dir", "must be a directory name");
  if (dir_override) { /* relative to the working directory, as a command line's paths are */
    char cwd[PATH_MAX];
    sp->dir = dir_override[0] == '/' ? strdup(dir_override) : getcwd(cwd, sizeof cwd) ? path_in(cwd, dir_override) : NULL;
  } else if (d) {
    sp->dir = path_in(sp->spec_dir, json_string_value(d));
  } else { /* SPEC.json -> SPEC.sweep beside it */
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t n = strlen(b);
    if (n > 5 && !strcmp(b + n - 5, ".json")) n -= 5;
    char name[512];
    snprintf(name, sizeof name, "%.*s.sweep", (int)(n < 500 ? n : 500), b);
    sp->dir = path_in(sp->spec_dir, name);
  }
  if (!sp->dir) return ks_cli_error("sweep: cannot make the directory's path: %s", strerror(errno));
  json_t *j = json_object_get(sp->root, "jobs");
  if (j && (json_whole(j, &sp->jobs) || sp->jobs < 1)) return spec_error(sp, "jobs", "must be a whole number 1 or more");
  json_t *t = json_object_get(sp->root, "timeout");
  if (t && (!json_is_number(t) || !(json_number_value(t) > 0) || !isfinite(json_number_value(t))))
    return spec_error(sp, "timeout", "must be a positive number of seconds");
  sp->timeout = t ? json_number_value(t) : 0;
  json_t *sl = json_object_get(sp->root, "slurm");
  if (sl && parse_slurm(sp, sl)) return 1;
  char *text = json_dumps(sp->root, JSON_SORT_KEYS | JSON_COMPACT);
  if (!text) return ks_cli_error("sweep: out of memory");
  sp->hash = fnv1a(fnv1a(fnv1a(14695981039346656037ULL, text), sp->base_file ? sp->base_file : ""), sp->dir);
  free(text);
  return 0;
}

/* Free a spec (sweep_spec.h). */
void sw_spec_free(sw_spec *sp) {
  free(sp->file);
  free(sp->spec_dir);
  free(sp->base_file);
  free(sp->keys);
  free(sp->args);
  free(sp->outputs);
  free(sp->dir);
  json_decref(sp->root);
  memset(sp, 0, sizeof *sp);
}
