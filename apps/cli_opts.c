/* Option parsing shared by the subcommands (cli_opts.h). */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include "cli_opts.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "kanesim/status.h"
#include "kanesim/version.h"

/* Most long options a command has (for the suggestion list). */
#define KS_OPT_MAX 64

/* The long option named exactly name[0..len), NULL if none. */
static const struct option *find_long(const ks_optspec *sp, const char *name, size_t len) {
  for (const struct option *o = sp->longopts; o && o->name; o++)
    if (strlen(o->name) == len && !strncmp(o->name, name, len)) return o;
  return NULL;
}

/* The closest name to word, NULL if none is a likely typo (cli_opts.h): the library's. */
const char *ks_opt_suggest(const char *word, const char *const *names, int n) { return ks_suggest_name(word, names, n); }

/* One error line for the unknown option word (its name part name[0..len)). */
static int unknown_option(const ks_optspec *sp, const char *word, const char *name, size_t len) {
  const char *names[KS_OPT_MAX];
  int n = 0;
  for (const struct option *o = sp->longopts; o && o->name && n < KS_OPT_MAX; o++) names[n++] = o->name;
  char given[64];
  snprintf(given, sizeof given, "%.*s", (int)(len < 63 ? len : 63), name);
  const char *s = len ? ks_opt_suggest(given, names, n) : NULL;
  size_t wl = strcspn(word, "=");
  if (s) return ks_cli_error("%s: unknown option '%.*s' (did you mean '--%s'?)", sp->cmd, (int)wl, word, s);
  return ks_cli_error("%s: unknown option '%.*s' (see 'kanesim %s --help')", sp->cmd, (int)wl, word, sp->cmd);
}

/* Check the option words of argv exactly (cli_opts.h). */
int ks_opt_prescan(const ks_optspec *sp, int argc, char **argv) {
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--")) break;
    if (a[0] != '-' || a[1] == '\0') continue; /* a positional argument, or "-" (stdin / stdout) */
    int dashes = a[1] == '-' ? 2 : 1;
    const char *name = a + dashes;
    size_t len = strcspn(name, "=");
    const struct option *o = NULL;
    if (dashes == 2 || sp->long_only) o = find_long(sp, name, len);
    if (o) {
      if (name[len] == '=' && o->has_arg == no_argument)
        return ks_cli_error("%s: option '--%s' takes no value", sp->cmd, o->name);
      if (name[len] != '=' && o->has_arg == required_argument) i++; /* its value */
      continue;
    }
    if (dashes == 2) return unknown_option(sp, a, name, len);
    /* -x: a cluster of short options, the last one perhaps with its value */
    for (const char *c = name; *c; c++) {
      const char *p = strchr(sp->shortopts, *c);
      if (!p || *c == ':') return unknown_option(sp, a, name, c == name && !name[1] ? 0 : len);
      if (p[1] == ':') {
        if (!c[1]) i++; /* "-o FILE" */
        break;           /* "-oFILE" */
      }
    }
  }
  return 0;
}

/* The next option of argv (cli_opts.h). */
int ks_opt_next(const ks_optspec *sp, int argc, char **argv, int *started) {
  char optstring[80];
  snprintf(optstring, sizeof optstring, "-:%s", sp->shortopts);
  if (!*started) {
    optind = 0; /* glibc: start afresh */
    opterr = 0; /* our own messages */
    *started = 1;
  }
  int c = sp->long_only ? getopt_long_only(argc, argv, optstring, sp->longopts, NULL)
                        : getopt_long(argc, argv, optstring, sp->longopts, NULL);
  if (c == ':') {
    ks_cli_error("%s: %s needs a value", sp->cmd, argv[optind - 1]);
    return '?';
  }
  if (c == '?') {
    const char *w = optind > 0 && optind <= argc ? argv[optind - 1] : "?";
    ks_cli_error("%s: unknown option '%s' (see 'kanesim %s --help')", sp->cmd, w, sp->cmd);
  }
  return c;
}

/* A positive finite number (cli_opts.h). */
int ks_opt_positive(const char *cmd, const char *opt, const char *text, double *out) {
  char *end = NULL;
  errno = 0;
  double v = text ? strtod(text, &end) : 0;
  if (!text || end == text || *end || !isfinite(v) || v <= 0)
    return ks_cli_error("%s: %s needs a positive number, got '%s'", cmd, opt, text ? text : "");
  *out = v;
  return 0;
}

/* A whole number lo..hi (cli_opts.h). */
int ks_opt_count(const char *cmd, const char *opt, const char *text, long lo, long hi, long *out) {
  char *end = NULL;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (errno || end == text || *end || isspace((unsigned char)text[0]) || v < lo || v > hi)
    return ks_cli_error("%s: %s needs a whole number %ld..%ld, got '%s'", cmd, opt, lo, hi, text);
  *out = v;
  return 0;
}

/* The cores this process may run on (cli_opts.h). */
int ks_opt_cores(void) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (int)n : 1;
}

/* "warning: " + the message on stderr (cli_opts.h). */
void ks_cli_warning(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("warning: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

/* The version line (cli_opts.h). */
void ks_cli_print_version(void) {
  const char *lib = ks_version();
  if (strcmp(lib, KANESIM_VERSION_STRING))
    printf("kanesim %s (headers %s)\n", lib, KANESIM_VERSION_STRING);
  else
    printf("kanesim %s\n", lib);
}
