/* The subcommands of the kanesim CLI. Each takes the arguments after its
 * name (argv[0] is the subcommand), prints its own output and any `error:`
 * line, and returns the process exit status. */
#ifndef KANESIM_APPS_COMMANDS_H
#define KANESIM_APPS_COMMANDS_H

int ks_cmd_run(int argc, char **argv);
int ks_cmd_check(int argc, char **argv);
int ks_cmd_putd(int argc, char **argv);
int ks_cmd_gen(int argc, char **argv);
int ks_cmd_convert(int argc, char **argv);
int ks_cmd_view(int argc, char **argv);
int ks_cmd_sweep(int argc, char **argv);

/* The embedded default scene (apps/scenes/rhombic_linkage.json). */
extern const char ks_embedded_scene_json[];

/* Print "error: " + the message to stderr; returns the exit status 1. */
int ks_cli_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Print "error: FILE: write failed: <strerror(errnum)>" to stderr; returns
 * the exit status 1. */
int ks_cli_write_failed(const char *file, int errnum);

#endif
