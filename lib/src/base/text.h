/* One-line texts: messages the library builds from user input (names, JSON
 * tokens) must stay one line each (CONTRACT.md's error line). */
#ifndef KANESIM_TEXT_H
#define KANESIM_TEXT_H

#include <stddef.h>

/* printf-style argument checking of the library's message builders. */
#if defined(__GNUC__)
#define KS_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define KS_PRINTF(f, a)
#endif

/* Declare char msg[KS_ERROR_TEXT] holding the variadic function's printf-style
 * text of format fmt (its last named parameter); needs <stdarg.h>, <stdio.h>. */
#define KS_FORMAT_MESSAGE(msg, fmt)             \
  char msg[KS_ERROR_TEXT];                      \
  do {                                          \
    va_list ks_ap_;                             \
    va_start(ks_ap_, fmt);                      \
    vsnprintf(msg, sizeof msg, fmt, ks_ap_);    \
    va_end(ks_ap_);                             \
  } while (0)

/* Longest JSON path (or label) kept in a message: "joints[123456].parent_frame.rotation[3]". */
#define KS_PATH_LEN 160

/* Rewrite the string s (in a buffer of cap bytes) with its control
 * characters escaped: newline, carriage return and tab as \n, \r, \t, the
 * others (below 0x20, and 0x7f) as \xHH; cut at cap - 1 bytes. */
void ks_text_escape_controls(char *s, size_t cap);

#endif
