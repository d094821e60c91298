/* kanesim convert MODEL -o SCENE.json: a URDF or MJCF model (or a JSON
 * scene) written as the kanesim JSON scene that loads as the same scene
 * (ks_scene_write_json). Warnings of the import on stderr. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "kanesim/scene.h"

static const char convert_usage[] =
    "usage: kanesim convert MODEL [-o SCENE.json]\n"
    "Reads MODEL (a URDF .urdf, an MJCF .xml / .mjcf, or a JSON scene) and writes it as a\n"
    "kanesim JSON scene (numbers with 17 digits: it loads as the same scene) to SCENE.json,\n"
    "or to stdout without -o or with '-o -'. The import's warnings go to stderr.\n";

/* kanesim convert MODEL [-o FILE] */
int ks_cmd_convert(int argc, char **argv) {
  const char *model = NULL, *out = "-";
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      fputs(convert_usage, stdout);
      return 0;
    }
    if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
      if (i + 1 >= argc) return ks_cli_error("convert: %s needs a file name", a);
      out = argv[++i];
    } else if (!strncmp(a, "--output=", 9)) {
      out = a + 9;
    } else if (a[0] == '-' && a[1]) {
      return ks_cli_error("convert: unknown option '%s' (usage: kanesim convert MODEL -o SCENE.json)", a);
    } else if (model) {
      return ks_cli_error("convert: one MODEL only (usage: kanesim convert MODEL -o SCENE.json)");
    } else {
      model = a;
    }
  }
  if (!model) return ks_cli_error("convert: no MODEL given (usage: kanesim convert MODEL -o SCENE.json)");
  ks_scene *scene = NULL;
  ks_error err = {0};
  if (ks_scene_load_file(model, &scene, &err)) return ks_cli_error("%s", err.text);
  for (int i = 0; i < scene->nwarning; i++) fprintf(stderr, "warning: %s\n", scene->warnings[i]);
  int to_stdout = !strcmp(out, "-");
  FILE *f = to_stdout ? stdout : fopen(out, "w");
  if (!f) {
    int e = errno;
    ks_scene_free(&scene);
    return ks_cli_error("%s: cannot open for writing: %s", out, strerror(e));
  }
  int rc = ks_scene_write_json(f, scene);
  int e = errno;
  ks_scene_free(&scene);
  if (!to_stdout && fclose(f) != 0 && !rc) {
    rc = KS_ERR_IO;
    e = errno;
  }
  return rc ? ks_cli_write_failed(to_stdout ? "stdout" : out, e) : 0;
}
