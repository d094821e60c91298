/* Files of `kanesim sweep`: whole files written with every write checked
 * (through a temporary name and rename, so a reader never sees half a file),
 * read back, directories made, shell words quoted, children spawned. */
#ifndef KANESIM_APPS_SWEEP_IO_H
#define KANESIM_APPS_SWEEP_IO_H

#include <jansson.h>
#include <stddef.h>
#include <sys/resource.h>
#include <sys/types.h>

/* Write len bytes of text to path (path.tmp, then renamed, where path is a
 * regular file or absent; anything else, a device, pipe or symbolic link, is
 * written in place). Returns 0, or 1 after one error line "PATH: write failed: REASON". */
int sw_write_file(const char *path, const char *text, size_t len);

/* Write JSON value v to path as sw_write_file does (indented, a newline last). */
int sw_write_json(const char *path, const json_t *v);

/* Read the JSON object in path: NULL (with why in msg) if absent or not JSON. */
json_t *sw_read_json(const char *path, char *msg, size_t msgsize);

/* Make directory path and its parents. Returns 0, or 1 after one error line. */
int sw_mkdirs(const char *path);

/* path joined from fmt into buf (bufsize bytes); 0, or 1 after an error line if it does not fit. */
int sw_path(char *buf, size_t bufsize, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* This program's absolute path (/proc/self/exe) in buf; 0, or 1 after an error line. */
int sw_self_exe(char *buf, size_t bufsize);

/* Append word to buf as one single-quoted shell word; 0, or -1 if it does not fit. */
int sw_shell_quote(char *buf, size_t bufsize, const char *word);

/* Seconds on the monotonic clock. */
double sw_now_s(void);

/* Spawn argv[0] (searched on PATH) with stdin from /dev/null and stdout /
 * stderr into the files out / err (NULL: inherited), and wait for it, at most
 * timeout seconds (0: no limit; then SIGTERM, and after 5 s more SIGKILL).
 * *status: its exit status (128 + signal after a signal, -1 when it could not
 * start: errno in *start_errno); *timed_out: 1 if the limit was reached; ru:
 * its resource use (may be NULL). Returns 0, or 1 if it could not be started. */
int sw_spawn_wait(char *const argv[], const char *out, const char *err, double timeout, int *status,
                  int *start_errno, int *timed_out, struct rusage *ru);

#endif
