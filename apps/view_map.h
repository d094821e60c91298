/* Which columns of a run hold what the viewer draws of a model: each body's
 * mass-centre position (and orientation with --poses), each joint's load
 * (with --reactions). Checks that the run belongs to the model. */
#ifndef KANESIM_APPS_VIEW_MAP_H
#define KANESIM_APPS_VIEW_MAP_H

#include "kanesim/scene.h"
#include "view_run.h"

typedef struct {
  int *body_pos;   /* (nbody) column of BODY.x (then .y, .z) */
  int *body_quat;  /* (nbody) column of BODY.qw (then .qx .. .qz), -1: none */
  int *joint_load; /* (njoint) column of JOINT.Fx (then .Fy, .Fz), -1: none */
  int poses;       /* 1: every body has its orientation columns */
  int loads;       /* 1: every joint has its load columns */
} ks_view_map;

/* Find the columns of s's bodies and joints in run (model_path names the model
 * in messages). Every body needs BODY.x/y/z; orientation and load columns are
 * taken when every body / joint has them; a body or joint column of the run
 * that the model does not have is an error (the run is of another model).
 * Returns 0, or 1 after one error line naming the run file. */
int ks_view_map_build(const ks_scene *s, const ks_view_run *run, const char *model_path, ks_view_map *map);

/* Free the arrays of map. */
void ks_view_map_free(ks_view_map *map);

#endif
