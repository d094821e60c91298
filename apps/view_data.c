/* The JSON data of a viewer page (view_data.h). */
#include "view_data.h"

#include <math.h>
#include <string.h>

/* "[a,b,c]" of n numbers. */
static void write_vec(ks_view_out *o, const double *v, int n) {
  ks_view_write(o, "[", 1);
  for (int i = 0; i < n; i++) ks_view_printf(o, i ? ",%.9g" : "%.9g", v[i]);
  ks_view_write(o, "]", 1);
}

/* A comma before every item but the first (*n counts them). */
static void separate(ks_view_out *o, int *n) {
  if ((*n)++) ks_view_write(o, ",", 1);
}

/* The points of body b the drawing joins to its mass centre: joint frame origins and spring ends, body axes. */
static void write_body_points(ks_view_out *o, const ks_scene *s, int b) {
  int n = 0;
  ks_view_write(o, "[", 1);
  for (int j = 0; j < s->njoint; j++) {
    const ks_scene_joint *jt = &s->joints[j];
    if (jt->parent == b) separate(o, &n), write_vec(o, jt->parent_pos, 3);
    if (jt->child == b) separate(o, &n), write_vec(o, jt->child_pos, 3);
  }
  for (int k = 0; k < s->nforce; k++) {
    const ks_scene_force *fc = &s->forces[k];
    if (fc->type != KS_FORCE_SPRING) continue;
    if (fc->body1 == b) separate(o, &n), write_vec(o, fc->point1, 3);
    if (fc->body2 == b) separate(o, &n), write_vec(o, fc->point2, 3);
  }
  ks_view_write(o, "]", 1);
}

/* The model part: bodies, joints, springs. */
static void write_model(ks_view_out *o, const ks_scene *s) {
  ks_view_write(o, ",\n\"bodies\":[", 12);
  for (int b = 0; b < s->nbody; b++) {
    ks_view_write(o, b ? ",\n{\"n\":" : "\n{\"n\":", b ? 7 : 6);
    ks_view_json_string(o, s->bodies[b].name);
    ks_view_printf(o, ",\"particle\":%d,\"pt\":", s->bodies[b].is_particle);
    write_body_points(o, s, b);
    ks_view_write(o, "}", 1);
  }
  ks_view_write(o, "],\n\"joints\":[", 13);
  for (int j = 0; j < s->njoint; j++) {
    const ks_scene_joint *jt = &s->joints[j];
    ks_view_write(o, j ? ",\n{\"n\":" : "\n{\"n\":", j ? 7 : 6);
    ks_view_json_string(o, jt->name);
    ks_view_printf(o, ",\"ty\":\"%s\",\"p\":%d,\"c\":%d,\"pp\":", ks_joint_type_name(jt->type), jt->parent,
                   jt->child);
    write_vec(o, jt->parent_pos, 3);
    ks_view_write(o, ",\"cp\":", 6);
    write_vec(o, jt->child_pos, 3);
    ks_view_write(o, "}", 1);
  }
  ks_view_write(o, "],\n\"springs\":[", 14);
  for (int k = 0, n = 0; k < s->nforce; k++) {
    const ks_scene_force *fc = &s->forces[k];
    if (fc->type != KS_FORCE_SPRING) continue;
    ks_view_printf(o, "%s{\"b1\":%d,\"p1\":", n++ ? "," : "", fc->body1);
    write_vec(o, fc->point1, 3);
    ks_view_printf(o, ",\"b2\":%d,\"p2\":", fc->body2);
    write_vec(o, fc->point2, 3);
    ks_view_write(o, "}", 1);
  }
  ks_view_write(o, "]", 1);
}

/* Row of the run shown as frame i of nframe (evenly spread, first and last kept). */
static long frame_row(long i, long nframe, long nrow) {
  return nframe == nrow ? i : nframe < 2 ? 0 : (long)llround((double)i * (double)(nrow - 1) / (double)(nframe - 1));
}

/* The motion: t, x, q, f per frame, and fmax. */
static void write_motion(ks_view_out *o, const ks_scene *s, const ks_view_run *run, const ks_view_map *map,
                         long nframe) {
  const int nc = run->ncol;
  ks_view_write(o, ",\n\"t\":[", 7);
  for (long i = 0; i < nframe; i++) ks_view_printf(o, i ? ",%.9g" : "%.9g", run->rows[frame_row(i, nframe, run->nrow) * nc]);
  ks_view_write(o, "],\n\"x\":[", 8);
  for (long i = 0; i < nframe; i++) {
    const double *r = run->rows + frame_row(i, nframe, run->nrow) * nc;
    for (int b = 0; b < s->nbody; b++)
      for (int k = 0; k < 3; k++) ks_view_printf(o, i || b || k ? ",%.7g" : "%.7g", r[map->body_pos[b] + k]);
    ks_view_write(o, "\n", 1);
  }
  ks_view_write(o, "],\n\"q\":[", 8);
  for (long i = 0; map->poses && i < nframe; i++) {
    const double *r = run->rows + frame_row(i, nframe, run->nrow) * nc;
    for (int b = 0; b < s->nbody; b++)
      for (int k = 0; k < 4; k++) ks_view_printf(o, i || b || k ? ",%.7g" : "%.7g", r[map->body_quat[b] + k]);
    ks_view_write(o, "\n", 1);
  }
  ks_view_write(o, "],\n\"f\":[", 8);
  double fmax = 0;
  for (long i = 0; map->loads && i < nframe; i++) {
    const double *r = run->rows + frame_row(i, nframe, run->nrow) * nc;
    for (int j = 0; j < s->njoint; j++) {
      const double *F = r + map->joint_load[j];
      double f = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
      fmax = f > fmax ? f : fmax;
      ks_view_printf(o, i || j ? ",%.5g" : "%.5g", f);
    }
    ks_view_write(o, "\n", 1);
  }
  ks_view_printf(o, "],\n\"fmax\":%.5g", fmax);
}

/* Write the page's JSON object (view_data.h). */
void ks_view_data_write(ks_view_out *o, const ks_model *m, const ks_view_run *run, const ks_view_map *map,
                        const ks_view_setup *setup) {
  const ks_scene *s = m->scene;
  long nframe = setup->max_frames > 0 && run->nrow > setup->max_frames ? setup->max_frames : run->nrow;
  ks_view_write(o, "{\"title\":", 9);
  ks_view_json_string(o, s->name && s->name[0] ? s->name : setup->model_path);
  ks_view_write(o, ",\"model\":", 9);
  ks_view_json_string(o, setup->model_path);
  ks_view_write(o, ",\"run\":", 7);
  ks_view_json_string(o, setup->run_path);
  ks_view_printf(o, ",\"dims\":%d,\"planar\":%d,\"poses\":%d,\"loads\":%d,\"rows\":%ld,\"frames\":%ld,\"plane\":",
                 setup->dims, m->planar, map->poses, map->loads, run->nrow, nframe);
  write_vec(o, m->plane, m->planar ? 9 : 0);
  ks_view_write(o, ",\"gravity\":", 11);
  write_vec(o, m->gravity, 3);
  ks_view_printf(o, ",\"lscale\":%.9g", m->length_scale > 0 && isfinite(m->length_scale) ? m->length_scale : 1.0);
  write_model(o, s);
  write_motion(o, s, run, map, nframe);
  ks_view_write(o, "}\n", 2);
}
