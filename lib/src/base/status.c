/* Status texts and error recording. */
#include "kanesim/status.h"

#include <stdarg.h>
#include <stdio.h>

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

/* Record an error (printf-style text) and return its code. */
int ks_error_set(ks_error *err, int code, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    err->code = code;
    vsnprintf(err->text, sizeof err->text, fmt, ap);
    va_end(ap);
  }
  return code;
}
