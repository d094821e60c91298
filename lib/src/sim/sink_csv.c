/* The CSV sink (kanesim/sink.h). */
#define _POSIX_C_SOURCE 200809L /* ftruncate, fcntl's O_CLOEXEC */
#include "kanesim/sink.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct ks_sink {
  int fd;           /* -1: none */
  int own;          /* opened here (closed at the end); 0 for stdout */
  int can_cut;      /* a regular file not in append mode: a partial line can be cut off */
  off_t whole;      /* end of the last whole line in the file */
  char *name;       /* for messages: the file name, or "stdout" */
  int ncol;
  long rows;
  char *line;       /* one line's text (cap bytes) */
  size_t cap;
};

/* The write-failure error of errno e. */
static int write_failed(const ks_sink *k, int e, ks_error *err) {
  return ks_error_set(err, KS_ERR_IO, "%s: write failed: %s", k->name, strerror(e));
}

/* Open. */
int ks_sink_open_csv(const char *path, int ncol, ks_sink **out, ks_error *err) {
  *out = NULL;
  ks_sink *k = calloc(1, sizeof *k);
  if (!k) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  k->fd = -1;
  k->ncol = ncol;
  k->own = strcmp(path, "-") != 0;
  /* a row: ncol numbers of at most 24 characters ("-2.2250738585072014e-308") and separators */
  k->cap = 25 * (size_t)ncol + 2;
  k->line = malloc(k->cap);
  k->name = strdup(k->own ? path : "stdout");
  if (!k->line || !k->name) {
    ks_sink_close(&k, NULL);
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
  k->fd = k->own ? open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666) : STDOUT_FILENO;
  if (k->fd < 0) {
    int rc = ks_error_set(err, KS_ERR_IO, "cannot open '%s' for writing: %s", path, strerror(errno));
    ks_sink_close(&k, NULL);
    return rc;
  }
  struct stat st;
  int flags = fcntl(k->fd, F_GETFL);
  k->whole = lseek(k->fd, 0, SEEK_CUR);
  k->can_cut = fstat(k->fd, &st) == 0 && S_ISREG(st.st_mode) && flags != -1 && !(flags & O_APPEND) && k->whole >= 0;
  *out = k;
  return 0;
}

/* Write the len bytes of k->line. Returns 0, or the errno of the failure
 * after cutting a regular file back to its last whole line. */
static int put_line(ks_sink *k, size_t len) {
  for (size_t done = 0; done < len;) {
    ssize_t w = write(k->fd, k->line + done, len - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      int e = w < 0 ? errno : EIO;
      if (k->can_cut && ftruncate(k->fd, k->whole) != 0) k->can_cut = 0;
      return e;
    }
    done += (size_t)w;
  }
  k->whole += (off_t)len;
  return 0;
}

/* The header line. */
int ks_sink_header(ks_sink *k, const ks_sim *s, ks_error *err) {
  size_t need = 2;
  for (int i = 0; i < k->ncol; i++) need += strlen(ks_sim_column_name(s, i)) + 1;
  if (need > k->cap) {
    char *l = realloc(k->line, need);
    if (!l) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
    k->line = l;
    k->cap = need;
  }
  size_t len = 0;
  for (int i = 0; i < k->ncol; i++) {
    const char *name = ks_sim_column_name(s, i);
    size_t n = strlen(name);
    if (i) k->line[len++] = ',';
    memcpy(k->line + len, name, n);
    len += n;
  }
  k->line[len++] = '\n';
  int e = put_line(k, len);
  return e ? write_failed(k, e, err) : 0;
}

/* One row. */
int ks_sink_row(ks_sink *k, const double *row, ks_error *err) {
  size_t len = 0;
  for (int i = 0; i < k->ncol; i++)
    len += (size_t)snprintf(k->line + len, k->cap - len, i ? ",%.17g" : "%.17g", row[i]);
  k->line[len++] = '\n';
  int e = put_line(k, len);
  if (e) return write_failed(k, e, err);
  k->rows++;
  return 0;
}

/* Rows written. */
long ks_sink_rows(const ks_sink *k) { return k->rows; }

/* Name. */
const char *ks_sink_name(const ks_sink *k) { return k->name; }

/* Close and free. */
int ks_sink_close(ks_sink **pk, ks_error *err) {
  if (!pk || !*pk) return 0;
  ks_sink *k = *pk;
  int rc = 0;
  if (k->own && k->fd >= 0 && close(k->fd) != 0) rc = write_failed(k, errno, err);
  free(k->line);
  free(k->name);
  free(k);
  *pk = NULL;
  return rc;
}
