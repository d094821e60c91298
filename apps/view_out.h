/* The viewer's output stream: every write checked, the first failure kept
 * (its errno), later writes skipped. */
#ifndef KANESIM_APPS_VIEW_OUT_H
#define KANESIM_APPS_VIEW_OUT_H

#include <stddef.h>
#include <stdio.h>

typedef struct {
  FILE *f;
  int failed; /* 1 after the first failed write */
  int errnum; /* errno of that failure */
} ks_view_out;

/* printf onto o; nothing once a write has failed. */
void ks_view_printf(ks_view_out *o, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* n bytes of p onto o. */
void ks_view_write(ks_view_out *o, const void *p, size_t n);

/* text as a JSON string (quotes included), with <, >, & as \u escapes so
 * that it can stand inside an HTML <script> element. */
void ks_view_json_string(ks_view_out *o, const char *text);

#endif
