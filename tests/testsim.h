/* Helpers of the tests that compare the formulations column by column and
 * reach into ks_sim (sim_internal.h): output-column groups, and putting the
 * maximal path at a given state. Header-only, static functions. */
#ifndef KANESIM_TESTSIM_H
#define KANESIM_TESTSIM_H

#include <string.h>

#include "engine/joint/joint_engine.h"
#include "engine/planar/planar_engine.h"
#include "sim/sim_internal.h"
#include "testutil.h"

/* Column group of an output column name: 0 q, 1 u, 2 a, 3 x, 4 F, 5 M. */
TU_FN int tu_column_group(const char *name) {
  const char *s = strrchr(name, '.');
  s = s ? s + 1 : name;
  switch (s[0]) {
    case 'q': return 0;
    case 'u': return 1;
    case 'a': return 2;
    case 'F': return 4;
    case 'M': return 5;
    default: return 3;
  }
}

/* Names of the groups of tu_column_group. */
static const char *const tu_group_name[6] = {"q", "u", "a", "x", "F", "M"};

/* Put the maximal engine at time t and maximal state (q, v) (its output row is
 * then computed there, from its own acceleration-level system). */
TU_FN void tu_sim_set_state(ks_sim *s, double t, const double *q, const double *v) {
  double *y = N_VGetArrayPointer(s->drv->yout);
  memcpy(y, q, sizeof(double) * (size_t)s->m->nq);
  memcpy(y + s->eng.off_v, v, sizeof(double) * (size_t)s->m->nv);
  s->t = t;
}

/* 1 when the engine named name ("maximal", "planar", "joint") runs s. */
TU_FN int tu_engine_is(const ks_sim *s, const char *name) { return !strcmp(s->engine.ops->name, name); }

/* The planar engine of s, or NULL when another engine runs it. */
TU_FN ks_planar_engine *tu_planar_engine(const ks_sim *s) {
  return strcmp(s->engine.ops->name, "planar") ? NULL : (ks_planar_engine *)s->engine.data;
}

/* A joint engine run on its own, without the facade: the engine, its IDA driver. */
typedef struct {
  ks_maximal kin; /* the model's maximal equations (loads, maximal state) */
  ks_engine e;
  ks_joint_engine *je;
  ks_ida_driver *drv;
} tu_joint;

/* Create it for model m (options o, NULL: defaults); newton >= 0: that
 * Newton matrix (ks_jnewton_mode). Returns 0 or an error in err. */
TU_FN int tu_joint_create(tu_joint *J, const ks_model *m, const ks_sim_options *o, int newton, ks_error *err) {
  memset(J, 0, sizeof *J);
  int rc = ks_maximal_init(&J->kin, m);
  if (rc) return ks_error_set(err, rc, "out of memory");
  ks_sim_options d;
  if (!o) {
    ks_sim_options_default(&d);
    o = &d;
  }
  rc = ks_joint_engine_create(m, &J->kin, o, &J->e, err);
  if (rc) return rc;
  J->je = J->e.data;
  if (newton >= 0 && (rc = ks_joint_engine_set_newton(J->je, newton)))
    return ks_error_set(err, rc, "cannot set Newton mode %d", newton);
  return ks_ida_driver_create(&J->e, o, &J->drv, err);
}

/* Integrate to tout. */
TU_FN int tu_joint_advance(tu_joint *J, double tout, ks_error *err) { return ks_ida_driver_advance(J->drv, tout, err); }

/* The current state in maximal coordinates, copied into q (nq) and v (nv). */
TU_FN void tu_joint_maximal_state(tu_joint *J, double *q, double *v) {
  const double *qs, *vs;
  J->e.ops->maximal_state(J->je, N_VGetArrayPointer(J->drv->yout), &qs, &vs);
  memcpy(q, qs, sizeof(double) * (size_t)J->e.m->nq);
  memcpy(v, vs, sizeof(double) * (size_t)J->e.m->nv);
}

/* Statistics so far. */
TU_FN void tu_joint_stats(const tu_joint *J, ks_sim_stats *st) { ks_ida_driver_stats(J->drv, st); }

/* Free it (the integrator before the engine). */
TU_FN void tu_joint_free(tu_joint *J) {
  ks_ida_driver_free(&J->drv);
  if (J->e.ops) J->e.ops->destroy(J->je);
  ks_maximal_free(&J->kin);
  memset(J, 0, sizeof *J);
}

/* The output row (ks_sim's columns) of a joint engine run on its own (model m,
 * reactions as in its options): its frame, made into a row by output.c. */
TU_FN int tu_joint_row(tu_joint *J, int reactions, double *row, ks_error *err) {
  const ks_model *m = J->e.m;
  ks_output_frame f;
  ks_output_columns cols = {reactions, 0, 0};
  if (ks_output_frame_init(&f, m, &cols)) return KS_ERR_MEMORY;
  int rc = J->e.ops->frame(J->je, J->drv->t, N_VGetArrayPointer(J->drv->yout), &f, err);
  if (!rc) ks_output_frame_row(m, &cols, &f, row);
  ks_output_frame_free(&f);
  return rc;
}

#endif
