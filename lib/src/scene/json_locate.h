/* Where a JSON path's value is in a scene's text: jansson keeps no positions
 * of values, so an error found in the parsed tree is placed by walking the
 * text once more, only when the error is reported (the good path never
 * scans twice). */
#ifndef KANESIM_JSON_LOCATE_H
#define KANESIM_JSON_LOCATE_H

#include <stddef.h>

/* Line and column (1-based; the column counts UTF-8 characters, as jansson's
 * malformed-JSON column does) of the value at path ("joints[2].axis",
 * "bodies[0].inertia[1]", keys as decoded UTF-8, the messages' paths) in the
 * len bytes of valid JSON text. Where part of the path does not exist (a
 * missing field, a path cut short with "...") the deepest value that does:
 * the object lacking the key. Returns 1 when the whole path was found, 0 for
 * a part of it, -1 when text holds no JSON value (*line, *col unset). */
int ks_json_locate(const char *text, size_t len, const char *path, int *line, int *col);

/* Line and column (as above) of byte offset at of text. */
void ks_json_offset_position(const char *text, size_t at, int *line, int *col);

#endif
