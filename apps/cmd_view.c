/* kanesim view RUN MODEL -o view.html: one self-contained HTML page that
 * plays a run of a model (view_page.h): a canvas drawing in the plane of a
 * planar model, three.js (Debian libjs-three, inlined) otherwise. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli_opts.h"
#include "commands.h"
#include "kanesim/model.h"
#include "kanesim/scene.h"
#include "scene_cli.h"
#include "view_map.h"
#include "view_page.h"
#include "view_run.h"

#ifndef KS_THREE_DIR
#define KS_THREE_DIR "/usr/share/javascript/three"
#endif

static const char view_usage[] =
    "usage: kanesim view RUN MODEL -o VIEW.html [options]\n"
    "Write one self-contained HTML page (no network needed) that plays RUN, a CSV or HDF5\n"
    "output of 'kanesim run MODEL', with a time slider and play / pause: bodies as rods from\n"
    "their mass centre to their joint points (rerun with --poses for their orientations:\n"
    "without, bodies are dots at their mass centres joined along their joints), joints\n"
    "coloured by the magnitude of their force (runs with --reactions). A planar model\n"
    "(check: planar=1) is drawn on a 2-D canvas in its plane (wheel to zoom, drag to pan,\n"
    "double click: the whole run), any other with three.js (Debian libjs-three, put inline;\n"
    "drag to turn, wheel to zoom). VIEW.html#t=0.5 opens the page paused at t = 0.5 s.\n"
    "  -o, --output FILE   the page ('-': stdout)\n"
    "  --3d                the three.js view also for a planar model; --2d: the canvas\n"
    "  --max-frames N      at most N rows of the run, evenly spread (default 2000; fewer\n"
    "                      for a large model: at most 10^7 values in the page)\n"
    "  --three DIR         the folder of three.min.js (default " KS_THREE_DIR ")\n"
    "  --strict            an unknown key in a JSON model is an error\n"
    "  -h, --help          this text\n";

static const struct option view_long[] = {
    {"help", no_argument, NULL, 'h'},          {"output", required_argument, NULL, 'o'},
    {"3d", no_argument, NULL, '3'},            {"2d", no_argument, NULL, '2'},
    {"max-frames", required_argument, NULL, 'm'}, {"three", required_argument, NULL, 't'},
    {"strict", no_argument, NULL, 'S'},        {NULL, 0, NULL, 0}};

/* The options of one view command. */
typedef struct {
  const char *run, *model, *out, *three;
  int dims, strict; /* dims 0: by the model */
  long max_frames;
} view_args;

/* Parse argv into *a; 0, 1 after an error line, or -1 after printing the help. */
static int parse_args(int argc, char **argv, view_args *a) {
  const ks_optspec spec = {"view", view_long, "ho:", 0};
  if (ks_opt_prescan(&spec, argc, argv)) return 1;
  int started = 0, c, npos = 0;
  const char *pos[2] = {NULL, NULL};
  while ((c = ks_opt_next(&spec, argc, argv, &started)) != -1) {
    if (c == 'h') return fputs(view_usage, stdout), -1;
    if (c == 'o') a->out = optarg;
    else if (c == '3' || c == '2') a->dims = c - '0';
    else if (c == 't') a->three = optarg;
    else if (c == 'S') a->strict = 1;
    else if (c == 'm') {
      if (ks_opt_count("view", "--max-frames", optarg, 2, 100000000L, &a->max_frames)) return 1;
    } else if (c == 1) {
      if (npos < 2) pos[npos] = optarg;
      npos++;
    } else
      return 1;
  }
  for (int i = optind; i < argc; i++, npos++)
    if (npos < 2) pos[npos] = argv[i];
  if (npos != 2) return ks_cli_error("view: usage: kanesim view RUN.(h5|csv) MODEL -o VIEW.html (got %d files)", npos);
  a->run = pos[0], a->model = pos[1];
  if (!a->out) return ks_cli_error("view: no -o VIEW.html given (usage: kanesim view RUN MODEL -o VIEW.html)");
  if (strcmp(a->out, "-") && (ks_cli_same_file(a->run, a->out) || ks_cli_same_file(a->model, a->out)))
    return ks_cli_error("view: -o %s is the %s itself", a->out, ks_cli_same_file(a->run, a->out) ? "run" : "model");
  return 0;
}

/* Values a page may carry (positions, orientations, loads over its frames: about 10 bytes each in the page). */
#define KS_VIEW_MAX_VALUES 10000000L

/* The frames of the page: at most max_frames, and fewer when a large model's would pass KS_VIEW_MAX_VALUES
 * (with a warning saying so). */
static long frames_for(const view_args *a, const ks_model *model, const ks_view_run *run, const ks_view_map *map) {
  long per_frame = 3L * model->nbody + (map->poses ? 4L * model->nbody : 0) + (map->loads ? model->njoint : 0) + 1;
  long n = run->nrow < a->max_frames ? run->nrow : a->max_frames, cap = KS_VIEW_MAX_VALUES / per_frame;
  if (cap < 2) cap = 2;
  if (n > cap) {
    ks_cli_warning("%s: %d bodies: the page keeps %ld of the run's %ld rows, evenly spread (at most %ld values)",
                   a->run, model->nbody, cap, run->nrow, KS_VIEW_MAX_VALUES);
    n = cap;
  }
  return n;
}

/* Write the page of the loaded model and run to a->out; 0 or 1 after an error line (a partial file removed). */
static int write_page(const view_args *a, const ks_model *model, const ks_view_run *run, const ks_view_map *map) {
  ks_view_setup setup = {a->model, a->run, a->dims ? a->dims : model->planar ? 2 : 3, frames_for(a, model, run, map)};
  int to_stdout = !strcmp(a->out, "-");
  FILE *f = to_stdout ? stdout : fopen(a->out, "w");
  if (!f) return ks_cli_error("%s: cannot open for writing: %s", a->out, strerror(errno));
  const char *name = to_stdout ? "stdout" : a->out;
  struct stat opened, named;
  int regular = !to_stdout && fstat(fileno(f), &opened) == 0 && S_ISREG(opened.st_mode);
  int rc = ks_view_page_write(f, name, a->three, model, run, map, &setup);
  if (!to_stdout) {
    errno = 0;
    if (fclose(f) != 0 && !rc) rc = ks_cli_write_failed(name, errno);
    /* a partial page goes, when the name is that regular file itself (never a device, nor through a link) */
    if (rc && regular && lstat(a->out, &named) == 0 && named.st_dev == opened.st_dev &&
        named.st_ino == opened.st_ino)
      (void)unlink(a->out);
  }
  return rc;
}

/* kanesim view RUN MODEL -o VIEW.html */
int ks_cmd_view(int argc, char **argv) {
  view_args a = {NULL, NULL, NULL, KS_THREE_DIR, 0, 0, 2000};
  int rc = parse_args(argc, argv, &a);
  if (rc) return rc < 0 ? 0 : rc;
  ks_scene *scene = NULL;
  ks_model *model = NULL;
  if (ks_cli_load(a.model, a.strict ? KS_SCENE_STRICT : 0, &scene, &model)) return 1;
  ks_view_run run;
  ks_view_map map = {0};
  rc = ks_view_run_read(a.run, &run);
  if (!rc) rc = ks_view_map_build(scene, &run, a.model, &map);
  if (!rc) rc = write_page(&a, model, &run, &map);
  ks_view_map_free(&map);
  ks_view_run_free(&run);
  ks_model_free(&model);
  ks_scene_free(&scene);
  return rc;
}
