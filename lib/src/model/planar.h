/* Planar scenes (issue #4): detection of a common normal n such that every
 * joint, body, force and the initial state keep all motion in planes ⟂ n.
 * The planar engine (planar_engine.c) then carries three coordinates per
 * rigid body (x, y, θ) instead of the seven / six of the maximal path. */
#ifndef KANESIM_PLANAR_H
#define KANESIM_PLANAR_H

#include "kanesim/model.h"

/* The plane of a planar model: unit normal n and in-plane axes e1, e2 with
 * e1 × e2 = n (world). */
typedef struct {
  double n[3], e1[3], e2[3];
} ks_plane;

/* Whether model m (at its consistent initial state q0, v0) is planar: 1 and
 * the plane in *pl (may be NULL), or 0 and, in why (may be NULL), one line
 * saying what breaks it (e.g. "joint 'j3' is spherical"). */
int ks_planar_detect(const ks_model *m, ks_plane *pl, char *why, int nwhy);

#endif
