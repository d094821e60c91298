/* The run options of a sweep checked by `kanesim run` itself before any case
 * is written (sweep_spec.h, sw_check_run_options). */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "sweep_io.h"
#include "sweep_spec.h"

/* Most words one check passes. */
#define MAX_WORDS 512

/* The first "error: " line of file path, without the prefix, into msg. */
static void first_error(const char *path, char *msg, size_t n) {
  FILE *f = fopen(path, "r");
  char line[2048];
  snprintf(msg, n, "it exits with an error");
  while (f && fgets(line, sizeof line, f)) {
    if (strncmp(line, "error: ", 7)) continue;
    line[strcspn(line, "\n")] = '\0';
    snprintf(msg, n, "%s", line + 7);
    break;
  }
  if (f) fclose(f);
}

/* The number of checks: the longest list of an option key (a sampled one: its two ends). */
static long checks_needed(const sw_spec *sp) {
  long n = 1;
  for (int j = 0; j < sp->nkey; j++) {
    if (sp->keys[j].kind != SW_KEY_OPTION) continue;
    long m = sp->keys[j].values ? (long)json_array_size(sp->keys[j].values) : 2;
    if (m > n) n = m;
  }
  return n;
}

/* Value i of option key j as text (NULL: leave the option out); malloc'd in *text. */
static int option_value(const sw_key *k, long i, char **text, int *flag) {
  json_t *v = NULL;
  if (k->values) {
    v = json_incref(json_array_get(k->values, (size_t)(i % (long)json_array_size(k->values))));
  } else {
    double x = i % 2 ? k->hi : k->lo;
    v = k->dist == SW_DIST_INT ? json_integer((json_int_t)x) : json_real(x);
  }
  *flag = json_is_boolean(v) ? (json_is_true(v) ? 1 : -1) : 0;
  *text = *flag ? NULL : sw_value_text(v);
  json_decref(v);
  return *flag || *text ? 0 : -1;
}

/* Check the spec's run options with `kanesim run OPTIONS --help` (sweep_spec.h). */
int sw_check_run_options(const sw_spec *sp, const char *errfile) {
  char exe[PATH_MAX];
  if (sw_self_exe(exe, sizeof exe)) return 1;
  long n = checks_needed(sp);
  for (long i = 0; i < n; i++) {
    char *av[MAX_WORDS], *owned[MAX_WORDS];
    int na = 0, no = 0, bad = 0;
    av[na++] = exe;
    av[na++] = "run";
    for (int a = 0; a < sp->nargs && na < MAX_WORDS - 8; a++) av[na++] = (char *)sp->args[a];
    for (int j = 0; j < sp->nkey && !bad; j++) {
      const sw_key *k = &sp->keys[j];
      if (k->kind != SW_KEY_OPTION) continue;
      char *t = NULL;
      int flag = 0;
      if (option_value(k, i, &t, &flag) || na >= MAX_WORDS - 8) {
        bad = 1;
        break;
      }
      if (flag < 0) continue;
      av[na++] = (char *)k->path;
      if (t) av[na++] = owned[no++] = t;
    }
    av[na++] = "--help";
    av[na] = NULL;
    int status = -1, start_errno = 0, timed_out = 0;
    int failed = bad || sw_spawn_wait(av, "/dev/null", errfile, 30, &status, &start_errno, &timed_out, NULL);
    for (int o = 0; o < no; o++) free(owned[o]);
    if (failed) return ks_cli_error("sweep: cannot check the run options with %s: %s", exe,
                                    bad ? "too many words" : strerror(start_errno));
    if (status != 0) {
      char msg[2100];
      first_error(errfile, msg, sizeof msg);
      unlink(errfile);
      return ks_cli_error("%s: args / vary: kanesim run refuses the options: %s", sp->file, msg);
    }
  }
  unlink(errfile);
  return 0;
}
