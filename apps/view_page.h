/* The viewer page: the HTML template (apps/viewer/view.html.in, embedded at
 * build time) with the page's data and, for the 3-D view, Debian's
 * libjs-three (three.min.js and OrbitControls.js) put inline. */
#ifndef KANESIM_APPS_VIEW_PAGE_H
#define KANESIM_APPS_VIEW_PAGE_H

#include <stdio.h>

#include "view_data.h"

/* The template (generated from apps/viewer/view.html.in). */
extern const char ks_view_template[];

/* Write the whole page to f (named out in messages). three_dir: the folder
 * of three.min.js (3-D only). Returns 0, or 1 after one error line: a
 * library file that cannot be read (named), or "OUT: write failed: ...". */
int ks_view_page_write(FILE *f, const char *out, const char *three_dir, const ks_model *m, const ks_view_run *run,
                       const ks_view_map *map, const ks_view_setup *setup);

#endif
