/* Status texts and error recording. */
#include "kanesim/status.h"
#include "kanesim/version.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "base/text.h"

/* The fixed message of a status code. */
const char *ks_status_text(int code) {
  switch (code) {
#define KS_STATUS_CASE(name, value, text) \
  case value:                              \
    return text;
    KS_STATUS_LIST(KS_STATUS_CASE)
#undef KS_STATUS_CASE
  }
  return "unknown status";
}

/* Escape control characters in place. */
void ks_text_escape_controls(char *s, size_t cap) {
  size_t n = strlen(s), extra = 0;
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)s[i];
    if (c < 0x20 || c == 0x7f) extra += c == '\n' || c == '\r' || c == '\t' ? 1 : 3;
  }
  if (!extra || cap == 0) return;
  char tmp[4 * 1024];
  size_t out = 0, lim = cap - 1 < sizeof tmp - 1 ? cap - 1 : sizeof tmp - 1;
  for (size_t i = 0; i < n && out < lim; i++) {
    unsigned char c = (unsigned char)s[i];
    char esc[5];
    size_t k = 0;
    if (c == '\n' || c == '\r' || c == '\t') {
      esc[k++] = '\\';
      esc[k++] = c == '\n' ? 'n' : c == '\r' ? 'r' : 't';
    } else if (c < 0x20 || c == 0x7f) {
      k = (size_t)snprintf(esc, sizeof esc, "\\x%02x", c);
    } else {
      esc[k++] = (char)c;
    }
    if (out + k > lim) break;
    memcpy(tmp + out, esc, k);
    out += k;
  }
  tmp[out] = 0;
  memcpy(s, tmp, out + 1);
}

/* Record an error (printf-style text) and return its code. */
int ks_error_set(ks_error *err, int code, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    err->code = code;
    vsnprintf(err->text, sizeof err->text, fmt, ap);
    va_end(ap);
    ks_text_escape_controls(err->text, sizeof err->text); /* one line, whatever the input held */
  }
  return code;
}

/* The library's version. */
const char *ks_version(void) { return KANESIM_VERSION_STRING; }
