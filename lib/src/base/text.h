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

/* Longest JSON path (or label) kept in a message: "joints[123456].parent_frame.rotation[3]". */
#define KS_PATH_LEN 160

/* Rewrite the string s (in a buffer of cap bytes) with its control
 * characters escaped: newline, carriage return and tab as \n, \r, \t, the
 * others (below 0x20, and 0x7f) as \xHH; cut at cap - 1 bytes. */
void ks_text_escape_controls(char *s, size_t cap);

#endif
