/* kanesim status codes and error records.
 * Convention (as IDA and KLU): 0 ok, > 0 recoverable, < 0 fatal. */
#ifndef KANESIM_STATUS_H
#define KANESIM_STATUS_H

#include "kanesim/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* X-macro list: name, value, message. One place for codes and texts. */
#define KS_STATUS_LIST(X)                                                   \
  X(KS_OK, 0, "ok")                                                         \
  X(KS_RECOVERABLE, 1, "recoverable failure, retry with a smaller step")    \
  X(KS_ERR_IO, -1, "cannot read or write a file")                          \
  X(KS_ERR_JSON, -2, "malformed JSON")                                      \
  X(KS_ERR_SCENE, -3, "invalid scene")                                      \
  X(KS_ERR_MEMORY, -4, "out of memory")                                     \
  X(KS_ERR_ARGUMENT, -5, "invalid argument")                                \
  X(KS_ERR_SINGULAR, -6, "singular matrix")                                 \
  X(KS_ERR_SOLVER, -7, "integrator failure")                                \
  X(KS_ERR_ASSEMBLY, -8, "cannot assemble the mechanism")                   \
  X(KS_ERR_UNSUPPORTED, -9, "not supported")

typedef enum {
#define KS_STATUS_ENUM(name, value, text) name = value,
  KS_STATUS_LIST(KS_STATUS_ENUM)
#undef KS_STATUS_ENUM
} ks_status;

/* Longest error text kept, including the terminating NUL. */
#define KS_ERROR_TEXT 512

/* An error as the library reports it: a code and one line of text that
 * already names the file and the JSON path or the joint involved. */
typedef struct {
  int code;                 /* a ks_status value */
  char text[KS_ERROR_TEXT]; /* one line, no trailing newline, no "error:" */
} ks_error;

/* The fixed message of a status code. */
KANESIM_API const char *ks_status_text(int code);

/* For "did you mean" in messages: the one of the n names that word is a
 * likely typo of (case-insensitive edit distance <= 1 for names of up to 4
 * characters, <= 2 for longer ones, transpositions counting 1; or the only
 * name word is a prefix of), NULL when none is. */
KANESIM_API const char *ks_suggest_name(const char *word, const char *const *names, int n);

/* Record an error (printf-style text) and return its code. err may be NULL. */
KANESIM_API int ks_error_set(ks_error *err, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif

#endif
