/* Option parsing shared by the subcommands: getopt_long with exact option
 * names (no abbreviations: a misspelt option is an error with a suggestion),
 * one `error:` line per mistake, the numbers the options take, the cores a
 * run may use. */
#ifndef KANESIM_APPS_CLI_OPTS_H
#define KANESIM_APPS_CLI_OPTS_H

#include <getopt.h>

/* A command's options: its name for messages ("run"), getopt_long's table
 * (ending in a zero entry) and short options (without getopt's leading
 * "-:"), and long_only = 1 where single-dash long names are accepted as
 * getopt_long_only takes them (gen: `-n 3`, `-depth 3`). */
typedef struct {
  const char *cmd;
  const struct option *longopts;
  const char *shortopts;
  int long_only;
} ks_optspec;

/* Check that every option word of argv[1..argc-1] (up to "--") names one of
 * spec's options exactly and takes a value only where the option does. The
 * first that does not gets one error line: "CMD: unknown option 'WORD'" with
 * "(did you mean '--NAME'?)" when a name is close (edit distance), or
 * "CMD: option '--NAME' takes no value". Returns 0, or 1 after the line. */
int ks_opt_prescan(const ks_optspec *spec, int argc, char **argv);

/* Parse argv with getopt_long (getopt_long_only where spec->long_only) after
 * ks_opt_prescan: returns the next option's val as getopt does, 1 for a
 * positional argument (in *optarg), -1 at the end (positionals after "--"
 * then start at optind), or '?' after printing the one error line of a
 * missing value or an unknown option. Call with *started = 0 first. */
int ks_opt_next(const ks_optspec *spec, int argc, char **argv, int *started);

/* Parse a positive finite number for option opt of command cmd into *out;
 * else one line "CMD: OPT needs a positive number, got 'TEXT'" and 1. */
int ks_opt_positive(const char *cmd, const char *opt, const char *text, double *out);

/* Parse a whole number lo..hi into *out; else one line "CMD: OPT needs a
 * whole number LO..HI, got 'TEXT'" and 1. */
int ks_opt_count(const char *cmd, const char *opt, const char *text, long lo, long hi, long *out);

/* The closest of names[0..n-1] to word (restricted Damerau-Levenshtein,
 * case-insensitive), or NULL when none is close enough to be a likely typo:
 * the one name word begins (from 3 characters on), else at most 1 edit for
 * names up to 4 characters, 2 from 5 on, else the one name word begins. */
const char *ks_opt_suggest(const char *word, const char *const *names, int n);

/* The cores this process may run on (sched_getaffinity; else the online ones). */
int ks_opt_cores(void);

/* Print "warning: " + the message to stderr (one line; the command goes on). */
void ks_cli_warning(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Print the version line "kanesim X.Y.Z" (the library's, ks_version()). */
void ks_cli_print_version(void);

#endif
