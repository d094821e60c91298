/* The viewer's checked output stream (view_out.h). */
#include "view_out.h"

#include <errno.h>
#include <stdarg.h>

/* Record a failure of o (the first errno). */
static void failed(ks_view_out *o) {
  if (!o->failed) o->errnum = errno ? errno : EIO;
  o->failed = 1;
}

/* printf onto o. */
void ks_view_printf(ks_view_out *o, const char *fmt, ...) {
  if (o->failed) return;
  va_list ap;
  va_start(ap, fmt);
  errno = 0;
  if (vfprintf(o->f, fmt, ap) < 0) failed(o);
  va_end(ap);
}

/* n bytes of p onto o. */
void ks_view_write(ks_view_out *o, const void *p, size_t n) {
  if (o->failed || n == 0) return;
  errno = 0;
  if (fwrite(p, 1, n, o->f) != n) failed(o);
}

/* text as a JSON string safe inside <script>. */
void ks_view_json_string(ks_view_out *o, const char *text) {
  ks_view_write(o, "\"", 1);
  const char *run = text;
  for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
    if (*p >= 0x20 && *p != '"' && *p != '\\' && *p != '<' && *p != '>' && *p != '&') continue;
    ks_view_write(o, run, (size_t)((const char *)p - run));
    ks_view_printf(o, "\\u%04x", *p);
    run = (const char *)p + 1;
  }
  ks_view_printf(o, "%s\"", run);
}
