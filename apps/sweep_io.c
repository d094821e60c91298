/* Files and children of `kanesim sweep` (sweep_io.h). */
#define _GNU_SOURCE /* wait4, pipe2 */
#include "sweep_io.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "commands.h"

/* Write all of buf to fd; 0, or -1 with errno. */
static int write_all(int fd, const char *buf, size_t len) {
  while (len) {
    ssize_t n = write(fd, buf, len);
    if (n < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    buf += n;
    len -= (size_t)n;
  }
  return 0;
}

/* Write text into what path already is (a device, a pipe, a link): no temporary file. */
static int write_in_place(const char *path, const char *text, size_t len) {
  int fd = open(path, O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) return ks_cli_error("%s: cannot open for writing: %s", path, strerror(errno));
  if (write_all(fd, text, len)) {
    int e = errno;
    close(fd);
    return ks_cli_write_failed(path, e);
  }
  if (close(fd) < 0) return ks_cli_write_failed(path, errno);
  return 0;
}

/* Write a whole file through path.tmp (sweep_io.h); what is not a regular
 * file (a device such as /dev/full, a pipe, a symbolic link) is written in place. */
int sw_write_file(const char *path, const char *text, size_t len) {
  struct stat st;
  if (lstat(path, &st) == 0 && !S_ISREG(st.st_mode)) return write_in_place(path, text, len);
  char tmp[PATH_MAX];
  if (sw_path(tmp, sizeof tmp, "%s.tmp", path)) return 1;
  int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return ks_cli_error("%s: cannot open for writing: %s", path, strerror(errno));
  if (write_all(fd, text, len)) {
    int e = errno;
    close(fd);
    unlink(tmp);
    return ks_cli_write_failed(path, e);
  }
  if (close(fd) < 0) {
    int e = errno;
    unlink(tmp);
    return ks_cli_write_failed(path, e);
  }
  if (rename(tmp, path) < 0) {
    int e = errno;
    unlink(tmp);
    return ks_cli_write_failed(path, e);
  }
  return 0;
}

/* Write a JSON value as a whole file (sweep_io.h). */
int sw_write_json(const char *path, const json_t *v) {
  char *text = json_dumps(v, JSON_INDENT(2) | JSON_ENCODE_ANY);
  if (!text) return ks_cli_error("%s: out of memory", path);
  size_t n = strlen(text);
  char *t = realloc(text, n + 2);
  if (!t) {
    free(text);
    return ks_cli_error("%s: out of memory", path);
  }
  t[n] = '\n';
  t[n + 1] = '\0';
  int rc = sw_write_file(path, t, n + 1);
  free(t);
  return rc;
}

/* Read a JSON object (sweep_io.h). */
json_t *sw_read_json(const char *path, char *msg, size_t msgsize) {
  json_error_t jerr;
  json_t *v = json_load_file(path, 0, &jerr);
  if (!v) {
    if (jerr.line < 0)
      snprintf(msg, msgsize, "%s: cannot read: %s", path, access(path, F_OK) ? "no such file" : jerr.text);
    else
      snprintf(msg, msgsize, "%s:%d:%d: malformed JSON: %s", path, jerr.line, jerr.column, jerr.text);
    return NULL;
  }
  if (!json_is_object(v)) {
    snprintf(msg, msgsize, "%s: not a JSON object", path);
    json_decref(v);
    return NULL;
  }
  return v;
}

/* Make a directory and its parents (sweep_io.h). */
int sw_mkdirs(const char *path) {
  char p[PATH_MAX];
  if (sw_path(p, sizeof p, "%s", path)) return 1;
  for (char *s = p + 1;; s++) {
    if (*s == '/' || !*s) {
      char c = *s;
      *s = '\0';
      if (mkdir(p, 0755) < 0 && errno != EEXIST) return ks_cli_error("%s: cannot make the directory: %s", p, strerror(errno));
      struct stat st;
      if (stat(p, &st) < 0 || !S_ISDIR(st.st_mode)) return ks_cli_error("%s: not a directory", p);
      *s = c;
      if (!c) return 0;
    }
  }
}

/* A path from a format (sweep_io.h). */
int sw_path(char *buf, size_t bufsize, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(buf, bufsize, fmt, ap);
  va_end(ap);
  if (n < 0 || (size_t)n >= bufsize) return ks_cli_error("sweep: a path longer than %zu bytes", bufsize - 1);
  return 0;
}

/* This program's absolute path (sweep_io.h). */
int sw_self_exe(char *buf, size_t bufsize) {
  ssize_t n = readlink("/proc/self/exe", buf, bufsize - 1);
  if (n < 0 || (size_t)n >= bufsize - 1) return ks_cli_error("sweep: cannot find this program's path (/proc/self/exe): %s", strerror(errno));
  buf[n] = '\0';
  return 0;
}

/* Append one single-quoted shell word (sweep_io.h). */
int sw_shell_quote(char *buf, size_t bufsize, const char *word) {
  size_t n = strlen(buf);
  if (n + 1 >= bufsize) return -1;
  buf[n++] = '\'';
  for (const char *c = word; *c; c++) {
    const char *piece = *c == '\'' ? "'\\''" : NULL;
    size_t len = piece ? 4 : 1;
    if (n + len + 1 >= bufsize) return -1;
    if (piece)
      memcpy(buf + n, piece, len);
    else
      buf[n] = *c;
    n += len;
  }
  if (n + 2 > bufsize) return -1;
  buf[n++] = '\'';
  buf[n] = '\0';
  return 0;
}

/* In the child: redirect fd to path (created), or exit 127 after telling the parent. */
static void child_redirect(int fd, const char *path, int errpipe) {
  int f = open(path, fd == 0 ? O_RDONLY : O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (f < 0 || dup2(f, fd) < 0) {
    int e = errno;
    if (write(errpipe, &e, sizeof e) < 0) _exit(127);
    _exit(127);
  }
  close(f);
}

/* Seconds on the monotonic clock (sweep_io.h). */
double sw_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Spawn a child and wait for it (sweep_io.h). */
int sw_spawn_wait(char *const argv[], const char *out, const char *err, double timeout, int *status,
                  int *start_errno, int *timed_out, struct rusage *ru) {
  int pfd[2];
  *status = -1;
  *start_errno = 0;
  *timed_out = 0;
  if (pipe2(pfd, O_CLOEXEC) < 0) {
    *start_errno = errno;
    return 1;
  }
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    *start_errno = errno;
    close(pfd[0]);
    close(pfd[1]);
    return 1;
  }
  if (pid == 0) {
    child_redirect(0, "/dev/null", pfd[1]);
    if (out) child_redirect(1, out, pfd[1]);
    if (err) child_redirect(2, err, pfd[1]);
    execvp(argv[0], argv);
    int e = errno;
    if (write(pfd[1], &e, sizeof e) < 0) _exit(127);
    _exit(127);
  }
  close(pfd[1]);
  int e = 0;
  ssize_t got;
  while ((got = read(pfd[0], &e, sizeof e)) < 0 && errno == EINTR) {
  }
  close(pfd[0]);
  struct rusage local;
  if (!ru) ru = &local;
  int st = 0;
  double start = sw_now_s(), term_at = 0;
  for (;;) {
    pid_t w = wait4(pid, &st, timeout > 0 ? WNOHANG : 0, ru);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) {
      *start_errno = errno;
      return 1;
    }
    if (w == 0) { /* still running, under a time limit */
      double now = sw_now_s();
      if (!*timed_out && now - start > timeout) {
        *timed_out = 1;
        kill(pid, SIGTERM);
        term_at = now;
      } else if (*timed_out && now - term_at > 5) {
        kill(pid, SIGKILL);
      }
      struct timespec ts = {0, 20000000};
      nanosleep(&ts, NULL);
    }
  }
  if (got == (ssize_t)sizeof e) { /* exec or a redirection failed */
    *start_errno = e;
    return 1;
  }
  *status = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
  return 0;
}
