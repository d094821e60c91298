/* KANESIM_API marks the functions of the public API, the only symbols the
 * shared library exports: it is built with hidden visibility by default
 * (-fvisibility=hidden), so everything else stays internal to it. In a
 * program that includes the headers the attribute changes nothing. */
#ifndef KANESIM_EXPORT_H
#define KANESIM_EXPORT_H

#if defined(__GNUC__) || defined(__clang__)
#define KANESIM_API __attribute__((visibility("default")))
#else
#define KANESIM_API
#endif

#endif
