/* The spec of `kanesim sweep`: a base scene (a file or a generator), the
 * varied keys (grids and random samples), the run options and outputs, and
 * the cases they make. Errors are one line naming the spec file and the JSON
 * path of the offending entry (malformed JSON: FILE:LINE:COL). */
#ifndef KANESIM_APPS_SWEEP_SPEC_H
#define KANESIM_APPS_SWEEP_SPEC_H

#include <jansson.h>
#include <stddef.h>
#include <stdint.h>

/* What a varied key names. */
typedef enum {
  SW_KEY_SCENE,  /* a value in the scene, by JSON path: bodies[0].mass, joints[pin1].q0 */
  SW_KEY_OPTION, /* a `kanesim run` option: --rtol (true / false: a flag on / off) */
  SW_KEY_BASE    /* a generator's size: base.n, base.depth, base.branching */
} sw_key_kind;

/* How a sampled key is drawn. */
typedef enum { SW_DIST_UNIFORM, SW_DIST_LOG, SW_DIST_INT } sw_dist;

/* One varied key: a grid's list of values (vary) or a sampled range (samples.ranges). */
typedef struct {
  const char *path;  /* as the spec writes it (a key of the spec's root, borrowed) */
  sw_key_kind kind;
  json_t *values;    /* vary: the array of values (borrowed); NULL for a sampled key */
  sw_dist dist;      /* sampled: how */
  double lo, hi;     /* sampled: the range, lo <= x <= hi */
} sw_key;

/* A parsed spec. Strings borrowed from root live as long as the spec. */
typedef struct {
  char *file;            /* the spec's path as given */
  char *spec_dir;        /* its directory, absolute */
  json_t *root;          /* the spec's JSON */
  char *base_file;       /* the base scene, absolute; NULL for a generator */
  const char *gen;       /* the generator (chain, tree, ladder, fourbars, rope, ropeladder); NULL for a file */
  const char *gen_key[2];/* its keys (n; depth, branching) */
  long gen_val[2];       /* their base values */
  int ngen_key;
  int nkey;              /* varied keys: the grid's (nvary) first, then the sampled ones */
  sw_key *keys;          /* (nkey) */
  int nvary;
  long ngrid;            /* grid points: the product of the vary lists' lengths (1 without vary) */
  long nsample;          /* samples.n (0: no samples) */
  uint64_t seed;         /* samples.seed */
  int nargs;
  const char **args;     /* (nargs) the run options, each a word */
  int noutput;
  const char **outputs;  /* (noutput) check.KEY, COLUMN, last:|min:|max:|absmax:COLUMN */
  char *dir;             /* where the cases go, absolute */
  long jobs;             /* parallel's -j (0: the cores) */
  double timeout;        /* seconds a case may run (0: no limit) */
  json_t *slurm;         /* the "slurm" object (borrowed; NULL: none) */
  long ncase;            /* ngrid x max(nsample, 1) */
  uint64_t hash;         /* of the spec's content (sorted, compact) and the base file's path */
} sw_spec;

/* Largest number of cases of a sweep. */
#define SW_MAX_CASES 1000000L

/* Read and check the spec file path; dir_override (NULL: none) replaces its
 * "dir". Returns 0, or 1 after one error line. */
int sw_spec_load(const char *path, const char *dir_override, sw_spec *sp);

/* Check the spec's run options (args and every option value, a sampled one at
 * its two ends) by `kanesim run OPTIONS --help`, run's stderr into errfile
 * (removed after). Returns 0, or 1 after one error line "SPEC: args / vary:
 * kanesim run refuses the options: RUN'S MESSAGE". */
int sw_check_run_options(const sw_spec *sp, const char *errfile);

/* Free what sw_spec_load made. */
void sw_spec_free(sw_spec *sp);

/* Key j's value in case k (a new reference). */
json_t *sw_case_value(const sw_spec *sp, long k, int j);

/* The value of a case's key as text for a table or an option: integers as
 * %lld, reals as %.17g, strings as they are, true / false, other JSON compact.
 * Returns a malloc'd string or NULL (out of memory). */
char *sw_value_text(const json_t *v);

/* x as the shortest %.15g / %.16g / %.17g text that reads back as x, in buf. */
const char *sw_number_text(char *buf, size_t bufsize, double x);

/* 1 if path is a well-formed scene JSON path: keys joined by '.', each
 * followed by any number of [N] or [NAME] selectors (bodies[0].mass, gravity[1],
 * joints[pin1].q0). */
int sw_path_valid(const char *path);

/* Set the value at a scene JSON path (a.b[3].c, [NAME] picks the array element
 * whose "name" is NAME) in root to v (a new reference is taken). The last
 * object key may be new; every other step must exist. Returns 0, or 1 with
 * why in msg (msgsize bytes). */
int sw_json_set_path(json_t *root, const char *path, json_t *v, char *msg, size_t msgsize);

#endif
