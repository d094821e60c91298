/* The CSV sink (kanesim/sink.h). */
#define _POSIX_C_SOURCE 200809L /* ftruncate, fcntl's O_CLOEXEC */
#include "sim/sink_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct {
  int fd;           /* -1: none */
  int own;          /* opened here (closed at the end); 0 for stdout */
  int can_cut;      /* a regular file not in append mode: a partial line can be cut off */
  off_t whole;      /* end of the last whole line in the file */
  char *line;       /* one line's text (cap bytes) */
  size_t cap;
} csv_sink;

static const ks_sink_ops csv_ops;

/* The write-failure error of errno e. */
static int write_failed(const ks_sink *k, int e, ks_error *err) {
  return ks_error_set(err, KS_ERR_IO, "%s: write failed: %s", k->name, strerror(e));
}

/* Open. */
int ks_sink_open_csv(const char *path, int ncol, ks_sink **out, ks_error *err) {
  *out = NULL;
  int own = strcmp(path, "-") != 0;
  ks_sink *k;
  int rc = ks_sink_new(&csv_ops, own ? path : "stdout", ncol, &k, err);
  if (rc) return rc;
  csv_sink *c = calloc(1, sizeof *c);
  k->data = c;
  /* a row: ncol numbers of at most 24 characters ("-2.2250738585072014e-308") and separators */
  if (c) {
    c->fd = -1;
    c->own = own;
    c->cap = 25 * (size_t)ncol + 2;
    c->line = malloc(c->cap);
  }
  if (!c || !c->line) {
    ks_sink_close(&k, NULL);
    return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
  }
  c->fd = c->own ? open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666) : STDOUT_FILENO;
  if (c->fd < 0) {
    rc = ks_error_set(err, KS_ERR_IO, "cannot open '%s' for writing: %s", path, strerror(errno));
    ks_sink_close(&k, NULL);
    return rc;
  }
  struct stat st;
  int flags = fcntl(c->fd, F_GETFL);
  c->whole = lseek(c->fd, 0, SEEK_CUR);
  c->can_cut = fstat(c->fd, &st) == 0 && S_ISREG(st.st_mode) && flags != -1 && !(flags & O_APPEND) && c->whole >= 0;
  *out = k;
  return 0;
}

/* Write the len bytes of c->line. Returns 0, or the errno of the failure
 * after cutting a regular file back to its last whole line. */
static int put_line(csv_sink *k, size_t len) {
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
static int csv_header(ks_sink *k, const ks_sim *s, ks_error *err) {
  csv_sink *c = k->data;
  size_t need = 2;
  for (int i = 0; i < k->ncol; i++) need += strlen(ks_sim_column_name(s, i)) + 1;
  if (need > c->cap) {
    char *l = realloc(c->line, need);
    if (!l) return ks_error_set(err, KS_ERR_MEMORY, "out of memory");
    c->line = l;
    c->cap = need;
  }
  size_t len = 0;
  for (int i = 0; i < k->ncol; i++) {
    const char *name = ks_sim_column_name(s, i);
    size_t n = strlen(name);
    if (i) c->line[len++] = ',';
    memcpy(c->line + len, name, n);
    len += n;
  }
  c->line[len++] = '\n';
  int e = put_line(c, len);
  return e ? write_failed(k, e, err) : 0;
}

/* One row. */
static int csv_row(ks_sink *k, const double *row, ks_error *err) {
  csv_sink *c = k->data;
  size_t len = 0;
  for (int i = 0; i < k->ncol; i++)
    len += (size_t)snprintf(c->line + len, c->cap - len, i ? ",%.17g" : "%.17g", row[i]);
  c->line[len++] = '\n';
  int e = put_line(c, len);
  return e ? write_failed(k, e, err) : 0;
}

/* Close the file (not stdout) and free the line. */
static int csv_close(ks_sink *k, ks_error *err) {
  csv_sink *c = k->data;
  int rc = 0;
  if (c && c->own && c->fd >= 0 && close(c->fd) != 0) rc = write_failed(k, errno, err);
  if (c) free(c->line);
  free(c);
  k->data = NULL;
  return rc;
}

static const ks_sink_ops csv_ops = {csv_header, csv_row, csv_close};
