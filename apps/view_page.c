/* Writing the viewer page (view_page.h): the template cut at its two
 * markers, the data and the JavaScript libraries between. */
#include "view_page.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"

#define KS_VIEW_MARK_DATA "@KS_DATA@"       /* inside <script type="application/json"> */
#define KS_VIEW_MARK_LIBS "/*@KS_THREE@*/"  /* inside the libraries' <script> */

/* The whole file path as a malloc'd NUL-terminated text; NULL after an error line naming it. */
static char *read_text(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f)
    return ks_cli_error("%s: cannot read the 3-D viewer's library: %s (Debian libjs-three; --three DIR)", path,
                        strerror(errno)),
           NULL;
  size_t cap = 1 << 20, n = 0;
  char *buf = malloc(cap);
  while (buf) {
    if (n + 1 == cap) {
      char *b = realloc(buf, cap * 2);
      if (!b) break;
      buf = b, cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - 1 - n, f);
    n += got;
    if (!got) break;
  }
  const char *why = !buf ? "out of memory" : ferror(f) ? strerror(errno ? errno : EIO) : NULL;
  fclose(f);
  if (why) {
    free(buf);
    return ks_cli_error("%s: read failed: %s", path, why), NULL;
  }
  buf[n] = '\0';
  return buf;
}

/* JavaScript text js as the content of a <script> element: every "</" written "<\/" (the same in JS code). */
static void write_script_text(ks_view_out *o, const char *js) {
  for (const char *p = js, *q; *p; p = q + 2) {
    q = strstr(p, "</");
    if (!q) {
      ks_view_write(o, p, strlen(p));
      return;
    }
    ks_view_write(o, p, (size_t)(q - p));
    ks_view_write(o, "<\\/", 3);
  }
}

/* Inline three.min.js and OrbitControls.js of three_dir; 0 or 1 after an error line. */
static int write_three(ks_view_out *o, const char *three_dir) {
  static const char *files[] = {"three.min.js", "examples/js/controls/OrbitControls.js"};
  for (int i = 0; i < 2; i++) {
    size_t n = strlen(three_dir) + strlen(files[i]) + 2;
    char *path = malloc(n);
    if (!path) return ks_cli_error("out of memory");
    snprintf(path, n, "%s/%s", three_dir, files[i]);
    char *js = read_text(path);
    free(path);
    if (!js) return 1;
    write_script_text(o, js);
    ks_view_write(o, ";\n", 2);
    free(js);
  }
  return 0;
}

/* Write the whole page (view_page.h). */
int ks_view_page_write(FILE *f, const char *out, const char *three_dir, const ks_model *m, const ks_view_run *run,
                       const ks_view_map *map, const ks_view_setup *setup) {
  const char *t = ks_view_template, *data = strstr(t, KS_VIEW_MARK_DATA),
             *libs = data ? strstr(data, KS_VIEW_MARK_LIBS) : NULL;
  if (!data || !libs) return ks_cli_error("the viewer's page template has lost its markers (a build problem)");
  ks_view_out o = {f, 0, 0};
  ks_view_write(&o, t, (size_t)(data - t));
  ks_view_data_write(&o, m, run, map, setup);
  data += strlen(KS_VIEW_MARK_DATA);
  ks_view_write(&o, data, (size_t)(libs - data));
  if (setup->dims == 3 && write_three(&o, three_dir)) return 1;
  libs += strlen(KS_VIEW_MARK_LIBS);
  ks_view_write(&o, libs, strlen(libs));
  errno = 0;
  if (!o.failed && fflush(f) != 0) o.failed = 1, o.errnum = errno ? errno : EIO;
  return o.failed ? ks_cli_write_failed(out, o.errnum) : 0;
}
