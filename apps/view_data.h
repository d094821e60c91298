/* The data of a viewer page: the model's geometry and the run's motion as
 * one JSON object (the page's <script type="application/json">). */
#ifndef KANESIM_APPS_VIEW_DATA_H
#define KANESIM_APPS_VIEW_DATA_H

#include "kanesim/model.h"
#include "view_map.h"
#include "view_out.h"
#include "view_run.h"

/* What the page shows besides the data. */
typedef struct {
  const char *model_path, *run_path;
  int dims;         /* 2: the planar canvas view, 3: three.js */
  long max_frames;  /* at most this many rows, evenly spread, the first and last kept */
} ks_view_setup;

/* Write the JSON object of the page: title and files, dims, the plane of a
 * planar model, gravity, the length scale, bodies (name, particle, the
 * points joints and springs attach to, body axes), joints (name, type,
 * parent, child, frame origins), springs, then per frame t, the mass
 * centres x, orientations q (with poses), joint force magnitudes f (with
 * loads) and their largest fmax. */
void ks_view_data_write(ks_view_out *o, const ks_model *m, const ks_view_run *run, const ks_view_map *map,
                        const ks_view_setup *setup);

#endif
