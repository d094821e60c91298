/* JSON paths into a scene for `kanesim sweep` (sweep_spec.h): their syntax,
 * and setting the value one names. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep_spec.h"

/* Whether a scene JSON path is well formed (sweep_spec.h). */
int sw_path_valid(const char *p) {
  if (!*p || *p == '.' || *p == '[') return 0;
  while (*p) {
    size_t n = strcspn(p, ".[]");
    if (!n) return 0;
    p += n;
    while (*p == '[') {
      size_t m = strcspn(p + 1, "]");
      if (!m || p[1 + m] != ']') return 0;
      p += m + 2;
    }
    if (*p == '.') {
      p++;
      if (!*p) return 0;
    } else if (*p) {
      return 0;
    }
  }
  return 1;
}

/* Set a value at a scene JSON path (sweep_spec.h). */
int sw_json_set_path(json_t *root, const char *path, json_t *v, char *msg, size_t msgsize) {
  json_t *cur = root;
  const char *p = path;
  char done[512] = ""; /* the part of the path walked, for messages */
  while (*p) {
    size_t n = strcspn(p, ".[");
    char key[256];
    snprintf(key, sizeof key, "%.*s", (int)(n < 255 ? n : 255), p);
    p += n;
    if (!json_is_object(cur)) {
      snprintf(msg, msgsize, "%s is not an object", *done ? done : "the scene");
      return 1;
    }
    size_t dl = strlen(done);
    snprintf(done + dl, sizeof done - dl, "%s%s", dl ? "." : "", key);
    json_t *next = json_object_get(cur, key);
    if (!*p) { /* the last key: may be new */
      json_object_set(cur, key, v);
      return 0;
    }
    if (!next) {
      snprintf(msg, msgsize, "the base scene has no %s", done);
      return 1;
    }
    cur = next;
    while (*p == '[') {
      size_t m = strcspn(p + 1, "]");
      char sel[256];
      snprintf(sel, sizeof sel, "%.*s", (int)(m < 255 ? m : 255), p + 1);
      p += m + 2;
      if (!json_is_array(cur)) {
        snprintf(msg, msgsize, "%s is not a list", done);
        return 1;
      }
      char *end;
      long idx = strtol(sel, &end, 10);
      size_t i = 0, len = json_array_size(cur);
      if (*sel && !*end) {
        if (idx < 0 || (size_t)idx >= len) {
          snprintf(msg, msgsize, "the base scene has no %s[%ld] (%zu entries)", done, idx, len);
          return 1;
        }
        i = (size_t)idx;
      } else {
        while (i < len && !(json_is_string(json_object_get(json_array_get(cur, i), "name")) &&
                            !strcmp(json_string_value(json_object_get(json_array_get(cur, i), "name")), sel)))
          i++;
        if (i == len) {
          snprintf(msg, msgsize, "the base scene's %s has no entry named '%s'", done, sel);
          return 1;
        }
      }
      dl = strlen(done);
      snprintf(done + dl, sizeof done - dl, "[%s]", sel);
      if (!*p) {
        json_array_set(cur, i, v);
        return 0;
      }
      cur = json_array_get(cur, i);
    }
    if (*p == '.') p++;
  }
  snprintf(msg, msgsize, "an empty path");
  return 1;
}
